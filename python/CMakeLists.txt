# The Python module `shellik` (pybind11): the baker and the runtime for
# pipelines and for the Blender add-on (blender/). docs/python_and_blender.md.
# One compiled module, no Python package around it: Blender and a pipeline
# script import the same file.

# The module is a shared object that links the static runtime and baker, so
# both are compiled as position-independent code. The runtime hides every
# symbol (CXX_VISIBILITY_PRESET hidden), so its PIC code needs no
# interposable calls (BENCHMARKS.md, "Python and Blender", has its frame
# time in this build); the baker is offline code.
set_target_properties(shellik_runtime shellik_baker PROPERTIES POSITION_INDEPENDENT_CODE ON)

# NO_EXTRAS: no LTO and no strip, the flags the rest of the build has; the
# hidden visibility pybind11 asks for is set here.
pybind11_add_module(shellik_python MODULE NO_EXTRAS
  src/module.cpp
  src/errors.cpp
  src/arrays.cpp
  src/runtime_bindings.cpp
  src/job_bindings.cpp
  src/bake_bindings.cpp
)
target_include_directories(shellik_python PRIVATE src)
target_link_libraries(shellik_python PRIVATE shellik::baker shellik::runtime shellik_warnings)
set_target_properties(shellik_python PROPERTIES
  OUTPUT_NAME shellik
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
# The folder a script puts on PYTHONPATH to import the built module.
set(SHELLIK_PYTHON_MODULE_DIR "${CMAKE_CURRENT_BINARY_DIR}" PARENT_SCOPE)
set(SHELLIK_PYTHON_MODULE_DIR "${CMAKE_CURRENT_BINARY_DIR}")

# Installed beside the system's other modules: lib/python3.X/dist-packages on
# Debian (whose python3 reads /usr/local/lib/python3.X/dist-packages),
# site-packages elsewhere.
if(Python_SITEARCH MATCHES "dist-packages")
  set(shellik_python_site "dist-packages")
else()
  set(shellik_python_site "site-packages")
endif()
set(SHELLIK_PYTHON_INSTALL_DIR "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/${shellik_python_site}"
    CACHE STRING "Where the Python module goes, relative to the prefix")
mark_as_advanced(SHELLIK_PYTHON_INSTALL_DIR)
if(SHELLIK_INSTALL)
  install(TARGETS shellik_python LIBRARY DESTINATION "${SHELLIK_PYTHON_INSTALL_DIR}" COMPONENT shellik_python)
endif()

if(SHELLIK_BUILD_TESTS)
  # Python's own runner (unittest), one CTest test per file, label `python`.
  # The content the tests bake and play is the build's own (content/).
  set(shellik_python_test_env
    "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}"
    "PYTHONDONTWRITEBYTECODE=1"
    "SHELLIK_CONTENT_DIR=${SHELLIK_CONTENT_DIR}"
    "SHELLIK_BAKE=$<TARGET_FILE:shellik-bake>"
    "SHELLIK_TEST_DATA_DIR=${SHELLIK_TEST_DATA_DIR}"
    "SHELLIK_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  foreach(name module bake runtime jobs refusals example)
    add_test(NAME Python.${name}
             COMMAND "${Python_EXECUTABLE}" -m unittest -v "test_${name}"
             WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}/tests/python")
    set_tests_properties(Python.${name} PROPERTIES LABELS python TIMEOUT 300 ENVIRONMENT "${shellik_python_test_env}")
  endforeach()
endif()

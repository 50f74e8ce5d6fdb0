# Whether the Python module (python/) and the Blender add-on (blender/) are
# built. Sets SHELLIK_PYTHON_ENABLED and SHELLIK_BLENDER_ENABLED.
#
#   SHELLIK_BUILD_PYTHON   AUTO (default): where pybind11, Python 3 (with its
#                          development files) and NumPy are found, in a
#                          top-level build with the baker, not under the
#                          sanitizers or the fuzzers (a Python interpreter does
#                          not load an ASan-instrumented module). ON: required.
#                          OFF: never.
#   SHELLIK_BUILD_BLENDER  AUTO (default): with the module. The add-on's zip
#                          needs nothing more; its tests (label `blender`) run
#                          where a `blender` executable is found and skip
#                          otherwise, unless SHELLIK_REQUIRE_BLENDER=1 is in
#                          the environment (tools/run-tests.sh --all).
#
# AUTO rather than a boolean default: a build folder configured before
# `tools/install-deps.sh` installed pybind11 picks the module up on the next
# configure instead of keeping a cached OFF.
set(SHELLIK_BUILD_PYTHON AUTO CACHE STRING "Build the Python module shellik (pybind11): AUTO, ON or OFF")
set_property(CACHE SHELLIK_BUILD_PYTHON PROPERTY STRINGS AUTO ON OFF)
set(SHELLIK_BUILD_BLENDER AUTO CACHE STRING "Package the Blender add-on (blender/) with the module as a zip: AUTO, ON or OFF")
set_property(CACHE SHELLIK_BUILD_BLENDER PROPERTY STRINGS AUTO ON OFF)

set(SHELLIK_PYTHON_ENABLED OFF)
set(SHELLIK_BLENDER_ENABLED OFF)
set(shellik_python_why "")
if(SHELLIK_BUILD_PYTHON STREQUAL "OFF")
  return()
endif()
if(NOT SHELLIK_BUILD_BAKER)
  set(shellik_python_why "it needs SHELLIK_BUILD_BAKER")
elseif(SHELLIK_SANITIZE OR SHELLIK_BUILD_FUZZERS)
  set(shellik_python_why "not under the sanitizers or the fuzzers")
elseif(NOT PROJECT_IS_TOP_LEVEL AND SHELLIK_BUILD_PYTHON STREQUAL "AUTO")
  set(shellik_python_why "not in an engine's build (add_subdirectory, FetchContent) unless asked for")
endif()
if(shellik_python_why STREQUAL "")
  # Blender as Debian ships it runs on the system's Python (/usr/bin/python3),
  # so the module is built for that one unless told otherwise
  # (-DPython_EXECUTABLE=...): a python3 earlier in PATH (pyenv, a venv) has
  # neither Debian's NumPy nor Blender's ABI guarantee.
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python 3.8 QUIET COMPONENTS Interpreter Development.Module NumPy)
  find_package(pybind11 2.6 CONFIG QUIET)
  if(NOT Python_Interpreter_FOUND OR NOT Python_Development.Module_FOUND)
    set(shellik_python_why "no Python 3 with its development files (python3-dev)")
  elseif(NOT Python_NumPy_FOUND)
    set(shellik_python_why "no NumPy for ${Python_EXECUTABLE} (python3-numpy)")
  elseif(NOT pybind11_FOUND)
    set(shellik_python_why "no pybind11 (pybind11-dev)")
  endif()
endif()
if(NOT shellik_python_why STREQUAL "")
  if(SHELLIK_BUILD_PYTHON STREQUAL "ON")
    message(FATAL_ERROR "shellik: SHELLIK_BUILD_PYTHON=ON, but ${shellik_python_why} (tools/install-deps.sh installs them)")
  endif()
  message(STATUS "shellik: the Python module and the Blender add-on are not built: ${shellik_python_why}")
  return()
endif()
set(SHELLIK_PYTHON_ENABLED ON)
message(STATUS "shellik: the Python module is built for ${Python_EXECUTABLE} (${Python_VERSION}, NumPy ${Python_NumPy_VERSION})")
if(NOT SHELLIK_BUILD_BLENDER STREQUAL "OFF")
  set(SHELLIK_BLENDER_ENABLED ON)
endif()

cmake_minimum_required(VERSION 3.25)
project(shellik VERSION 0.1.0 LANGUAGES CXX)

# As the top-level project everything is built, as before. Taken in by an
# engine (add_subdirectory, FetchContent) only the runtime is: it needs Eigen
# alone, and nothing else here is found, built or installed unless asked for.
# A runtime-only build of the project itself:
#   cmake -S . -B build -DSHELLIK_BUILD_VULKAN=OFF -DSHELLIK_BUILD_BAKER=OFF -DSHELLIK_BUILD_TESTS=OFF -DSHELLIK_BUILD_BENCHMARKS=OFF
option(SHELLIK_BUILD_VULKAN "Build the optional Vulkan compute upsampler (runtime/gpu, shaders/)" ${PROJECT_IS_TOP_LEVEL})
option(SHELLIK_BUILD_BAKER "Build the offline baker library and tools (tinygltf)" ${PROJECT_IS_TOP_LEVEL})
option(SHELLIK_BUILD_CONTENT "Build the project's own content (shapes, creature) and bake its assets"
       ${PROJECT_IS_TOP_LEVEL})
option(SHELLIK_BUILD_DEMO "Build shellik-demo (needs SHELLIK_BUILD_VULKAN and SHELLIK_BUILD_BAKER)" ${PROJECT_IS_TOP_LEVEL})
option(SHELLIK_BUILD_TESTS "Build the GoogleTest suite" ${PROJECT_IS_TOP_LEVEL})
option(SHELLIK_BUILD_BENCHMARKS "Build the Google Benchmark executables" ${PROJECT_IS_TOP_LEVEL})
option(SHELLIK_INSTALL "Generate the install rules and the CMake package" ${PROJECT_IS_TOP_LEVEL})
option(SHELLIK_WARNINGS_AS_ERRORS "Treat compiler warnings as errors (CI)" OFF)
option(SHELLIK_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(SHELLIK_FAST_TEST_BUILD "Compile the test programs' own code at -O1 (the libraries they test keep the build type's flags): ~30% off their compile time" ON)
# CHOLMOD's supernodal Cholesky (SuiteSparse; Debian: libsuitesparse-dev) as
# LinearSolver::kCholmod, for full-resolution solves (stills, cinematics,
# the baker's checks), with -DSHELLIK_WITH_CHOLMOD=ON where it is found.
# Licence: CHOLMOD's Supernodal module is GPL-2.0+ (its Core and Cholesky
# modules LGPL-2.1+): a runtime built with it is covered by the GPL
# (THIRD_PARTY_LICENSES.md). Without it kCholmod is refused at create().
# Off by default everywhere, so that a plain build of this MIT library links
# nothing under the GPL; the test command (tools/run-tests.sh) turns it on to
# test the path. Measured worth it only at the elephant's size (BENCHMARKS.md,
# "The paper's timing tables"): slower than the block Cholesky on the lion.
option(SHELLIK_WITH_CHOLMOD "Link CHOLMOD (SuiteSparse) for LinearSolver::kCholmod where it is found (GPL-2.0+: see THIRD_PARTY_LICENSES.md)"
       OFF)
option(SHELLIK_BUILD_FUZZERS "Build the libFuzzer targets (fuzz/, clang only; instruments the whole build)" OFF)

# Directory scope only (a subproject's own scope): no cache entry, nothing
# the consumer sees. The consumer gets C++20 from the targets' compile features.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)

# Project-wide warning flags, applied to our own targets only (never exported:
# targets link it as $<BUILD_INTERFACE:shellik_warnings>).
add_library(shellik_warnings INTERFACE)
# -Wno-restrict: GCC 12 reports a false positive inside std::string's own
# operator+ at -O2 (GCC bug 105651); it is not about our code.
target_compile_options(shellik_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>
  $<$<BOOL:${SHELLIK_WARNINGS_AS_ERRORS}>:-Werror>)
if(SHELLIK_SANITIZE)
  # float-cast-overflow is not part of -fsanitize=undefined in GCC: a corrupt
  # asset's huge float must not become an index or a count unnoticed.
  target_compile_options(shellik_warnings INTERFACE -fsanitize=address,undefined,float-cast-overflow
                         -fno-omit-frame-pointer)
  target_link_options(shellik_warnings INTERFACE -fsanitize=address,undefined,float-cast-overflow)
endif()

if(SHELLIK_BUILD_FUZZERS)
  # Everything the fuzzers reach is instrumented for coverage, ASan and UBSan;
  # the fuzz targets themselves link libFuzzer (fuzz/CMakeLists.txt).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Real third-party test data (meshes, pose sets, skinned clips): never
# committed, looked for beside the clone. The tests and benchmarks that need
# it skip, saying so, when it is absent; the test run's last line counts them.
# (SHELLIK_SHARED_DATA_DIR was its name before 0.1; a cache that has it keeps its value.)
if(SHELLIK_BUILD_TESTS OR SHELLIK_BUILD_BENCHMARKS)
  if(DEFINED SHELLIK_SHARED_DATA_DIR)
    set(shellik_default_test_data "${SHELLIK_SHARED_DATA_DIR}")
  else()
    set(shellik_default_test_data "${PROJECT_SOURCE_DIR}/../shared/data")
  endif()
  set(SHELLIK_TEST_DATA_DIR "${shellik_default_test_data}" CACHE PATH
      "Folder of the real test meshes, pose sets and clips (see ../shared/data/MANIFEST.md)")
endif()

# An engine that already has an Eigen3::Eigen target (its own copy, a
# vendored one) keeps it; otherwise the system's.
if(NOT TARGET Eigen3::Eigen)
  find_package(Eigen3 3.4 REQUIRED NO_MODULE)
endif()

set(SHELLIK_HAVE_CHOLMOD OFF)
if(SHELLIK_WITH_CHOLMOD)
  list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
  find_package(ShellikCHOLMOD)
  if(ShellikCHOLMOD_FOUND)
    set(SHELLIK_HAVE_CHOLMOD ON)
  else()
    message(STATUS "shellik: CHOLMOD not found (libsuitesparse-dev): LinearSolver::kCholmod left out")
  endif()
endif()
add_subdirectory(runtime)
if(SHELLIK_BUILD_VULKAN)
  find_package(Vulkan REQUIRED)
  add_subdirectory(shaders)
  add_subdirectory(runtime/gpu)
endif()
if(SHELLIK_BUILD_BAKER)
  find_package(TinyGLTF REQUIRED)
  add_subdirectory(baker)
  # shellik_bake_asset() for the project's own content and for an engine
  # that took shellik in with add_subdirectory (the package ships it too).
  include(cmake/ShellikBake.cmake)
endif()
# The tests, benchmarks and demo use the content library (shapes, tracks).
if(SHELLIK_BUILD_CONTENT OR SHELLIK_BUILD_TESTS OR SHELLIK_BUILD_BENCHMARKS OR SHELLIK_BUILD_DEMO)
  add_subdirectory(content)
endif()
if(SHELLIK_BUILD_DEMO OR SHELLIK_BUILD_TESTS OR SHELLIK_BUILD_BENCHMARKS)
  add_subdirectory(demo)
endif()
if(SHELLIK_BUILD_TESTS)
  if(BUILD_SHARED_LIBS)
    # The white-box tests link the runtime's internals, which a shared runtime
    # hides; CTest's Embedding.installed tests a shared build on its own.
    message(FATAL_ERROR "shellik: BUILD_SHARED_LIBS=ON needs SHELLIK_BUILD_TESTS=OFF")
  endif()
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(SHELLIK_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
# The Python module `shellik` (python/, pybind11) and the Blender add-on
# (blender/, packaged as a zip with the module): AUTO builds them where
# pybind11, Python and NumPy are found (docs/python_and_blender.md).
include(cmake/ShellikPython.cmake)
if(SHELLIK_PYTHON_ENABLED)
  add_subdirectory(python)
  if(SHELLIK_BLENDER_ENABLED)
    add_subdirectory(blender)
  endif()
endif()
if(SHELLIK_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(SHELLIK_INSTALL)
  include(cmake/install.cmake)
endif()

cmake_minimum_required(VERSION 3.25)
project(shellik VERSION 0.1.0 LANGUAGES CXX)

# A runtime-only build (what an engine embeds) needs Eigen alone:
#   cmake -S . -B build -DSHELLIK_BUILD_VULKAN=OFF -DSHELLIK_BUILD_BAKER=OFF -DSHELLIK_BUILD_TESTS=OFF -DSHELLIK_BUILD_BENCHMARKS=OFF
option(SHELLIK_BUILD_VULKAN "Build the optional Vulkan compute upsampler (runtime/gpu, shaders/)" ON)
option(SHELLIK_BUILD_BAKER "Build the offline baker library and tools (tinygltf)" ON)
option(SHELLIK_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SHELLIK_BUILD_BENCHMARKS "Build the Google Benchmark executables" ON)
option(SHELLIK_WARNINGS_AS_ERRORS "Treat compiler warnings as errors (CI)" OFF)
option(SHELLIK_SANITIZE "Build with AddressSanitizer and UBSan" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Project-wide warning flags, applied to our own targets only.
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

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

add_subdirectory(runtime)
if(SHELLIK_BUILD_VULKAN)
  find_package(Vulkan REQUIRED)
  add_subdirectory(shaders)
  add_subdirectory(runtime/gpu)
endif()
add_subdirectory(content)
if(SHELLIK_BUILD_BAKER)
  find_package(TinyGLTF REQUIRED)
  add_subdirectory(baker)
endif()
add_subdirectory(demo)
if(SHELLIK_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(SHELLIK_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

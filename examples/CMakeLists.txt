# A game engine's view of shellik: the whole integration, in a consumer's own
# CMake project. Two ways in:
#   installed:       cmake -S examples -B b -DCMAKE_PREFIX_PATH=<shellik prefix>
#   add_subdirectory: cmake -S examples -B b -DSHELLIK_SOURCE_DIR=<shellik clone>
# Then: b/shellik_cpp_consumer [ASSET.shk], b/shellik_c_consumer [ASSET.shk].
# tests/embedding runs both ways in CI.
cmake_minimum_required(VERSION 3.25)
project(shellik_consumer LANGUAGES C CXX)

# The engine's own language level: shellik::runtime raises it to C++20 for
# the targets that link it (its compile features are public).
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)

if(SHELLIK_SOURCE_DIR)
  # An engine with its own Eigen target (here: the system's headers under the
  # engine's name) keeps it; shellik does not look for Eigen again.
  if(SHELLIK_CONSUMER_OWN_EIGEN)
    add_library(Eigen3::Eigen INTERFACE IMPORTED)
    target_include_directories(Eigen3::Eigen INTERFACE "${SHELLIK_CONSUMER_OWN_EIGEN}")
  endif()
  add_subdirectory("${SHELLIK_SOURCE_DIR}" shellik)
else()
  find_package(shellik 0.1 CONFIG REQUIRED)
endif()

add_executable(shellik_cpp_consumer cpp_consumer.cpp)
target_link_libraries(shellik_cpp_consumer PRIVATE shellik::runtime)

add_executable(shellik_c_consumer c_consumer.c)
target_link_libraries(shellik_c_consumer PRIVATE shellik::runtime)
# A static runtime inside a C program: CMake links with the C++ driver, since
# the library's language is C++.

# A game engine's view of shellik: the whole integration, in a consumer's own
# CMake project. Three ways in:
#   installed:        cmake -S examples -B b -DCMAKE_PREFIX_PATH=<shellik prefix>
#   add_subdirectory: cmake -S examples -B b -DSHELLIK_SOURCE_DIR=<shellik clone>
#   FetchContent:     cmake -S examples -B b -DSHELLIK_FETCH_REPOSITORY=<url or path> -DSHELLIK_FETCH_TAG=<commit>
# Any of them with -DSHELLIK_CONSUMER_BAKE_INPUT=<mesh.glb> [-DSHELLIK_CONSUMER_BAKE_DESCRIPTION=<bake.json>]
# also bakes b/consumer_asset.shk (the baker must be there: FetchContent builds it).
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
elseif(SHELLIK_FETCH_REPOSITORY)
  # FetchContent from a clone (a URL or a path) at a tag or commit, with the
  # baker, so that this build can bake its own assets.
  include(FetchContent)
  set(SHELLIK_BUILD_BAKER ON)
  FetchContent_Declare(shellik GIT_REPOSITORY "${SHELLIK_FETCH_REPOSITORY}" GIT_TAG "${SHELLIK_FETCH_TAG}")
  FetchContent_MakeAvailable(shellik)
else()
  find_package(shellik 0.1 CONFIG REQUIRED)
endif()

# An asset baked by this build (shellik_bake_asset, needs the baker): edits to
# the mesh or its description rebake it, an untouched one is not rebaked.
if(SHELLIK_CONSUMER_BAKE_INPUT)
  shellik_bake_asset(OUTPUT consumer_asset.shk INPUT "${SHELLIK_CONSUMER_BAKE_INPUT}"
                     DESCRIPTION "${SHELLIK_CONSUMER_BAKE_DESCRIPTION}" LEVELS 60 TARGET consumer_asset)
endif()

add_executable(shellik_cpp_consumer cpp_consumer.cpp)
target_link_libraries(shellik_cpp_consumer PRIVATE shellik::runtime)

add_executable(shellik_c_consumer c_consumer.c)
target_link_libraries(shellik_c_consumer PRIVATE shellik::runtime)
# A static runtime inside a C program: CMake links with the C++ driver, since
# the library's language is C++.

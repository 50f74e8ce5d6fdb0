# shellik in an OGRE 1.12 scene, as an engine team would take it in: shellik
# only from an install prefix (find_package(shellik CONFIG REQUIRED)), OGRE
# from the system. docs/ENGINE_INTEGRATION.md walks through the code.
#
#   cmake -S examples/ogre -B b -DCMAKE_PREFIX_PATH=<shellik prefix>
#   cmake --build b
#   xvfb-run -a b/shellik_ogre_sample --asset creature.shk --track creature.track.json \
#       --herd 6 --frames 60 --out frames --check
#
# tests/ogre/ogre_sample.cmake builds and runs it in CI (test Embedding.ogre_sample).
cmake_minimum_required(VERSION 3.25)
project(shellik_ogre_sample LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  # The upsampling cost this sample prints means nothing unoptimised.
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(OGRE 1.12 CONFIG REQUIRED)
find_package(shellik 0.1 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)  # the foot track's JSON

add_executable(shellik_ogre_sample
  main.cpp
  options.cpp
  foot_track.cpp
  ogre_app.cpp
  character_mesh.cpp
  character.cpp
  herd_listener.cpp
  frame_check.cpp)
# OGRE's and shellik's headers come from imported targets, hence as system
# headers: the warnings are this sample's own.
target_compile_options(shellik_ogre_sample PRIVATE -Wall -Wextra)
target_link_libraries(shellik_ogre_sample PRIVATE shellik::runtime OgreMain nlohmann_json::nlohmann_json)
# Where OGRE's plugins and media are on this system: the sample loads them
# programmatically (no plugins.cfg, no config dialog).
target_compile_definitions(shellik_ogre_sample PRIVATE
  SHELLIK_OGRE_PLUGIN_DIR="${OGRE_PLUGIN_DIR}")

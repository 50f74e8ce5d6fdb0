# libFuzzer targets (issue 14), built with -DSHELLIK_BUILD_FUZZERS=ON and
# clang (the top-level CMakeLists instruments the whole build with
# -fsanitize=fuzzer-no-link,address,undefined). One executable per target:
#   fuzz_asset            Asset::open, then instances, solves, upsampling
#   fuzz_asset_crc        the same behind a custom mutator that repairs the
#                         header's size and CRC, so mutations reach the sections
#   fuzz_gltf_poses       glTF / GLB pose-set import (morph targets)
#   fuzz_gltf_skinned     skinned glTF / GLB import
#   fuzz_obj              OBJ pose-set import
#   fuzz_assimp           the Assimp importer (X, SMD, MD2, MS3D, FBX, ...),
#                         seeded from Debian's assimp-testmodels
#   fuzz_bake_description the bake description JSON
#   fuzz_track            the demo's track JSON, against the creature
# Seed corpora: ${PROJECT_BINARY_DIR}/fuzz/corpus/<target>, made by the
# shellik_fuzz_corpora target from the project's own content: this build's
# (SHELLIK_CONTENT_DIR) or, given SHELLIK_FUZZ_CONTENT_DIR, another build's
# baked content, so that the fuzz build need not bake it again under the
# sanitizers. `cmake --build B --target shellik_fuzzers` builds the fuzzers
# and the corpora only; tools/run-fuzzers.sh runs each for a while (CI smoke
# from tools/run-tests.sh, BENCHMARKS.md for the long runs).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SHELLIK_BUILD_FUZZERS needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
if(NOT SHELLIK_BUILD_BAKER OR NOT SHELLIK_BUILD_CONTENT)
  message(FATAL_ERROR "SHELLIK_BUILD_FUZZERS needs SHELLIK_BUILD_BAKER and SHELLIK_BUILD_CONTENT (the importers, the seeds)")
endif()
find_package(nlohmann_json 3 REQUIRED)
set(SHELLIK_FUZZ_CONTENT_DIR "" CACHE PATH
    "Baked content (creature.shk, bar.shk, ...) to seed from; empty: this build's own (SHELLIK_CONTENT_DIR)")
if(SHELLIK_FUZZ_CONTENT_DIR)
  set(content "${SHELLIK_FUZZ_CONTENT_DIR}")
  set(content_dependency "")
else()
  set(content "${SHELLIK_CONTENT_DIR}")
  set(content_dependency shellik_content_assets)
endif()

add_library(shellik_fuzz_support STATIC fuzz_support.cpp)
target_link_libraries(shellik_fuzz_support PUBLIC shellik::runtime PRIVATE shellik_warnings)

function(shellik_add_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE shellik_fuzz_support ${ARGN} shellik_warnings)
endfunction()
shellik_add_fuzzer(fuzz_asset)
shellik_add_fuzzer(fuzz_asset_crc)
shellik_add_fuzzer(fuzz_gltf_poses shellik::baker)
shellik_add_fuzzer(fuzz_gltf_skinned shellik::baker)
shellik_add_fuzzer(fuzz_obj shellik::baker)
if(SHELLIK_BAKER_ASSIMP)
  shellik_add_fuzzer(fuzz_assimp shellik::baker)
endif()
shellik_add_fuzzer(fuzz_bake_description shellik::baker)
# The demo's parser, compiled in (shellik_demo_core needs Vulkan-free parts only,
# but is not built without the demo).
add_executable(fuzz_track fuzz_track.cpp ${PROJECT_SOURCE_DIR}/demo/track.cpp)
target_include_directories(fuzz_track PRIVATE ${PROJECT_SOURCE_DIR}/demo)
target_link_options(fuzz_track PRIVATE -fsanitize=fuzzer)
target_link_libraries(fuzz_track PRIVATE shellik::runtime nlohmann_json::nlohmann_json shellik_warnings)
target_compile_definitions(fuzz_track PRIVATE SHELLIK_FUZZ_TRACK_ASSET="${content}/creature.shk")

# Seed corpora from the build's content.
add_executable(shellik_fuzz_make_seeds make_seeds.cpp)
target_link_libraries(shellik_fuzz_make_seeds PRIVATE shellik::content shellik::baker shellik_warnings)
set(corpus "${PROJECT_BINARY_DIR}/fuzz/corpus")
set(shared_skinned "${PROJECT_SOURCE_DIR}/../shared/data/skinned")
# Small real files of the formats the Assimp path reads (when the corpus is
# installed): text and binary X, SMD, MD2, MS3D, Collada, FBX.
set(assimp_models /usr/share/assimp/models)
set(assimp_seeds "SMD/triangle.smd|X/test_cube_*.x|MD2/*.md2|MS3D/twospheres.ms3d|Collada/box_nested_animation.dae|FBX/huesitos.fbx|B3D/*.b3d")
add_custom_command(OUTPUT "${corpus}/.stamp"
  COMMAND ${CMAKE_COMMAND} -E make_directory "${corpus}/fuzz_asset" "${corpus}/fuzz_asset_crc" "${corpus}/fuzz_gltf_poses"
          "${corpus}/fuzz_gltf_skinned" "${corpus}/fuzz_obj" "${corpus}/fuzz_bake_description" "${corpus}/fuzz_track"
          "${corpus}/fuzz_assimp"
  COMMAND ${CMAKE_COMMAND} "-DFROM=${assimp_models}" "-DTO=${corpus}/fuzz_assimp" "-DPATTERNS=${assimp_seeds}"
          -P "${CMAKE_CURRENT_SOURCE_DIR}/copy_small_files.cmake"
  COMMAND ${CMAKE_COMMAND} -E copy "${content}/bar.glb" "${content}/helix.glb" "${content}/creature.glb"
          "${corpus}/fuzz_gltf_poses"
  COMMAND ${CMAKE_COMMAND} -E copy "${content}/bar.glb" "${corpus}/fuzz_gltf_skinned"
  COMMAND ${CMAKE_COMMAND} "-DFROM=${shared_skinned}" "-DTO=${corpus}/fuzz_gltf_skinned"
          -P "${CMAKE_CURRENT_SOURCE_DIR}/copy_small_files.cmake"
  COMMAND shellik_fuzz_make_seeds "${corpus}"
  COMMAND ${CMAKE_COMMAND} -E copy_directory "${corpus}/obj" "${corpus}/fuzz_obj"
  COMMAND ${CMAKE_COMMAND} -E copy_directory "${corpus}/shk" "${corpus}/fuzz_asset"
  COMMAND ${CMAKE_COMMAND} -E copy_directory "${corpus}/shk" "${corpus}/fuzz_asset_crc"
  COMMAND ${CMAKE_COMMAND} -E copy_directory "${corpus}/glb" "${corpus}/fuzz_gltf_poses"
  COMMAND ${CMAKE_COMMAND} -E rm -rf "${corpus}/obj" "${corpus}/shk" "${corpus}/glb"
  COMMAND ${CMAKE_COMMAND} -E copy "${content}/creature.bake.json" "${content}/bar.bake.json" "${content}/helix.bake.json"
          "${content}/gallop.bake.json" "${corpus}/fuzz_bake_description"
  COMMAND ${CMAKE_COMMAND} -E copy "${content}/creature.track.json" "${corpus}/fuzz_track"
  COMMAND ${CMAKE_COMMAND} -E touch "${corpus}/.stamp"
  DEPENDS ${content_dependency} shellik_fuzz_make_seeds
  COMMENT "Seeding the fuzz corpora from the project's content"
  VERBATIM)
add_custom_target(shellik_fuzz_corpora ALL DEPENDS "${corpus}/.stamp")
add_custom_target(shellik_fuzzers DEPENDS fuzz_asset fuzz_asset_crc fuzz_gltf_poses fuzz_gltf_skinned fuzz_obj
                  fuzz_bake_description fuzz_track shellik_fuzz_corpora)
if(TARGET fuzz_assimp)
  add_dependencies(shellik_fuzzers fuzz_assimp)
endif()

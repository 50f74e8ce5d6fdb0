# shellik-demo: the player (docs/DEMO.md). It needs the Vulkan module
# (the GPU upsampler), tinygltf (--export), GLFW (the window), CLI11 and
# nlohmann-json; without the Vulkan module or the baker (tinygltf, and the
# glTF writer's pieces it shares with the baker's export) it is not built.

# The Vulkan helpers that the demo's device and the GPU tests' and benchmark's
# headless device (tests/gpu/vk_test_device.h) share: vk_support.h. Built
# with the Vulkan module, also where the demo itself is not.
if(TARGET shellik::gpu)
  add_library(shellik_vk_support STATIC vk_support.cpp)
  target_include_directories(shellik_vk_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(shellik_vk_support PUBLIC Vulkan::Vulkan PRIVATE shellik_warnings)
endif()

# The demo's tests need the demo itself.
if(NOT SHELLIK_BUILD_DEMO AND NOT SHELLIK_BUILD_TESTS)
  return()
endif()
if(NOT TARGET shellik::gpu OR NOT TARGET shellik::baker)
  message(STATUS "shellik: shellik-demo needs SHELLIK_BUILD_VULKAN and SHELLIK_BUILD_BAKER; not built")
  return()
endif()
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 2 REQUIRED)
find_package(glfw3 3.3 REQUIRED)

# The renderer's shaders (shaders/demo_*), compiled with glslangValidator and
# embedded as SPIR-V words (shaders/compile_shaders.cmake):
# demo_mesh.vert -> <shellik/demo/spirv/demo_mesh_vert.spv.h>, kDemoMeshVert.
include(${PROJECT_SOURCE_DIR}/shaders/compile_shaders.cmake)
set(demo_spirv_headers "")
shellik_compile_shaders(demo_spirv_headers KEEP_EXTENSION
  OUTPUT_DIR "${CMAKE_CURRENT_BINARY_DIR}/include/shellik/demo/spirv"
  SOURCES demo_mesh.vert demo_mesh.frag demo_line.vert demo_line.frag)
add_custom_target(shellik_demo_shaders_compile DEPENDS ${demo_spirv_headers})

# The parts without Vulkan (tracks, playback, glTF export, errors against a
# truth): the tests link them.
add_library(shellik_demo_core STATIC track.cpp player.cpp export_glb.cpp truth.cpp)
target_include_directories(shellik_demo_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(shellik_demo_core PUBLIC shellik::runtime
                      PRIVATE shellik::baker nlohmann_json::nlohmann_json TinyGLTF::TinyGLTF shellik_warnings)

add_executable(shellik-demo shellik_demo.cpp vk_context.cpp upsampler.cpp renderer.cpp scene.cpp text.cpp
               headless.cpp side_by_side.cpp window.cpp)
add_dependencies(shellik-demo shellik_demo_shaders_compile)
target_include_directories(shellik-demo PRIVATE "${CMAKE_CURRENT_BINARY_DIR}/include")
target_link_libraries(shellik-demo PRIVATE shellik_demo_core shellik_vk_support shellik::gpu glfw CLI11::CLI11
                      nlohmann_json::nlohmann_json shellik_warnings)
if(DEFINED SHELLIK_CONTENT_DIR)
  target_compile_definitions(shellik-demo PRIVATE SHELLIK_CONTENT_DIR="${SHELLIK_CONTENT_DIR}")
else()
  target_compile_definitions(shellik-demo PRIVATE SHELLIK_CONTENT_DIR="${PROJECT_BINARY_DIR}/content")
endif()
# What the demo plays without arguments: the project's creature, baked by content/.
if(TARGET shellik_content_assets)
  add_dependencies(shellik-demo shellik_content_assets)
endif()

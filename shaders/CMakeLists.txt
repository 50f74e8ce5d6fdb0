# The upsampler's compute shaders, compiled to SPIR-V at build time with
# glslangValidator (Debian glslang-tools) and embedded in shellik_gpu as word
# arrays (compile_shaders.cmake). Target: shellik_shaders, an interface
# library whose include directory holds the generated <name>.spv.h headers.
include(compile_shaders.cmake)

set(generated_headers "")
shellik_compile_shaders(generated_headers
  OUTPUT_DIR "${CMAKE_CURRENT_BINARY_DIR}/include/shellik/gpu/spirv"
  SOURCES upsample_positions.comp upsample_fan_normals.comp
  DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/upsample_layout.glsl")

add_custom_target(shellik_shaders_compile DEPENDS ${generated_headers})
add_library(shellik_shaders INTERFACE)
target_include_directories(shellik_shaders INTERFACE "${CMAKE_CURRENT_BINARY_DIR}/include")
add_dependencies(shellik_shaders shellik_shaders_compile)

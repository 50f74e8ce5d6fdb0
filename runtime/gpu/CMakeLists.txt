# The optional Vulkan compute upsampler (shellik::gpu): the GPU twin of the
# runtime's UpsampleJob. Links the Vulkan loader; its shaders come from
# shaders/ (compiled and embedded at build time).
add_library(shellik_gpu
  src/upsample_pass.cpp
  src/vk_buffers.cpp
)
add_library(shellik::gpu ALIAS shellik_gpu)
target_include_directories(shellik_gpu PUBLIC include PRIVATE src)
target_link_libraries(shellik_gpu PUBLIC shellik::runtime Vulkan::Vulkan
                      PRIVATE shellik_shaders shellik_warnings)

# The optional Vulkan compute upsampler (shellik::gpu): the GPU twin of the
# runtime's UpsampleJob. Links the Vulkan loader; its shaders come from
# shaders/ (compiled and embedded at build time).
add_library(shellik_gpu
  src/gpu_layout.cpp
  src/upsample_pass.cpp
  src/vk_buffers.cpp
)
add_library(shellik::gpu ALIAS shellik_gpu)
target_include_directories(shellik_gpu PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}> PRIVATE src)
target_compile_features(shellik_gpu PUBLIC cxx_std_20)
target_link_libraries(shellik_gpu PUBLIC shellik::runtime Vulkan::Vulkan
                      PRIVATE $<BUILD_INTERFACE:shellik_shaders> $<BUILD_INTERFACE:shellik_warnings>)
# A tool-side library (default visibility; the FFI library is the runtime).
# A Windows DLL of it exports every symbol too, as ELF's default visibility
# does, instead of none (it has no export macros of its own).
set_target_properties(shellik_gpu PROPERTIES EXPORT_NAME gpu WINDOWS_EXPORT_ALL_SYMBOLS ON VERSION ${PROJECT_VERSION}
                      SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})

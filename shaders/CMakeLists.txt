# The upsampler's compute shaders, compiled to SPIR-V at build time with
# glslangValidator (Debian glslang-tools) and embedded in shellik_gpu as word
# arrays (embed_spirv.cmake). Target: shellik_shaders, an interface library
# whose include directory holds the generated <name>.spv.h headers.
find_program(SHELLIK_GLSLANG_VALIDATOR NAMES glslangValidator
             HINTS "${Vulkan_GLSLANG_VALIDATOR_EXECUTABLE}" REQUIRED)

set(shader_sources upsample_skin.comp upsample_normals.comp)
set(shader_includes "${CMAKE_CURRENT_SOURCE_DIR}/upsample_common.glsl")
set(generated_dir "${CMAKE_CURRENT_BINARY_DIR}/include/shellik/gpu/spirv")
file(MAKE_DIRECTORY "${generated_dir}")

set(generated_headers "")
foreach(source IN LISTS shader_sources)
  get_filename_component(stem "${source}" NAME_WE)
  # upsample_skin -> kUpsampleSkin
  string(REPLACE "_" ";" parts "${stem}")
  set(name "k")
  foreach(part IN LISTS parts)
    string(SUBSTRING "${part}" 0 1 first)
    string(TOUPPER "${first}" first)
    string(SUBSTRING "${part}" 1 -1 rest)
    string(APPEND name "${first}${rest}")
  endforeach()
  set(spv "${CMAKE_CURRENT_BINARY_DIR}/${stem}.spv")
  set(header "${generated_dir}/${stem}.spv.h")
  add_custom_command(
    OUTPUT "${header}"
    COMMAND "${SHELLIK_GLSLANG_VALIDATOR}" -V --target-env vulkan1.0 -o "${spv}"
            "${CMAKE_CURRENT_SOURCE_DIR}/${source}"
    COMMAND "${CMAKE_COMMAND}" -DINPUT=${spv} -DOUTPUT=${header} -DNAME=${name}
            -P "${CMAKE_CURRENT_SOURCE_DIR}/embed_spirv.cmake"
    DEPENDS "${source}" ${shader_includes} embed_spirv.cmake
    COMMENT "Compiling and embedding shader ${source}"
    VERBATIM)
  list(APPEND generated_headers "${header}")
endforeach()

add_custom_target(shellik_shaders_compile DEPENDS ${generated_headers})
add_library(shellik_shaders INTERFACE)
target_include_directories(shellik_shaders INTERFACE "${CMAKE_CURRENT_BINARY_DIR}/include")
add_dependencies(shellik_shaders shellik_shaders_compile)

# shellik_compile_shaders(<headers_var> OUTPUT_DIR <dir> SOURCES <file>... [DEPENDS <file>...] [KEEP_EXTENSION])
#
# Compiles each GLSL source of shaders/ to SPIR-V with glslangValidator
# (Debian glslang-tools) and embeds it as a word array (embed_spirv.cmake):
# OUTPUT_DIR/<stem>.spv.h declaring k<Stem> in CamelCase. The stem is the file
# name without its extension (upsample_positions.comp -> upsample_positions.spv.h,
# kUpsamplePositions), or with it when KEEP_EXTENSION is given (demo_mesh.vert ->
# demo_mesh_vert.spv.h, kDemoMeshVert: a vertex and a fragment shader share a
# name). The generated headers are appended to <headers_var>.
include_guard(GLOBAL)
find_program(SHELLIK_GLSLANG_VALIDATOR NAMES glslangValidator
             HINTS "${Vulkan_GLSLANG_VALIDATOR_EXECUTABLE}" REQUIRED)

function(shellik_compile_shaders headers_var)
  cmake_parse_arguments(ARG "KEEP_EXTENSION" "OUTPUT_DIR" "SOURCES;DEPENDS" ${ARGN})
  set(shader_dir "${CMAKE_CURRENT_FUNCTION_LIST_DIR}")  # shaders/, whoever calls
  file(MAKE_DIRECTORY "${ARG_OUTPUT_DIR}")
  set(headers ${${headers_var}})
  foreach(source IN LISTS ARG_SOURCES)
    if(ARG_KEEP_EXTENSION)
      string(REPLACE "." "_" stem "${source}")
    else()
      get_filename_component(stem "${source}" NAME_WE)
    endif()
    string(REPLACE "_" ";" parts "${stem}")
    set(name "k")
    foreach(part IN LISTS parts)
      string(SUBSTRING "${part}" 0 1 first)
      string(TOUPPER "${first}" first)
      string(SUBSTRING "${part}" 1 -1 rest)
      string(APPEND name "${first}${rest}")
    endforeach()
    set(input "${shader_dir}/${source}")
    set(spv "${CMAKE_CURRENT_BINARY_DIR}/${stem}.spv")
    set(header "${ARG_OUTPUT_DIR}/${stem}.spv.h")
    add_custom_command(
      OUTPUT "${header}"
      COMMAND "${SHELLIK_GLSLANG_VALIDATOR}" -V --target-env vulkan1.0 -o "${spv}" "${input}"
      COMMAND "${CMAKE_COMMAND}" -DINPUT=${spv} -DOUTPUT=${header} -DNAME=${name}
              -P "${shader_dir}/embed_spirv.cmake"
      DEPENDS "${input}" ${ARG_DEPENDS} "${shader_dir}/embed_spirv.cmake"
      COMMENT "Compiling and embedding shader ${source}"
      VERBATIM)
    list(APPEND headers "${header}")
  endforeach()
  set(${headers_var} ${headers} PARENT_SCOPE)
endfunction()

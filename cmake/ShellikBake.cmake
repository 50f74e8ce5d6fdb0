# shellik_bake_asset(): bake a render mesh and its example poses into a
# shellik asset as part of an engine's build (issue 13). Shipped with the
# package (find_package(shellik) includes it) and usable after
# add_subdirectory(shellik) with the baker built (SHELLIK_BUILD_BAKER=ON).
#
#   shellik_bake_asset(OUTPUT <asset.shk> INPUT <mesh.glb|.gltf|.obj>
#                      [DESCRIPTION <bake.json>] [LEVELS <count>...]
#                      [HANDLES <NAME=V,V,...>...] [POSES <pose.obj>...]
#                      [OPTIONS <more shellik-bake arguments>...]
#                      [DEPENDS <more inputs>...] [TARGET <name>])
#
# One custom command per asset: it depends on its input, its description,
# its poses, DEPENDS (e.g. a .gltf's .bin buffers) and the baker itself, so
# an edit to any of them rebakes, an untouched asset does not, and the build
# tool's -j bakes several assets at once. Relative INPUT, DESCRIPTION, POSES
# and DEPENDS are taken from the current source folder, a relative OUTPUT
# from the current binary folder (as add_custom_command does). The baker
# writes atomically: a failed bake fails the build and leaves no asset.
# TARGET adds a target of that name, built by ALL, that makes the asset;
# without it, list OUTPUT among some target's sources or DEPENDS.
include_guard(GLOBAL)

function(shellik_bake_asset)
  cmake_parse_arguments(PARSE_ARGV 0 arg "" "OUTPUT;INPUT;DESCRIPTION;TARGET"
                        "LEVELS;HANDLES;POSES;OPTIONS;DEPENDS")
  if(arg_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "shellik_bake_asset: unknown arguments: ${arg_UNPARSED_ARGUMENTS}")
  endif()
  foreach(required OUTPUT INPUT)
    if(NOT arg_${required})
      message(FATAL_ERROR "shellik_bake_asset: ${required} is required")
    endif()
  endforeach()
  if(TARGET shellik::shellik-bake)
    set(baker shellik::shellik-bake)
  else()
    message(FATAL_ERROR "shellik_bake_asset: no baker. Build shellik with SHELLIK_BUILD_BAKER=ON "
                        "(add_subdirectory) or install a shellik that has bin/shellik-bake (find_package).")
  endif()

  cmake_path(ABSOLUTE_PATH arg_INPUT BASE_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}" OUTPUT_VARIABLE input)
  cmake_path(ABSOLUTE_PATH arg_OUTPUT BASE_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}" OUTPUT_VARIABLE output)
  set(command "$<TARGET_FILE:${baker}>" "${input}" -o "${output}" -q)
  set(depends "${input}")
  if(arg_DESCRIPTION)
    cmake_path(ABSOLUTE_PATH arg_DESCRIPTION BASE_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}" OUTPUT_VARIABLE description)
    list(APPEND command --description "${description}")
    list(APPEND depends "${description}")
  endif()
  if(arg_LEVELS)
    list(JOIN arg_LEVELS "," levels)
    list(APPEND command --levels "${levels}")
  endif()
  foreach(handle IN LISTS arg_HANDLES)
    list(APPEND command --handle "${handle}")
  endforeach()
  foreach(pose IN LISTS arg_POSES)
    cmake_path(ABSOLUTE_PATH pose BASE_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}" OUTPUT_VARIABLE pose_path)
    list(APPEND command --pose "${pose_path}")
    list(APPEND depends "${pose_path}")
  endforeach()
  foreach(extra IN LISTS arg_DEPENDS)
    cmake_path(ABSOLUTE_PATH extra BASE_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}" OUTPUT_VARIABLE extra_path)
    list(APPEND depends "${extra_path}")
  endforeach()
  list(APPEND command ${arg_OPTIONS})

  cmake_path(GET output FILENAME name)
  add_custom_command(OUTPUT "${output}"
    COMMAND ${command}
    DEPENDS ${depends} ${baker}
    COMMENT "Baking ${name}"
    VERBATIM)
  if(arg_TARGET)
    add_custom_target(${arg_TARGET} ALL DEPENDS "${output}")
  endif()
endfunction()

# The Blender add-on (Blender 3.4 as Debian ships it, on the system's Python):
# its Python files and the compiled module, packaged as the zip Blender's
# Preferences > Add-ons > Install... takes (build/blender/shellik_blender.zip).
set(shellik_addon_files
  __init__.py
  properties.py
  session.py
  operators.py
  panels.py
  mesh_io.py
  lib.py
)
set(shellik_addon_stage "${CMAKE_CURRENT_BINARY_DIR}/stage/shellik_blender")
set(shellik_addon_zip "${CMAKE_CURRENT_BINARY_DIR}/shellik_blender.zip")
file(MAKE_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}/stage")
set(shellik_addon_sources "")
set(shellik_addon_copy_commands "")
foreach(f ${shellik_addon_files})
  list(APPEND shellik_addon_sources "${CMAKE_CURRENT_SOURCE_DIR}/shellik_blender/${f}")
endforeach()
add_custom_command(OUTPUT "${shellik_addon_zip}"
  COMMAND "${CMAKE_COMMAND}" -E rm -rf "${shellik_addon_stage}"
  COMMAND "${CMAKE_COMMAND}" -E make_directory "${shellik_addon_stage}"
  COMMAND "${CMAKE_COMMAND}" -E copy ${shellik_addon_sources} "${shellik_addon_stage}/"
  COMMAND "${CMAKE_COMMAND}" -E copy "$<TARGET_FILE:shellik_python>" "${shellik_addon_stage}/"
  COMMAND "${CMAKE_COMMAND}" -E copy "${PROJECT_SOURCE_DIR}/LICENSE" "${shellik_addon_stage}/LICENSE"
  COMMAND "${CMAKE_COMMAND}" -E rm -f "${shellik_addon_zip}"
  COMMAND "${CMAKE_COMMAND}" -E tar cf "${shellik_addon_zip}" --format=zip shellik_blender
  WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}/stage"
  DEPENDS ${shellik_addon_sources} shellik_python "${PROJECT_SOURCE_DIR}/LICENSE"
  COMMENT "Packaging the Blender add-on (shellik_blender.zip)"
  VERBATIM)
add_custom_target(shellik_blender_addon ALL DEPENDS "${shellik_addon_zip}")
set(SHELLIK_BLENDER_ADDON_ZIP "${shellik_addon_zip}" PARENT_SCOPE)
if(SHELLIK_INSTALL)
  install(FILES "${shellik_addon_zip}" DESTINATION "${CMAKE_INSTALL_DATAROOTDIR}/shellik" COMPONENT shellik_python)
endif()

if(SHELLIK_BUILD_TESTS)
  # Headless Blender (label `blender`): tests/blender/run_blender_test.sh
  # runs each script with `blender -b --factory-startup --python`, the add-on
  # taken from the staged folder, and skips (exit 77) where no blender is
  # installed, unless SHELLIK_REQUIRE_BLENDER=1.
  foreach(name bake_and_pose refusals live_posing)
    add_test(NAME Blender.${name}
             COMMAND "${PROJECT_SOURCE_DIR}/tests/blender/run_blender_test.sh"
                     "${PROJECT_SOURCE_DIR}/tests/blender/test_${name}.py")
    set_tests_properties(Blender.${name} PROPERTIES LABELS blender TIMEOUT 300 SKIP_RETURN_CODE 77
      ENVIRONMENT "SHELLIK_ADDON_ZIP=${shellik_addon_zip};SHELLIK_CONTENT_DIR=${SHELLIK_CONTENT_DIR};SHELLIK_BAKE=$<TARGET_FILE:shellik-bake>;PYTHONDONTWRITEBYTECODE=1")
  endforeach()
endif()

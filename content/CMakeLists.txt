# The project's own procedurally generated content: test shapes (bar, helix),
# pose generators (bend, twist, stretch) and vertex selection helpers. Needs
# only the runtime's headers and Eigen, so it serves the demo and the core
# tests on a fresh machine.
add_library(shellik_content
  src/shapes.cpp
  src/deformers.cpp
  src/selection.cpp
  src/creature.cpp
  src/implicit_surface.cpp
  src/track.cpp
  src/mesh_checks.cpp
  src/cloth_simulation.cpp
  src/flag.cpp
)
add_library(shellik::content ALIAS shellik_content)
target_include_directories(shellik_content PUBLIC include)
target_link_libraries(shellik_content PUBLIC shellik::runtime PRIVATE shellik_warnings)

# The project's own baked assets, made the way a game's pipeline makes them:
# shellik-make-content writes each shape's glb, bake description and track,
# then shellik-bake turns each glb into a .shk. A normal build (ALL) leaves
# ${SHELLIK_CONTENT_DIR}/{creature,bar,helix,gallop,flag}.shk and .track.json (and
# creature_gallop.glb, the creature's true gallop as morph targets; gallop.shk
# is baked from four of its frames, and its track is the true feet; flag_wind.glb
# and .track.json, the flag's simulated frames and corners); the demo and
# the tests find the folder through the SHELLIK_CONTENT_DIR variable and the
# compile definition of the same name (on shellik::content).
if(SHELLIK_BUILD_BAKER)
  set(SHELLIK_CONTENT_DIR "${PROJECT_BINARY_DIR}/content")
  set(SHELLIK_CONTENT_DIR "${SHELLIK_CONTENT_DIR}" PARENT_SCOPE)
  target_compile_definitions(shellik_content PUBLIC SHELLIK_CONTENT_DIR="${SHELLIK_CONTENT_DIR}")

  add_executable(shellik-make-content tools/make_content.cpp)
  target_link_libraries(shellik-make-content PRIVATE shellik_content shellik_baker shellik_warnings)

  set(content_sources "")
  set(content_assets "")
  foreach(asset creature bar helix gallop flag)
    list(APPEND content_sources "${SHELLIK_CONTENT_DIR}/${asset}.glb" "${SHELLIK_CONTENT_DIR}/${asset}.bake.json"
         "${SHELLIK_CONTENT_DIR}/${asset}.track.json")
  endforeach()
  list(APPEND content_sources "${SHELLIK_CONTENT_DIR}/creature_gallop.glb")  # the true gallop, not baked
  # The flag's every simulated frame and its corners' paths (not baked: the truth).
  list(APPEND content_sources "${SHELLIK_CONTENT_DIR}/flag_wind.glb" "${SHELLIK_CONTENT_DIR}/flag_wind.track.json")
  add_custom_command(OUTPUT ${content_sources}
    COMMAND shellik-make-content "${SHELLIK_CONTENT_DIR}" -q
    DEPENDS shellik-make-content
    COMMENT "Generating the project's content (creature, bar, helix, gallop, flag)"
    VERBATIM)
  # Baked the way an engine's build bakes its own (cmake/ShellikBake.cmake).
  foreach(asset creature bar helix gallop flag)
    set(in "${SHELLIK_CONTENT_DIR}/${asset}")
    shellik_bake_asset(OUTPUT "${in}.shk" INPUT "${in}.glb" DESCRIPTION "${in}.bake.json")
    list(APPEND content_assets "${in}.shk" "${in}.track.json")
  endforeach()
  add_custom_target(shellik_content_assets ALL DEPENDS ${content_assets})
endif()

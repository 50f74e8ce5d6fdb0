# The project's own procedurally generated content: test shapes (bar, helix),
# pose generators (bend, twist, stretch) and vertex selection helpers. Needs
# only the runtime's headers and Eigen, so it serves the demo and the core
# tests on a fresh machine.
add_library(shellik_content
  src/shapes.cpp
  src/deformers.cpp
  src/selection.cpp
)
add_library(shellik::content ALIAS shellik_content)
target_include_directories(shellik_content PUBLIC include)
target_link_libraries(shellik_content PUBLIC shellik::runtime PRIVATE shellik_warnings)

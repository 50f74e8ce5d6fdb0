# The offline baker. For now: importers that turn artists' files (glTF with
# morph targets, OBJ pose sequences) into a PoseSet.
# Debian's tinygltf is a shared library: link it, never define TINYGLTF_IMPLEMENTATION.
find_package(nlohmann_json 3 REQUIRED)
add_library(shellik_baker
  src/file_io.cpp
  src/gltf_read.cpp
  src/gltf_animation.cpp
  src/import_gltf.cpp
  src/import_skinned.cpp
  src/import_obj.cpp
  src/decimate.cpp
  src/asset_writer.cpp
  src/weld.cpp
  src/binding.cpp
  src/bake.cpp
  src/bake_output.cpp
  src/bake_description.cpp
)
add_library(shellik::baker ALIAS shellik_baker)
target_include_directories(shellik_baker PUBLIC include PRIVATE src)
target_link_libraries(shellik_baker
  PUBLIC shellik::runtime
  PRIVATE TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json shellik_warnings)

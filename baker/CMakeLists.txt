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
  src/import_extras.cpp
  src/export_gltf.cpp
)
add_library(shellik::baker ALIAS shellik_baker)
target_include_directories(shellik_baker PUBLIC include PRIVATE src)
target_link_libraries(shellik_baker
  PUBLIC shellik::runtime
  PRIVATE TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json shellik_warnings)

# CHOLMOD (Debian libsuitesparse-dev, with OpenBLAS) makes the binding's
# many-right-hand-side solve about 10x faster on big meshes; without it the
# baker falls back to Eigen's SimplicialLDLT (same result, slower).
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
find_library(CHOLMOD_LIBRARY cholmod)
if(CHOLMOD_INCLUDE_DIR AND CHOLMOD_LIBRARY)
  target_include_directories(shellik_baker PRIVATE ${CHOLMOD_INCLUDE_DIR})
  target_link_libraries(shellik_baker PRIVATE ${CHOLMOD_LIBRARY})
  target_compile_definitions(shellik_baker PRIVATE SHELLIK_HAVE_CHOLMOD=1)
else()
  message(STATUS "shellik: CHOLMOD not found (libsuitesparse-dev): the baker's binding uses the slower SimplicialLDLT")
  target_compile_definitions(shellik_baker PRIVATE SHELLIK_HAVE_CHOLMOD=0)
endif()

# The command line a build pipeline runs: shellik-bake IN.glb -o OUT.shk.
find_package(CLI11 2 REQUIRED)
add_executable(shellik-bake cli/shellik_bake.cpp)
target_link_libraries(shellik-bake PRIVATE shellik::baker CLI11::CLI11 shellik_warnings)

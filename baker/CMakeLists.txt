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
  src/clip_times.cpp
  src/import_obj.cpp
  src/decimate.cpp
  src/glue.cpp
  src/manifold_shell.cpp
  src/asset_writer.cpp
  src/weld.cpp
  src/binding.cpp
  src/many_rhs_cholesky.cpp
  src/bake.cpp
  src/bake_output.cpp
  src/regions.cpp
  src/bake_description.cpp
  src/import_extras.cpp
  src/export_gltf.cpp
  src/fidelity.cpp
  src/fidelity_json.cpp
  src/keyframe_headers.cpp
)
add_library(shellik::baker ALIAS shellik_baker)
target_include_directories(shellik_baker PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}> PRIVATE src)
target_compile_features(shellik_baker PUBLIC cxx_std_20)
# nlohmann-json is header-only: nothing of it reaches a consumer's link.
target_link_libraries(shellik_baker
  PUBLIC shellik::runtime
  PRIVATE TinyGLTF::TinyGLTF $<BUILD_INTERFACE:nlohmann_json::nlohmann_json> $<BUILD_INTERFACE:shellik_warnings>)
# Every other format (FBX, Collada, X, MD2/MD3/MD5, SMD, B3D, MS3D, ...)
# through Assimp (import_assimp.h). OFF builds a baker that reads glTF and OBJ
# only, and refuses the rest saying so.
option(SHELLIK_BAKER_ASSIMP "Read FBX, Collada, X, MD2, SMD, B3D, MS3D and more through Assimp (libassimp-dev)" ON)
set(SHELLIK_BAKER_ASSIMP ${SHELLIK_BAKER_ASSIMP} PARENT_SCOPE)
if(SHELLIK_BAKER_ASSIMP)
  find_package(assimp 5 REQUIRED)
  target_sources(shellik_baker PRIVATE src/import_assimp.cpp src/assimp_scene.cpp src/assimp_wire.cpp src/import_isolated.cpp)
  target_link_libraries(shellik_baker PRIVATE assimp::assimp)
else()
  target_sources(shellik_baker PRIVATE src/import_assimp_absent.cpp)
endif()

# A tool-side library (default visibility; the FFI library is the runtime).
# A Windows DLL of it exports every symbol too, as ELF's default visibility
# does, instead of none (it has no export macros of its own).
set_target_properties(shellik_baker PROPERTIES EXPORT_NAME baker WINDOWS_EXPORT_ALL_SYMBOLS ON VERSION ${PROJECT_VERSION}
                      SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})

# The binding's linear algebra is Eigen's SimplicialLLT with our own blocked
# many-right-hand-side substitution (binding.cpp). CHOLMOD can replace it, but
# only on request: its supernodal module is GPL, and linking it makes the
# baker binary GPL (docs/DECISIONS.md). OFF by default.
option(SHELLIK_USE_CHOLMOD "Link CHOLMOD (GPL supernodal module) for the baker's binding" OFF)
if(SHELLIK_USE_CHOLMOD)
  find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
  find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
  message(STATUS "shellik: the baker links CHOLMOD (GPL): binaries built so are GPL")
  target_include_directories(shellik_baker PRIVATE ${CHOLMOD_INCLUDE_DIR})
  target_link_libraries(shellik_baker PRIVATE ${CHOLMOD_LIBRARY})
  target_compile_definitions(shellik_baker PRIVATE SHELLIK_HAVE_CHOLMOD=1)
else()
  target_compile_definitions(shellik_baker PRIVATE SHELLIK_HAVE_CHOLMOD=0)
endif()

# The command line a build pipeline runs: shellik-bake IN.glb -o OUT.shk.
find_package(CLI11 2 REQUIRED)
add_executable(shellik-bake cli/shellik_bake.cpp)
target_link_libraries(shellik-bake PRIVATE shellik::baker CLI11::CLI11 shellik_warnings)
# The name shellik_bake_asset() runs, the same in-tree and installed.
add_executable(shellik::shellik-bake ALIAS shellik-bake)

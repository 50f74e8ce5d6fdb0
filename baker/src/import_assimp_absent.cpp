// The baker built with -DSHELLIK_BAKER_ASSIMP=OFF: glTF and OBJ only. Every
// other format is refused with the reason, and the way to get it.
#include "shellik/baker/import_assimp.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

namespace shellik::baker {
namespace {

Status not_built(const std::string& file) {
  return Status::error(ErrorCode::kInvalidArgument,
                       "%s: this baker was built without Assimp (SHELLIK_BAKER_ASSIMP=OFF), so it reads glTF and OBJ "
                       "only; rebuild with libassimp-dev and -DSHELLIK_BAKER_ASSIMP=ON for FBX, Collada, X, MD2 and "
                       "the rest", file.c_str());
}

}  // namespace

bool is_assimp_input(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return !e.empty() && e != ".gltf" && e != ".glb" && e != ".obj";
}

Status import_pose_set_assimp(const std::string& path, const AssimpImportOptions&, PoseSet*,
                              std::vector<std::string>*) {
  return not_built(path);
}

Status list_assimp_clips(const std::string& path, std::vector<ClipInfo>*, const ImportIsolation&) { return not_built(path); }

Status import_pose_set_assimp_memory(std::span<const std::byte>, const std::string& extension,
                                     const AssimpImportOptions&, PoseSet*, std::vector<std::string>*) {
  return not_built("<memory>." + extension);
}

}  // namespace shellik::baker

// Skinned glTF / GLB import: the skin, every animation sampled at its
// default times (import_pose_set_skinned), and the rest in bind pose.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "fuzz_support.h"
#include "shellik/baker/import_skinned.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  // The first byte picks the rest pose; the rest is the file.
  const bool glb = size >= 5 && std::memcmp(data + 1, "glTF", 4) == 0;
  const std::string path = shellik::fuzz::write_scratch(data + 1, size - 1, glb ? ".glb" : ".gltf");
  shellik::baker::SkinnedImportOptions options;
  options.rest = (data[0] & 1) != 0 ? shellik::baker::SkinnedRest::kBindPose : shellik::baker::SkinnedRest::kScenePose;
  shellik::PoseSet set;
  (void)shellik::baker::import_pose_set_skinned(path, options, &set);
  return 0;
}

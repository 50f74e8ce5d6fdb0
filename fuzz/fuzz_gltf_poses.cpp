// glTF / GLB pose-set import (morph targets as examples): import_pose_set_gltf.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "fuzz_support.h"
#include "shellik/baker/import.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const bool glb = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  const std::string path = shellik::fuzz::write_scratch(data, size, glb ? ".glb" : ".gltf");
  shellik::PoseSet set;
  (void)shellik::baker::import_pose_set_gltf(path, &set);
  return 0;
}

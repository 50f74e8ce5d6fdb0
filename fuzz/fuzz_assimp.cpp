// The Assimp importer (import_assimp.h) on untrusted bytes: the format is
// taken from the magic bytes, as an artist's misnamed file would be, so that
// one target reaches the keyframe (MD2), skinned (X, SMD) and static (MS3D,
// B3D) paths and Assimp's own detection for the rest.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "shellik/baker/import_assimp.h"

namespace {

std::string extension_of(const std::uint8_t* data, std::size_t size) {
  auto starts = [&](const char* magic) {
    const std::size_t n = std::strlen(magic);
    return size >= n && std::memcmp(data, magic, n) == 0;
  };
  if (starts("IDP2")) return "md2";
  if (starts("IDP3")) return "md3";
  if (starts("xof ")) return "x";
  if (starts("version 1")) return "smd";
  if (starts("MS3D000000")) return "ms3d";
  if (starts("BB3D")) return "b3d";
  if (starts("Kaydara FBX") || starts("; FBX")) return "fbx";
  if (starts("<?xml")) return "dae";
  return "";
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // Assimp's parsers allocate by the counts a file declares: keep the input
  // small enough that a declared count cannot reach the RSS limit by itself.
  if (size == 0 || size > (1u << 20)) return 0;
  shellik::PoseSet poses;
  std::vector<std::string> notes;
  shellik::baker::AssimpImportOptions options;
  // One keyframe beside frame 0: the default (the first frame of each of an
  // MD2's ~20 animations) re-reads the whole file per example, too slow a
  // unit under ASan for the fuzzer to get anywhere.
  const std::string extension = extension_of(data, size);
  if (extension == "md2" || extension == "md3") options.keyframes = {1};
  (void)shellik::baker::import_pose_set_assimp_memory(
      std::span<const std::byte>(reinterpret_cast<const std::byte*>(data), size), extension, options,
      &poses, &notes);
  return 0;
}

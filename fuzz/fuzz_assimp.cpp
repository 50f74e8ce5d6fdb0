// The Assimp importer (import_assimp.h) on untrusted bytes: the format is
// taken from the magic bytes, as an artist's misnamed file would be, so that
// one target reaches the keyframe (MD2), skinned (X, SMD) and static (MS3D,
// B3D) paths and Assimp's own detection for the rest.
//
// Each input is read twice. First as the baker reads it: Assimp in a child
// process with limits (import_isolated.h), so that libassimp's own failures
// (a 1 GiB allocation for a 775-byte compressed X file, its crashes, its
// endless loops on claimed counts) end the child, not the fuzzer: they are
// suppressed by name, ErrorCode::kImporterFailed, the reason being that
// they are inside libassimp, which no fix here reaches. What the child sends
// back is read by the parent's checked reader (assimp_wire.cpp), fuzzed
// here. Then, when the child survived within limits, in this process: the
// copy of Assimp's scene (assimp_scene.cpp) and everything after it run
// where libFuzzer sees their coverage and ASan their errors. Assimp is
// deterministic, so the second read stays within the limits the first met.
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
  const std::span<const std::byte> bytes(reinterpret_cast<const std::byte*>(data), size);
  // Tighter than the baker's defaults: a unit of the fuzzer is small.
  options.isolation.memory_mib = 512;
  options.isolation.seconds = 10;
  const shellik::Status isolated =
      shellik::baker::import_pose_set_assimp_memory(bytes, extension, options, &poses, &notes);
  if (isolated.code() == shellik::ErrorCode::kImporterFailed) return 0;  // libassimp's own failure: suppressed
  options.isolation.child_process = false;
  const shellik::Status here = shellik::baker::import_pose_set_assimp_memory(bytes, extension, options, &poses, &notes);
  // The two reads agree: the wire loses nothing and adds nothing.
  if (here.code() != isolated.code()) __builtin_trap();
  return 0;
}

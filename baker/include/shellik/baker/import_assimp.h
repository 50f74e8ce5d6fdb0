// Every other format an artist or an older pipeline hands over, through
// Assimp (libassimp 5.2): FBX, Collada, DirectX X, MD2/MD3/MDL/MDC, MD5, SMD,
// B3D, MS3D, 3DS, ASE, BVH, LWO/LWS and the rest Assimp imports. glTF and
// OBJ keep their own importers (import.h), which the baker prefers for them.
// Offline code with import.h's rules: it allocates freely, never throws
// across the API, and every failure is a Status whose message names the file
// and the problem.
//
// What becomes the PoseSet:
//   - Every mesh of every node, in node order (depth first from the root;
//     a mesh shown by two nodes is read twice), is merged into one render
//     mesh, each (node, mesh) a RenderPart named "<node>/<mesh>". Every
//     vertex is kept (no welding here: the baker welds the shell). Points and
//     lines are left out, and said so in the notes.
//   - Positions are in the scene root's frame, converted to glTF's convention
//     (right-handed, +Y up, metres): the up axis comes from the file where it
//     says (FBX's UpAxis, Collada's up_axis, which Assimp applies), else from
//     the format's own convention (Quake's MD2/MD3/MDL/MDC and Valve's SMD are
//     +Z up; the others as Assimp reads them), or from `up`. FBX's
//     UnitScaleFactor (centimetres per unit) becomes metres.
//   - The examples, the first that applies:
//       1. morph targets (aiAnimMesh, absolute positions), one example per
//          target index, named by the target (a mesh with fewer targets adds
//          its rest positions);
//       2. keyframe formats (MD2, MD3, MDL, MDC: one keyframe per import):
//          `keyframes` by index, or `samples` by animation name (MD2 frames
//          are named "run1", "run2", ...: "run" is every frame of that
//          animation, "run/2" every other); by default the first frame of
//          each named animation (MD2) or 8 evenly spaced frames;
//       3. animations (skinned meshes: bones with offset matrices; node
//          animations: rigid parts), sampled as import_skinned.h's ClipSample
//          says, in seconds (Assimp's ticks / ticks per second, 25 when the
//          file gives none); by default every animation at 8 times;
//       4. else the file is a static mesh: `pose_files` (each read the same
//          way, its rest pose an example; same vertex count and triangles), or
//          refused with kInvalidArgument saying so.
//   - The rest pose: every node at its own transform (no animation); for a
//     keyframe format, frame 0.
// Error codes:
//   kInvalidArgument       a file Assimp cannot read (its reason), a clip,
//                          keyframe or time the file lacks, a static mesh
//                          without pose files, a bad `up`
//   kIndexOutOfRange       a bone weight on a vertex the mesh lacks
//   kConnectivityMismatch  a keyframe or pose file whose vertices or
//                          triangles differ from the rest pose's
//   kNonFiniteInput        NaN or Inf in a position or a transform
//   kEmptyMesh             no triangles in any mesh
//   kImporterFailed        the importer's child process crashed, ran out of
//                          memory (its address-space or resident limit) or
//                          of time (ImportIsolation); the message says which
//   kCorruptAsset          what the child sent back does not read (never
//                          seen: the child is this build)
// On failure *out is left unchanged.
//
// Isolation: Assimp reads every file in a child process (fork, POSIX), with
// an address-space limit and a wall-clock limit (ImportIsolation), and sends
// the checked copy of its scene back through a pipe (assimp_wire.h), where
// it is read with every count checked against the bytes that hold it. A
// file whose header claims billions of elements, or that crashes libassimp,
// costs the child only: the baker returns kImporterFailed and writes
// nothing. The child also has no core dump. Under a sanitizer (whose shadow
// memory reserves terabytes of address space) the address-space limit is
// left off and the resident limit alone applies.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "shellik/baker/import_skinned.h"
#include "shellik/pose_set.h"
#include "shellik/status.h"

namespace shellik::baker {

// Where and within what Assimp runs. The defaults are a build farm's: a bake
// may use 2 GiB and 2 minutes of import, and a hostile file no more.
struct ImportIsolation {
  bool child_process = true;     // false: in the caller's process, unlimited (the fuzzer's second pass)
  std::size_t memory_mib = 2048; // the child's address space beyond what it starts with, and its resident memory
  double seconds = 120;          // wall clock per read of a file (a keyframe format reads it once per example)
};

struct AssimpImportOptions {
  ImportIsolation isolation;
  std::vector<ClipSample> samples;      // animations by name; for keyframe formats, named frame runs
  std::vector<int> keyframes;           // keyframe formats: these frames (0-based)
  std::vector<std::string> pose_files;  // a static mesh's example poses
  // The file's up axis as Assimp reads it: "+x", "-x", "+y", "-y", "+z", "-z";
  // empty: what the file or its format says.
  std::string up;
  // "x", "y" or "z": mirror the file along that axis (and reverse the
  // triangles, so that they still face out). For files that come in as their
  // own mirror image: an X file written right-handed, which Assimp then
  // converts from left-handed (Testwuson.X against its B3D, MS3D and SMD).
  std::string mirror;
};

// True when the baker should read `path` through Assimp: its extension is
// not glTF's or OBJ's, and Assimp has an importer for it.
bool is_assimp_input(const std::string& path);

Status import_pose_set_assimp(const std::string& path, const AssimpImportOptions& options, PoseSet* out,
                              std::vector<std::string>* notes);

// The file's animations as import_pose_set_assimp samples them (seconds);
// keyframe formats have none.
Status list_assimp_clips(const std::string& path, std::vector<ClipInfo>* clips,
                         const ImportIsolation& isolation = {});

// The same from bytes in memory, `extension` ("x", "smd", "md2", ...) naming
// the format: for the fuzzers. Files the format refers to (MD5's .md5anim,
// textures) are not found; pose_files are read from disk.
Status import_pose_set_assimp_memory(std::span<const std::byte> bytes, const std::string& extension,
                                     const AssimpImportOptions& options, PoseSet* out,
                                     std::vector<std::string>* notes);

}  // namespace shellik::baker

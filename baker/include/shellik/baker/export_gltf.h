// Writes a PoseSet as glTF 2.0 binary (.glb), the format import_pose_set_gltf
// reads: one mesh with one TRIANGLES primitive, POSITION (FLOAT VEC3, with the
// min/max the spec asks for), UNSIGNED_INT indices, one morph target per
// example whose POSITION holds float deltas (example - rest), and the example
// names in meshes[0].extras.targetNames. One node and one scene show the mesh
// at rest (all morph weights 0).
//
// Positions are stored as float32, so a round trip through the importer gives
// quantize_pose_set_for_gltf(poses), bit for bit: what a game's pipeline bakes
// is what the file holds. The bytes depend only on the PoseSet.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "shellik/pose_set.h"
#include "shellik/status.h"

namespace shellik::baker {

// The .glb bytes. kInvalidArgument for an empty mesh, an example or name
// count that does not match, a triangle index out of range, a non-finite
// position, or a mesh too big for one buffer.
Status export_pose_set_glb(const PoseSet& poses, std::vector<std::byte>* glb);

// The same, written atomically to `path` (write_file_atomically).
Status export_pose_set_glb(const PoseSet& poses, const std::string& path);

// What the importer returns for the exported file: rest = float(rest),
// example = rest' + float(example - rest') (computed in double, as the
// importer does). Names are kept (an empty name is written as "target_<N>").
PoseSet quantize_pose_set_for_gltf(const PoseSet& poses);

}  // namespace shellik::baker

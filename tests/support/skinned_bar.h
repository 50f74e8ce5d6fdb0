// The project's own skinned glTF binary: the content library's bar
// (content::make_bar, a closed tube along +z from 0 to 4, 33 rings of 12)
// on a chain of five joints with two clips, written as a .glb by this code.
// It serves the tests of properties that any skinned file must have (keys
// reproduced, single-joint parts rigid, continuity in time, the scene pose
// being the bind pose, no crash on corrupt bytes) without ../shared/data.
//
// Layout:
//   nodes   0 "bar": the mesh node (mesh 0, skin 0), a root, no transform
//           1 "j0" (root of the chain, at the origin), 2 "j1", 3 "j2",
//           4 "j3", 5 "tip": each a child of the one before, 1 along +z
//   skin 0  joints [1, 2, 3, 4, 5] (skeleton 1); the inverse bind matrices
//           invert the joints' scene globals, T(0, 0, -j), so the scene pose
//           is the bind pose
//   weights a vertex at height z belongs to joint floor(z) (clamped to 0..3),
//           weight exactly 1, except within 0.25 of an inner joint (z = 1, 2,
//           3), where the two neighbours blend linearly; "tip" has no vertex.
//           JOINTS_0 is UNSIGNED_BYTE, WEIGHTS_0 float.
//   clips   "Bend" (0 to 1 s, 25 keys at 24 fps): j1, j2, j3 rotate about +x
//           by 20°, 30°, 40° · sin(2π t), j0 translates by (0, 0.2 sin(2π t), 0)
//           "Twist" (0 to 1.5 s, 37 keys): j1, j2, j3 rotate about +z by
//           45° · sin(2π t / 1.5), j0 rotates about +y by 15° · sin(...) and
//           "tip" scales by 1 + 0.5 sin(...) (a node with no vertex: the
//           parts stay rigid)
//   All samplers are LINEAR; every clip is periodic (its last key is its first).
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

namespace shellik::testing {

inline constexpr int kSkinnedBarVertices = 33 * 12;

// The .glb file's bytes. With `second_mesh_node`, node 6 "copy" shows a
// second mesh "bar_copy" (the same accessors) skinned by skin 0, with a
// translation (5, 0, 0) that glTF says to ignore for a skinned mesh.
std::vector<unsigned char> skinned_bar_glb(bool second_mesh_node = false);

// Writes skinned_bar_glb(second_mesh_node) to `path` and returns it.
std::filesystem::path write_skinned_bar_glb(const std::filesystem::path& path, bool second_mesh_node = false);

}  // namespace shellik::testing

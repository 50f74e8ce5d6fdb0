// What a glTF file brings to a bake beyond its poses (bake.h's BakeExtras),
// read from the same mesh the pose importer read (ExtrasMesh):
//   - every named node's position in the scene's rest pose (the nodes' own
//     TRS or matrix, composed down the hierarchy of the default scene, or of
//     every root when there is no scene), expressed in the frame of the node
//     that shows the posed mesh — the frame the poses are in — for handles
//     "nearest to a node" (joints are nodes);
//   - every custom per-vertex attribute (names that start with '_', as the
//     glTF spec asks) of type SCALAR of that mesh, as floats (normalised
//     integer components are mapped to [0, 1]), for handles painted as an
//     attribute and for the painted stiffness.
// Same guarantees and error codes as import_pose_set_gltf (import.h).
#pragma once

#include <string>

#include "shellik/baker/bake.h"
#include "shellik/baker/import.h"
#include "shellik/status.h"

namespace shellik::baker {

// Which mesh the pose set came from, so that attributes and the frame match it.
enum class ExtrasMesh {
  kFirstMesh,    // import_pose_set_gltf: meshes[0] (or the GltfSelection), its primitives merged
  kSkinnedMesh,  // import_pose_set_skinned: the first node with a mesh and a skin, all primitives merged
};

Status import_gltf_extras(const std::string& path, ExtrasMesh which, BakeExtras* out);
// Morph-target input from a chosen mesh and primitives (import.h's
// GltfSelection, as given to import_pose_set_gltf).
Status import_gltf_extras(const std::string& path, const GltfSelection& selection, BakeExtras* out);
Status import_gltf_extras(const std::string& path, ExtrasMesh which, const GltfSelection& selection,
                          BakeExtras* out);

}  // namespace shellik::baker

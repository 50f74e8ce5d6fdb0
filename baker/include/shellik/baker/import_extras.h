// What a glTF file brings to a bake beyond its poses (bake.h's BakeExtras):
//   - every named node's world position in the scene's rest pose (the nodes'
//     own TRS or matrix, composed down the hierarchy of the default scene, or
//     of every root when there is no scene), for handles "nearest to a node";
//   - every custom per-vertex attribute of meshes[0].primitives[0] (names that
//     start with '_', as the glTF spec asks) of type SCALAR, as floats
//     (normalised integer components are mapped to [0, 1]), for handles
//     painted as an attribute and for the painted stiffness.
// Same guarantees and error codes as import_pose_set_gltf (import.h).
#pragma once

#include <string>

#include "shellik/baker/bake.h"
#include "shellik/status.h"

namespace shellik::baker {

Status import_gltf_extras(const std::string& path, BakeExtras* out);

}  // namespace shellik::baker

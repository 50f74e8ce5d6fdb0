// Importers that turn an artist's files into a PoseSet (base mesh + example
// poses with one connectivity). Offline code: they allocate freely, but never
// throw across the API and never crash or read out of bounds on malformed
// input; every failure is a Status whose message names the file, the element
// and the problem.
//
// The importers check what the file format itself guarantees (bounds, counts,
// index ranges, finite positions). Shell-specific checks (manifoldness,
// orientation, degenerate triangles) are MeshTopology::build's job.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "shellik/pose_set.h"
#include "shellik/status.h"

namespace shellik::baker {

// Loads a glTF 2.0 file, binary (.glb) or JSON (.gltf, external or data-URI
// buffers); the loader is chosen by the file's magic bytes ("glTF" = binary),
// not its extension. Reads meshes[0].primitives[0]:
//   - POSITION (FLOAT VEC3) is the rest pose;
//   - indices (UNSIGNED_BYTE / SHORT / INT SCALAR), or 0, 1, 2, ... when
//     absent, are the triangles; the primitive mode must be TRIANGLES;
//   - each morph target's POSITION accessor holds deltas: example = rest + delta
//     (a target without POSITION is a zero delta, i.e. a copy of the rest pose);
//   - names come from meshes[0].extras.targetNames when it is an array of
//     strings with one entry per target, else "target_<N>".
// Accessors may be interleaved (byteStride), offset, and sparse (dense values
// with sparse substitutions, or sparse-only with no bufferView = zeros).
// Error codes:
//   kInvalidArgument       unreadable or truncated file, malformed glTF, a
//                          mode other than TRIANGLES, a missing or wrongly typed
//                          accessor, a buffer view or accessor out of bounds, an
//                          index count that is not a multiple of 3
//   kIndexOutOfRange       a triangle index >= the POSITION count, or a sparse
//                          accessor index >= the accessor's count
//   kConnectivityMismatch  a target POSITION count that differs from POSITION
//   kNonFiniteInput        NaN or Inf in a position or delta
//   kEmptyMesh             no vertices or no triangles
// On failure *out is left unchanged.
Status import_pose_set_gltf(const std::string& path, PoseSet* out);
// The same, and `notes` (if not null) says what was read and what was left
// out: every primitive of mesh 0 is merged in file order (primitive p's
// vertices after those of 0..p-1, so an engine splits the outputs back by
// the primitives' vertex counts), then every other mesh that shares its
// morph targets (the same extras.targetNames, in order, on each of its
// primitives: a face with its teeth and eyelashes), moved into mesh 0's
// frame through the nodes that show them; the others are named as left out,
// with the reason. PoseSet::parts has one part per primitive (named
// "<mesh>/<material>" when several meshes are merged).
Status import_pose_set_gltf(const std::string& path, PoseSet* out, std::vector<std::string>* notes);

// Which mesh and which of its primitives a glTF file's poses come from
// (shellik-bake --mesh, --primitive). The defaults read mesh 0, every
// primitive, and merge the meshes sharing mesh 0's targets. Naming a mesh
// (or primitives) reads that mesh alone. The chosen primitives are merged in
// the order given, so primitive list entry k's vertices follow those of
// entries 0..k-1.
struct GltfSelection {
  std::string mesh;                 // a mesh's name, or its index as digits; empty: mesh 0
  std::vector<std::int32_t> primitives;  // indices into that mesh's primitives; empty: all, in file order
};
// As above, from the selected mesh and primitives. Besides the codes above,
// kInvalidArgument for a mesh name or index the file does not have (the
// message lists the meshes there are), a primitive index out of range, or a
// primitive listed twice. The notes name what was taken and what was left
// out, and why.
Status import_pose_set_gltf(const std::string& path, const GltfSelection& selection, PoseSet* out,
                            std::vector<std::string>* notes);

// Loads a reference OBJ and one OBJ per example pose. Only `v x y z [w]` and
// `f` lines are used (f items may be v, v/vt, v/vt/vn or v//vn; negative
// indices count back from the last vertex read so far); other statements are
// ignored. Polygons with more than 3 vertices are fan-triangulated from their
// first vertex. Every pose must have the reference's vertex count and exactly
// its face list (same faces, same order, same vertex indices after resolving
// negative ones). Example names are the pose files' stems ("lion-01").
// Error codes:
//   kInvalidArgument       unreadable file, malformed v or f line, fewer than
//                          3 vertices in a face
//   kIndexOutOfRange       a face index of 0 or beyond the vertex count
//   kConnectivityMismatch  a pose whose vertex count or face list differs
//   kNonFiniteInput        NaN or Inf in a vertex
//   kEmptyMesh             no vertices or no faces in the reference
// On failure *out is left unchanged.
Status import_pose_set_obj(const std::string& reference_obj, std::span<const std::string> pose_objs,
                           PoseSet* out);

}  // namespace shellik::baker

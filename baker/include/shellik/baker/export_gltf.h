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
#include <cstdint>
#include <span>
#include <utility>
#include <string>
#include <vector>

#include "shellik/pose_set.h"
#include "shellik/status.h"

namespace tinygltf {
class Model;
}

namespace shellik::baker {

// The .glb bytes. kInvalidArgument for an empty mesh, an example or name
// count that does not match, a triangle index out of range, a non-finite
// position, or a mesh too big for one buffer.
Status export_pose_set_glb(const PoseSet& poses, std::vector<std::byte>* glb);

// The same, written atomically to `path` (write_file_atomically).
Status export_pose_set_glb(const PoseSet& poses, const std::string& path);

// With painted scalar vertex attributes (name, one float per rest vertex),
// written as FLOAT SCALAR attributes of the primitive: what the baker's
// import_gltf_extras reads back for painted handles, stiffness and inertia.
// Names must start with '_' (the glTF rule for application attributes);
// kInvalidArgument otherwise, or for a wrong count or a non-finite value.
using PaintedAttribute = std::pair<std::string, std::vector<float>>;
Status export_pose_set_glb(const PoseSet& poses, std::span<const PaintedAttribute> attributes,
                           std::vector<std::byte>* glb);
Status export_pose_set_glb(const PoseSet& poses, std::span<const PaintedAttribute> attributes,
                           const std::string& path);

// What the importer returns for the exported file: rest = float(rest),
// example = rest' + float(example - rest') (computed in double, as the
// importer does). Names are kept (an empty name is written as "target_<N>").
PoseSet quantize_pose_set_for_gltf(const PoseSet& poses);

// The pieces of the writer above, for other glTF writers (the demo's
// --export). They build into a tinygltf::Model whose buffers hold exactly one
// buffer (buffer 0) and return the index of what they append.

// Appends `size` bytes to buffer 0, starting at a multiple of 4, as a new
// buffer view with `target` (0: none).
int append_gltf_view(tinygltf::Model* model, const void* bytes, std::size_t size, int target);
// Appends an accessor on `view` (min and max empty: not written).
int append_gltf_accessor(tinygltf::Model* model, int view, int component_type, int type, std::size_t count,
                         std::vector<double> min = {}, std::vector<double> max = {});
// Sets the asset header (glTF 2.0, `generator`) and the one empty buffer.
void start_gltf_model(tinygltf::Model* model, const std::string& generator);
// One node (named `node_name`, empty: no name) showing mesh `mesh`, in one
// scene, the default one.
void add_gltf_scene(tinygltf::Model* model, int mesh, const std::string& node_name);
// UNSIGNED_INT SCALAR indices in an ELEMENT_ARRAY_BUFFER view.
int append_gltf_indices(tinygltf::Model* model, std::span<const std::uint32_t> indices);
// FLOAT VEC3 data (x, y, z per element) in an ARRAY_BUFFER view; with
// `bounds`, the per-component min and max (the spec asks for them on
// POSITION; 0 for empty data).
int append_gltf_vec3(tinygltf::Model* model, std::span<const float> xyz, bool bounds);

// The model as .glb bytes (buffer 0 in the BIN chunk); the same model always
// gives the same bytes.
Status write_glb(const tinygltf::Model& model, std::vector<std::byte>* glb);
// The same, written atomically to `path` (write_file_atomically).
Status write_glb(const tinygltf::Model& model, const std::string& path);

}  // namespace shellik::baker

// Internal glTF reading shared by the importers (morph targets, skins):
// tinygltf parses the JSON and resolves buffers; everything read from those
// buffers is bounds-checked here, before any byte is touched, because
// tinygltf does not promise to validate accessors.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wpedantic"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#endif
#include <tiny_gltf.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

#include <Eigen/Core>

#include "shellik/pose_set.h"
#include "shellik/status.h"
#include "shellik/types.h"

namespace shellik::baker {
struct GltfSelection;
}

namespace shellik::baker::detail {

// Resolves a GltfSelection against the model: the mesh index and the
// primitives to merge, in order. Errors name the file and what it has.
Status select_mesh(const tinygltf::Model& model, const GltfSelection& selection, const std::string& file,
                   int* mesh, std::vector<std::size_t>* primitives);

// Whether a primitive is a triangle list (tinygltf reports an absent mode as
// -1 or as TRIANGLES depending on version). Points and lines are left out of
// a default selection (the importers say so).
inline bool is_triangle_primitive(const tinygltf::Primitive& p) { return p.mode == TINYGLTF_MODE_TRIANGLES || p.mode == -1; }
// A default selection (no --primitive) without its points and lines, unless
// nothing else is left (then the importer's error names the mode).
std::vector<std::size_t> triangle_primitives(const tinygltf::Mesh& mesh, const GltfSelection& selection,
                                             const std::vector<std::size_t>& chosen);

// A node's own transform (matrix, or translation · rotation · scale).
Eigen::Matrix4d node_local_matrix(const tinygltf::Node& node);
// The default scene's root nodes (else every node that is nobody's child).
std::vector<int> scene_roots(const tinygltf::Model& model);
// Per node: its world matrix in the default scene (else under every root);
// identity for nodes the scene does not reach (`reached`, if given, says
// which it reaches). Cycles are ignored.
std::vector<Eigen::Matrix4d> node_world_matrices(const tinygltf::Model& model, std::vector<std::uint8_t>* reached = nullptr);

// A mesh's morph-target names (extras.targetNames, when it is an array of
// strings); empty otherwise. The caller checks the count against the targets.
std::vector<std::string> target_names(const tinygltf::Mesh& mesh);

// A further mesh instance merged after the selected mesh because it shares
// its morph targets: another node showing the selected mesh (a left and a
// right eye), or a mesh with the same non-empty targetNames, in order, and
// that many targets on each of its primitives (face, teeth and eyelashes
// driven by one set of shapes, as exporters write them), once per node that
// shows it. `to_first` takes its positions into the selected mesh's frame
// (the world matrix of the first node showing it; identity for a mesh no
// node shows).
struct SharedMesh {
  int mesh = -1;
  int node = -1;  // -1: no node shows the mesh
  Eigen::Matrix4d to_first = Eigen::Matrix4d::Identity();
};
// Only for a selection that names no mesh and no primitives: naming one is
// choosing it alone (its first node). Further instances of the selected mesh
// first, then the other meshes in mesh order, each in node order.
std::vector<SharedMesh> meshes_sharing_targets(const tinygltf::Model& model, const GltfSelection& selection,
                                               int selected_mesh);

// The render part that primitive `index` of a mesh becomes, once merged at
// vertex `first_vertex` and triangle `first_triangle`: named after its
// material, else "primitive <index>".
shellik::RenderPart primitive_part(const tinygltf::Model& model, const tinygltf::Primitive& primitive, std::size_t index,
                          std::size_t first_vertex, std::size_t vertex_count, std::size_t first_triangle,
                          std::size_t triangle_count);

inline constexpr int kByte = TINYGLTF_COMPONENT_TYPE_BYTE;
inline constexpr int kUnsignedByte = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
inline constexpr int kShort = TINYGLTF_COMPONENT_TYPE_SHORT;
inline constexpr int kUnsignedShort = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
inline constexpr int kUnsignedInt = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
inline constexpr int kFloat = TINYGLTF_COMPONENT_TYPE_FLOAT;

// Everything needed to name a failure: "<file>: <element>: <problem>".
struct Where {
  const std::string& file;
  std::string element;
};

// Bytes per component (0 for an invalid component type).
std::size_t component_size(int component_type);
// Components per element: SCALAR 1 ... MAT4 16 (0 for an invalid type).
std::size_t component_count(int type);
const char* component_name(int component_type);  // "FLOAT", "UNSIGNED_SHORT", ...
const char* type_name(int type);                  // "VEC3", "MAT4", ...
// One component as a double, unnormalised (an UNSIGNED_BYTE 255 reads 255).
double read_component(const unsigned char* p, int component_type);

// Reads an accessor into count * components doubles, applying sparse
// substitution; every bound is checked first. The caller has checked the
// accessor's type and component type.
Status read_accessor(const tinygltf::Model& model, const tinygltf::Accessor& accessor,
                     const Where& where, std::vector<double>* values);

// Looks up accessor `index` and checks it holds FLOAT VEC3 data.
Status vec3_accessor(const tinygltf::Model& model, int index, const Where& where,
                     const tinygltf::Accessor** out);

// kNonFiniteInput naming the first vertex of xyz triples with a NaN or Inf.
Status check_finite(const std::vector<double>& xyz, const Where& where);

// The triangles of a TRIANGLES primitive: its indices (UNSIGNED_BYTE / SHORT /
// INT SCALAR, a multiple of 3, each < vertex_count: else kIndexOutOfRange), or
// 0, 1, 2, ... when it has none (vertex_count must then be a multiple of 3).
// May return no triangles; prim_name ("mesh 0 primitive 0") names the element.
Status read_triangles(const tinygltf::Model& model, const tinygltf::Primitive& prim,
                      const std::string& file, const std::string& prim_name,
                      std::size_t vertex_count, std::vector<Triangle>* out);

// "<prefix> accessor <index>".
std::string accessor_element(const std::string& prefix, int index);

// Reads and parses a .glb or .gltf file (chosen by the magic bytes), checking
// the GLB container strictly first; images are not decoded. `file` is the
// path as shown in messages.
Status load_model(const std::string& path, const std::string& file, tinygltf::Model* model);

}  // namespace shellik::baker::detail

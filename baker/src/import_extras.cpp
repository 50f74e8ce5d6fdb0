#include "shellik/baker/import_extras.h"

#include <Eigen/Geometry>

#include "file_io.h"
#include "gltf_read.h"

namespace shellik::baker {
namespace {

struct Visit {
  std::vector<std::uint8_t> seen;
  std::vector<Eigen::Matrix4d> global;  // per node (identity for nodes outside the scene)
};

void visit(const tinygltf::Model& model, int index, const Eigen::Matrix4d& parent, Visit* state, BakeExtras* out) {
  if (index < 0 || static_cast<std::size_t>(index) >= model.nodes.size() || state->seen[static_cast<std::size_t>(index)])
    return;  // out of range, or a cycle (invalid glTF): ignore rather than recurse forever
  state->seen[static_cast<std::size_t>(index)] = 1;
  const tinygltf::Node& node = model.nodes[static_cast<std::size_t>(index)];
  const Eigen::Matrix4d world = parent * detail::node_local_matrix(node);
  state->global[static_cast<std::size_t>(index)] = world;
  if (!node.name.empty() && world.allFinite())
    out->node_positions.emplace_back(node.name, Vec3(world(0, 3), world(1, 3), world(2, 3)));
  for (int child : node.children) visit(model, child, world, state, out);
}

// Reads one custom scalar attribute of a primitive into floats.
Status read_scalar_attribute(const tinygltf::Model& model, const tinygltf::Primitive& primitive, const std::string& name,
                             const std::string& file, const std::string& element, std::vector<float>* out) {
  std::size_t vertex_count = 0;
  if (const auto it = primitive.attributes.find("POSITION"); it != primitive.attributes.end() && it->second >= 0 &&
                                                               static_cast<std::size_t>(it->second) < model.accessors.size())
    vertex_count = model.accessors[static_cast<std::size_t>(it->second)].count;
  const auto it = primitive.attributes.find(name);
  if (it == primitive.attributes.end())
    return Status::error(ErrorCode::kInvalidArgument, "%s: %s is missing (every merged primitive needs it)", file.c_str(),
                         element.c_str());
  const int index = it->second;
  if (index < 0 || static_cast<std::size_t>(index) >= model.accessors.size())
    return Status::error(ErrorCode::kInvalidArgument, "%s: %s: accessor %d does not exist", file.c_str(), element.c_str(),
                         index);
  const tinygltf::Accessor& accessor = model.accessors[static_cast<std::size_t>(index)];
  if (accessor.count != vertex_count)
    return Status::error(ErrorCode::kConnectivityMismatch, "%s: %s has %zu values for %zu vertices", file.c_str(),
                         element.c_str(), accessor.count, vertex_count);
  if (detail::component_size(accessor.componentType) == 0)
    return Status::error(ErrorCode::kInvalidArgument, "%s: %s: invalid component type %d", file.c_str(),
                         element.c_str(), accessor.componentType);
  std::vector<double> values;
  if (Status s = detail::read_accessor(model, accessor, detail::Where{file, element}, &values); !s.ok()) return s;
  double scale = 1.0;
  if (accessor.normalized) {
    switch (accessor.componentType) {
      case detail::kUnsignedByte: scale = 1.0 / 255.0; break;
      case detail::kUnsignedShort: scale = 1.0 / 65535.0; break;
      case detail::kByte: scale = 1.0 / 127.0; break;
      case detail::kShort: scale = 1.0 / 32767.0; break;
      default: break;
    }
  }
  for (std::size_t v = 0; v < values.size(); ++v) {
    const auto f = static_cast<float>(values[v] * scale);
    if (!std::isfinite(f))
      return Status::error(ErrorCode::kNonFiniteInput, "%s: %s: value %zu is not finite", file.c_str(), element.c_str(), v);
    out->push_back(f);
  }
  return Status::ok_status();
}

}  // namespace

Status import_gltf_extras(const std::string& path, ExtrasMesh which, BakeExtras* out) {
  return import_gltf_extras(path, which, GltfSelection{}, out);
}

Status import_gltf_extras(const std::string& path, const GltfSelection& selection, BakeExtras* out) {
  return import_gltf_extras(path, ExtrasMesh::kFirstMesh, selection, out);
}

Status import_gltf_extras(const std::string& path, ExtrasMesh which, const GltfSelection& selection,
                          BakeExtras* out) {
  const std::string file = detail::display_name(path);
  tinygltf::Model model;
  if (Status s = detail::load_model(path, file, &model); !s.ok()) return s;
  // The morph-target mesh and primitives, as import_pose_set_gltf chose them.
  int selected_mesh = 0;
  std::vector<std::size_t> selected_primitives;
  if (which == ExtrasMesh::kFirstMesh && !model.meshes.empty()) {
    if (Status s = detail::select_mesh(model, selection, file, &selected_mesh, &selected_primitives); !s.ok())
      return s;
    // As the pose importer: a default selection leaves points and lines out.
    selected_primitives =
        detail::triangle_primitives(model.meshes[static_cast<std::size_t>(selected_mesh)], selection, selected_primitives);
  }
  BakeExtras extras;
  Visit state;
  state.seen.assign(model.nodes.size(), 0);
  state.global.assign(model.nodes.size(), Eigen::Matrix4d::Identity());
  for (int r : detail::scene_roots(model)) visit(model, r, Eigen::Matrix4d::Identity(), &state, &extras);

  // The mesh the pose importer read, and the node whose frame its positions are in:
  // morph targets: the selected mesh (meshes[0] by default) under the first
  // node that shows it, its selected primitives merged in order; skinned: the
  // first node with a mesh and a skin, all its primitives merged in file order
  // (as import_pose_set_gltf and _skinned do).
  int mesh = selected_mesh, mesh_node = -1;
  for (std::size_t n = 0; n < model.nodes.size() && mesh_node < 0; ++n) {
    const tinygltf::Node& node = model.nodes[n];
    const bool match =
        which == ExtrasMesh::kSkinnedMesh ? node.mesh >= 0 && node.skin >= 0 : node.mesh == selected_mesh;
    if (match) {
      mesh_node = static_cast<int>(n);
      mesh = node.mesh;
    }
  }
  if (mesh_node >= 0) {
    const Eigen::Matrix4d& frame = state.global[static_cast<std::size_t>(mesh_node)];
    if (frame.allFinite() && std::abs(frame.determinant()) > 1e-300) {
      const Eigen::Matrix4d to_mesh = frame.inverse();
      for (auto& [name, p] : extras.node_positions) p = (to_mesh * p.homogeneous()).head<3>();
    }
  }
  if (static_cast<std::size_t>(mesh) < model.meshes.size() && !model.meshes[static_cast<std::size_t>(mesh)].primitives.empty()) {
    const auto& primitives = model.meshes[static_cast<std::size_t>(mesh)].primitives;
    std::vector<detail::SharedMesh> shared;
    if (which == ExtrasMesh::kFirstMesh) shared = detail::meshes_sharing_targets(model, selection, selected_mesh);
    if (which == ExtrasMesh::kSkinnedMesh) {
      selected_primitives.clear();
      for (std::size_t p = 0; p < primitives.size(); ++p) selected_primitives.push_back(p);
    }
    for (const auto& [name, index] : primitives[selected_primitives.front()].attributes) {
      if (name.empty() || name[0] != '_') continue;
      if (index < 0 || static_cast<std::size_t>(index) >= model.accessors.size() ||
          model.accessors[static_cast<std::size_t>(index)].type != TINYGLTF_TYPE_SCALAR)
        continue;  // only scalar attributes paint handles or stiffness (bad indices: reported below)
      std::vector<float> values;
      for (std::size_t p : selected_primitives) {
        const std::string element = "meshes[" + std::to_string(mesh) + "].primitives[" + std::to_string(p) +
                                    "] attribute " + name;
        if (Status s = read_scalar_attribute(model, primitives[p], name, file, element, &values); !s.ok()) return s;
      }
      // The meshes merged after it (they share its morph targets), as the pose importer merges them.
      for (const detail::SharedMesh& m : shared) {
        const auto& more = model.meshes[static_cast<std::size_t>(m.mesh)].primitives;
        for (std::size_t p = 0; p < more.size(); ++p) {
          if (!detail::is_triangle_primitive(more[p])) continue;  // left out by the pose importer too
          const std::string element = "meshes[" + std::to_string(m.mesh) + "].primitives[" + std::to_string(p) +
                                      "] attribute " + name;
          if (Status s = read_scalar_attribute(model, more[p], name, file, element, &values); !s.ok()) return s;
        }
      }
      extras.vertex_attributes.emplace_back(name, std::move(values));
    }
  }
  *out = std::move(extras);
  return Status::ok_status();
}

}  // namespace shellik::baker

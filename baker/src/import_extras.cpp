#include "shellik/baker/import_extras.h"

#include <Eigen/Geometry>

#include "file_io.h"
#include "gltf_read.h"

namespace shellik::baker {
namespace {

Eigen::Matrix4d local_matrix(const tinygltf::Node& node) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  if (node.matrix.size() == 16) {
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) m(r, c) = node.matrix[static_cast<std::size_t>(4 * c + r)];  // column-major
    return m;
  }
  Eigen::Affine3d t = Eigen::Affine3d::Identity();
  if (node.translation.size() == 3) t.translate(Eigen::Vector3d(node.translation[0], node.translation[1], node.translation[2]));
  if (node.rotation.size() == 4)
    t.rotate(Eigen::Quaterniond(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]).normalized());
  if (node.scale.size() == 3) t.scale(Eigen::Vector3d(node.scale[0], node.scale[1], node.scale[2]));
  return t.matrix();
}

struct Visit {
  std::vector<std::uint8_t> seen;
  bool have_mesh_frame = false;
  Eigen::Matrix4d mesh_frame = Eigen::Matrix4d::Identity();  // global of the first node showing meshes[0]
};

void visit(const tinygltf::Model& model, int index, const Eigen::Matrix4d& parent, Visit* state, BakeExtras* out) {
  std::vector<std::uint8_t>* seen = &state->seen;
  if (index < 0 || static_cast<std::size_t>(index) >= model.nodes.size() || (*seen)[static_cast<std::size_t>(index)])
    return;  // out of range, or a cycle (invalid glTF): ignore rather than recurse forever
  (*seen)[static_cast<std::size_t>(index)] = 1;
  const tinygltf::Node& node = model.nodes[static_cast<std::size_t>(index)];
  const Eigen::Matrix4d world = parent * local_matrix(node);
  if (!node.name.empty() && world.allFinite())
    out->node_positions.emplace_back(node.name, Vec3(world(0, 3), world(1, 3), world(2, 3)));
  if (node.mesh == 0 && !state->have_mesh_frame) {
    state->have_mesh_frame = true;
    state->mesh_frame = world;
  }
  for (int child : node.children) visit(model, child, world, state, out);
}

}  // namespace

Status import_gltf_extras(const std::string& path, BakeExtras* out) {
  const std::string file = detail::display_name(path);
  tinygltf::Model model;
  if (Status s = detail::load_model(path, file, &model); !s.ok()) return s;
  BakeExtras extras;
  Visit state;
  state.seen.assign(model.nodes.size(), 0);
  std::vector<int> roots;
  const int scene = model.defaultScene >= 0 ? model.defaultScene : 0;
  if (static_cast<std::size_t>(scene) < model.scenes.size()) {
    roots = model.scenes[static_cast<std::size_t>(scene)].nodes;
  } else {
    std::vector<std::uint8_t> is_child(model.nodes.size(), 0);
    for (const auto& n : model.nodes)
      for (int c : n.children)
        if (c >= 0 && static_cast<std::size_t>(c) < is_child.size()) is_child[static_cast<std::size_t>(c)] = 1;
    for (std::size_t i = 0; i < model.nodes.size(); ++i)
      if (!is_child[i]) roots.push_back(static_cast<int>(i));
  }
  for (int r : roots) visit(model, r, Eigen::Matrix4d::Identity(), &state, &extras);
  // The importers give positions in the mesh's own frame (morph targets) or
  // the skinned mesh node's frame: express the nodes there too.
  if (state.have_mesh_frame && state.mesh_frame.allFinite() && std::abs(state.mesh_frame.determinant()) > 1e-300) {
    const Eigen::Matrix4d to_mesh = state.mesh_frame.inverse();
    for (auto& [name, p] : extras.node_positions) p = (to_mesh * p.homogeneous()).head<3>();
  }

  if (!model.meshes.empty() && !model.meshes[0].primitives.empty()) {
    const tinygltf::Primitive& primitive = model.meshes[0].primitives[0];
    std::size_t vertex_count = 0;
    if (const auto it = primitive.attributes.find("POSITION"); it != primitive.attributes.end() && it->second >= 0 &&
                                                                 static_cast<std::size_t>(it->second) < model.accessors.size())
      vertex_count = model.accessors[static_cast<std::size_t>(it->second)].count;
    for (const auto& [name, index] : primitive.attributes) {
      if (name.empty() || name[0] != '_') continue;
      const std::string element = "attribute " + name;
      if (index < 0 || static_cast<std::size_t>(index) >= model.accessors.size())
        return Status::error(ErrorCode::kInvalidArgument, "%s: %s: accessor %d does not exist", file.c_str(),
                             element.c_str(), index);
      const tinygltf::Accessor& accessor = model.accessors[static_cast<std::size_t>(index)];
      if (accessor.type != TINYGLTF_TYPE_SCALAR) continue;  // only scalar attributes paint handles or stiffness
      if (accessor.count != vertex_count)
        return Status::error(ErrorCode::kConnectivityMismatch, "%s: %s has %zu values for %zu vertices", file.c_str(),
                             element.c_str(), accessor.count, vertex_count);
      std::vector<double> values;
      const detail::Where where{file, element};
      if (detail::component_size(accessor.componentType) == 0)
        return Status::error(ErrorCode::kInvalidArgument, "%s: %s: invalid component type %d", file.c_str(),
                             element.c_str(), accessor.componentType);
      if (Status s = detail::read_accessor(model, accessor, where, &values); !s.ok()) return s;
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
      std::vector<float> floats(values.size());
      for (std::size_t v = 0; v < values.size(); ++v) {
        floats[v] = static_cast<float>(values[v] * scale);
        if (!std::isfinite(floats[v]))
          return Status::error(ErrorCode::kNonFiniteInput, "%s: %s: value %zu is not finite", file.c_str(),
                               element.c_str(), v);
      }
      extras.vertex_attributes.emplace_back(name, std::move(floats));
    }
  }
  *out = std::move(extras);
  return Status::ok_status();
}

}  // namespace shellik::baker

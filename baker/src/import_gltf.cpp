// glTF 2.0 pose-set import from morph targets. The bounds-checked accessor
// reading lives in gltf_read.h, shared with the skinned importer.
#include <algorithm>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "file_io.h"
#include "gltf_read.h"
#include "shellik/baker/import.h"

namespace shellik::baker {

using detail::accessor_element;
using detail::check_finite;
using detail::display_name;
using detail::load_model;
using detail::read_accessor;
using detail::vec3_accessor;
using detail::Where;

namespace {

// One primitive's rest positions, triangles (0-based within the primitive)
// and morph-target poses.
struct PrimitivePoses {
  std::vector<Vec3> rest;
  std::vector<Triangle> triangles;
  std::vector<std::vector<Vec3>> examples;
};

Status read_primitive_poses(const tinygltf::Model& model, const tinygltf::Primitive& prim, const std::string& file,
                            const std::string& prim_name, PrimitivePoses* out) {
  // tinygltf reports an absent mode as -1 or as TRIANGLES depending on version.
  if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != -1) {
    return Status::error(ErrorCode::kInvalidArgument,
                         "%s: %s: mode %d is not TRIANGLES (4)", file.c_str(), prim_name.c_str(),
                         prim.mode);
  }
  const auto pos_it = prim.attributes.find("POSITION");
  if (pos_it == prim.attributes.end()) {
    return Status::error(ErrorCode::kInvalidArgument, "%s: %s: no POSITION attribute", file.c_str(),
                         prim_name.c_str());
  }
  const Where pos_where{file, accessor_element(prim_name + " POSITION", pos_it->second)};
  const tinygltf::Accessor* pos_accessor = nullptr;
  Status s = vec3_accessor(model, pos_it->second, pos_where, &pos_accessor);
  if (!s.ok()) return s;
  const std::size_t vertex_count = pos_accessor->count;
  if (vertex_count == 0) {
    return Status::error(ErrorCode::kEmptyMesh, "%s: %s: no vertices", file.c_str(),
                         pos_where.element.c_str());
  }
  if (vertex_count > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max())) {
    return Status::error(ErrorCode::kInvalidArgument, "%s: %s: %zu vertices is too many",
                         file.c_str(), pos_where.element.c_str(), vertex_count);
  }
  std::vector<double> rest_xyz;
  s = read_accessor(model, *pos_accessor, pos_where, &rest_xyz);
  if (!s.ok()) return s;
  s = check_finite(rest_xyz, pos_where);
  if (!s.ok()) return s;
  s = detail::read_triangles(model, prim, file, prim_name, vertex_count, &out->triangles);
  if (!s.ok()) return s;
  if (out->triangles.empty()) {
    return Status::error(ErrorCode::kEmptyMesh, "%s: %s: no triangles", file.c_str(),
                         prim_name.c_str());
  }
  out->rest.resize(vertex_count);
  for (std::size_t v = 0; v < vertex_count; ++v) {
    out->rest[v] = Vec3(rest_xyz[3 * v], rest_xyz[3 * v + 1], rest_xyz[3 * v + 2]);
  }
  out->examples.reserve(prim.targets.size());
  for (std::size_t t = 0; t < prim.targets.size(); ++t) {
    const std::string target_name = prim_name + " target " + std::to_string(t);
    const auto it = prim.targets[t].find("POSITION");
    if (it == prim.targets[t].end()) {
      out->examples.push_back(out->rest);  // no POSITION delta: the rest pose
      continue;
    }
    const Where where{file, accessor_element(target_name + " POSITION", it->second)};
    const tinygltf::Accessor* accessor = nullptr;
    s = vec3_accessor(model, it->second, where, &accessor);
    if (!s.ok()) return s;
    if (accessor->count != vertex_count) {
      return Status::error(ErrorCode::kConnectivityMismatch,
                           "%s: %s: %zu deltas, POSITION has %zu vertices", file.c_str(),
                           where.element.c_str(), accessor->count, vertex_count);
    }
    std::vector<double> delta;
    s = read_accessor(model, *accessor, where, &delta);
    if (!s.ok()) return s;
    s = check_finite(delta, where);
    if (!s.ok()) return s;
    std::vector<Vec3> pose(vertex_count);
    for (std::size_t v = 0; v < vertex_count; ++v) {
      pose[v] = out->rest[v] + Vec3(delta[3 * v], delta[3 * v + 1], delta[3 * v + 2]);
    }
    out->examples.push_back(std::move(pose));
  }
  return Status::ok_status();
}

}  // namespace

Status import_pose_set_gltf(const std::string& path, PoseSet* out) { return import_pose_set_gltf(path, out, nullptr); }

Status import_pose_set_gltf(const std::string& path, PoseSet* out, std::vector<std::string>* notes) {
  return import_pose_set_gltf(path, GltfSelection{}, out, notes);
}

Status import_pose_set_gltf(const std::string& path, const GltfSelection& selection, PoseSet* out,
                            std::vector<std::string>* notes) {
  const std::string file = display_name(path);
  if (out == nullptr) {
    return Status::error(ErrorCode::kInvalidArgument, "%s: output PoseSet is null", file.c_str());
  }
  tinygltf::Model model;
  Status s = load_model(path, file, &model);
  if (!s.ok()) return s;

  int mesh_index = 0;
  std::vector<std::size_t> chosen;
  s = detail::select_mesh(model, selection, file, &mesh_index, &chosen);
  if (!s.ok()) return s;
  const tinygltf::Mesh& mesh = model.meshes[static_cast<std::size_t>(mesh_index)];
  // Points and lines (a hair guide, a debug line) carry no surface: by
  // default they are left out, and said so; asked for by --primitive, or
  // when nothing else is left, they are an error (read_primitive_poses).
  std::vector<std::string> not_triangles;
  auto leave_out = [&](int m, std::size_t p) {
    not_triangles.push_back("mesh " + std::to_string(m) + " primitive " + std::to_string(p) + ": left out (mode " +
                            std::to_string(model.meshes[static_cast<std::size_t>(m)].primitives[p].mode) + ", not triangles)");
  };
  {
    const std::vector<std::size_t> kept = detail::triangle_primitives(mesh, selection, chosen);
    for (const std::size_t p : chosen)
      if (std::find(kept.begin(), kept.end(), p) == kept.end()) leave_out(mesh_index, p);
    chosen = kept;
  }
  auto label_of = [&](int m) {
    return "mesh " + std::to_string(m) +
           (model.meshes[static_cast<std::size_t>(m)].name.empty() ? "" : " '" + model.meshes[static_cast<std::size_t>(m)].name + "'");
  };
  const std::string mesh_label = label_of(mesh_index);
  // The chosen primitives of the mesh (by default all: a game mesh has one
  // per material), merged in order into one render mesh: entry k's vertices
  // follow those of entries 0..k-1. All must carry the same morph targets.
  PoseSet set;
  std::string sizes;
  // Meshes that share the selected mesh's morph targets follow it, every
  // primitive, moved into its frame (gltf_read.h).
  const std::vector<detail::SharedMesh> shared = detail::meshes_sharing_targets(model, selection, mesh_index);
  struct Source {
    int mesh;
    int node;  // for a merged instance: the node that shows it (-1: none, or the selected mesh's own)
    std::size_t primitive;
    Eigen::Matrix4d to_first;
    int shared_entry;  // index into `shared`, -1 for the selected mesh's own primitives
  };
  std::vector<Source> sources;
  for (const std::size_t p : chosen) sources.push_back({mesh_index, -1, p, Eigen::Matrix4d::Identity(), -1});
  std::vector<std::size_t> shared_vertices(shared.size(), 0);  // for the notes
  for (const detail::SharedMesh& m : shared)
    for (std::size_t p = 0; p < model.meshes[static_cast<std::size_t>(m.mesh)].primitives.size(); ++p) {
      if (detail::is_triangle_primitive(model.meshes[static_cast<std::size_t>(m.mesh)].primitives[p])) {
        sources.push_back({m.mesh, m.node, p, m.to_first, static_cast<int>(&m - shared.data())});
      } else {
        leave_out(m.mesh, p);
      }
    }
  for (std::size_t k = 0; k < sources.size(); ++k) {
    const Source& source = sources[k];
    const tinygltf::Mesh& from = model.meshes[static_cast<std::size_t>(source.mesh)];
    const std::size_t p = source.primitive;
    const std::string prim_name = "mesh " + std::to_string(source.mesh) + " primitive " + std::to_string(p);
    PrimitivePoses part;
    s = read_primitive_poses(model, from.primitives[p], file, prim_name, &part);
    if (!s.ok()) return s;
    if (k > 0 && part.examples.size() != set.examples.size()) {
      return Status::error(ErrorCode::kConnectivityMismatch,
                           "%s: %s has %zu morph targets, primitive %zu has %zu: the primitives of one mesh must "
                           "share their targets (--primitive picks some)", file.c_str(), prim_name.c_str(),
                           part.examples.size(), chosen[0], set.examples.size());
    }
    if (source.shared_entry >= 0) {
      const Eigen::Matrix4d& t = source.to_first;
      auto move = [&](Vec3& q) { q = (t * q.homogeneous()).head<3>(); };
      for (Vec3& q : part.rest) move(q);
      for (auto& example : part.examples)
        for (Vec3& q : example) move(q);
    }
    const auto offset = static_cast<std::int32_t>(set.rest.size());
    if (set.rest.size() + part.rest.size() > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max())) {
      return Status::error(ErrorCode::kInvalidArgument, "%s: %s has too many vertices", file.c_str(), mesh_label.c_str());
    }
    set.parts.push_back(detail::primitive_part(model, from.primitives[p], p, set.rest.size(), part.rest.size(),
                                               set.triangles.size(), part.triangles.size()));
    // Parts of several meshes or instances: say whose (the node's name for a
    // merged instance, else the mesh's).
    if (!shared.empty()) {
      const std::string& node_name = source.node >= 0 ? model.nodes[static_cast<std::size_t>(source.node)].name : std::string();
      const std::string owner = !node_name.empty() && source.shared_entry >= 0 ? node_name
                                : from.name.empty()                       ? "mesh " + std::to_string(source.mesh)
                                                                          : from.name;
      set.parts.back().name = owner + "/" + set.parts.back().name;
    }
    set.rest.insert(set.rest.end(), part.rest.begin(), part.rest.end());
    for (const Triangle& t : part.triangles) set.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
    if (k == 0) {
      set.examples = std::move(part.examples);
    } else {
      for (std::size_t i = 0; i < set.examples.size(); ++i)
        set.examples[i].insert(set.examples[i].end(), part.examples[i].begin(), part.examples[i].end());
    }
    if (source.shared_entry < 0) {
      sizes += (k ? " + " : "") + std::to_string(part.rest.size());
    } else {
      shared_vertices[static_cast<std::size_t>(source.shared_entry)] += part.rest.size();
    }
  }
  if (notes != nullptr) {
    notes->clear();
    std::string taken;
    for (std::size_t k = 0; k < chosen.size(); ++k) taken += (k ? ", " : "") + std::to_string(chosen[k]);
    const std::string counts = " (" + sizes + " vertices, " + std::to_string(set.examples.size()) + " morph targets)";
    if (selection.primitives.empty()) {  // all of them, in file order
      notes->push_back(mesh_label + ": " + std::to_string(chosen.size()) + " primitive" +
                       (chosen.size() == 1 ? "" : "s") + counts);
    } else {
      notes->push_back(mesh_label + ": primitive" + (chosen.size() == 1 ? " " : "s ") + taken + " of " +
                       std::to_string(mesh.primitives.size()) + counts);
    }
    if (!selection.primitives.empty())
      for (std::size_t p = 0; p < mesh.primitives.size(); ++p)
        if (std::find(chosen.begin(), chosen.end(), p) == chosen.end())
          notes->push_back(mesh_label + " primitive " + std::to_string(p) + ": left out (not in --primitive)");
    notes->insert(notes->end(), not_triangles.begin(), not_triangles.end());
    for (const detail::SharedMesh& m : shared) {
      const std::size_t vertices = shared_vertices[static_cast<std::size_t>(&m - shared.data())];
      const std::string node =
          m.node < 0 ? std::string()
                     : " under node " + std::to_string(m.node) +
                           (model.nodes[static_cast<std::size_t>(m.node)].name.empty()
                                ? std::string()
                                : " '" + model.nodes[static_cast<std::size_t>(m.node)].name + "'");
      notes->push_back(label_of(m.mesh) + node + ": merged after " + mesh_label + ", " +
                       std::to_string(model.meshes[static_cast<std::size_t>(m.mesh)].primitives.size()) + " primitive(s), " +
                       std::to_string(vertices) + " vertices (" +
                       (m.mesh == mesh_index ? "another instance of it" : "it shares the morph targets by name") + ")");
    }
    if (shared.empty() || shared.front().mesh != mesh_index) {
      std::size_t instances = 0;
      for (const tinygltf::Node& node : model.nodes) instances += node.mesh == mesh_index ? 1 : 0;
      if (instances > 1)
        notes->push_back(mesh_label + ": shown by " + std::to_string(instances) +
                         " nodes; the first is read, the others are left out (--mesh and --primitive read one instance)");
    }
    for (std::size_t m = 0; m < model.meshes.size(); ++m) {
      if (static_cast<int>(m) == mesh_index ||
          std::any_of(shared.begin(), shared.end(), [&](const detail::SharedMesh& x) { return x.mesh == static_cast<int>(m); }))
        continue;
      const char* why = !selection.mesh.empty() || !selection.primitives.empty()
                            ? "--mesh and --primitive read the one mesh they name"
                            : "its morph targets are not the read mesh's by name; --mesh picks it";
      notes->push_back(label_of(static_cast<int>(m)) + ": left out (" + why + ")");
    }
  }

  // Names: the mesh's extras.targetNames when it is usable, else target_N.
  std::vector<std::string> names = detail::target_names(mesh);
  if (names.size() != set.examples.size()) {
    names.clear();
    for (std::size_t i = 0; i < set.examples.size(); ++i) names.push_back("target_" + std::to_string(i));
  }
  set.names = std::move(names);
  *out = std::move(set);
  return Status::ok_status();
}

}  // namespace shellik::baker

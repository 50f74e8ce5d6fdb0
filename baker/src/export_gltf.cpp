#include "shellik/baker/export_gltf.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

#include "shellik/baker/asset_writer.h"

namespace shellik::baker {
namespace {

std::vector<std::string> target_names(const PoseSet& poses) {
  if (!poses.names.empty()) return poses.names;
  std::vector<std::string> names;
  for (std::size_t i = 0; i < poses.examples.size(); ++i) names.push_back("target_" + std::to_string(i));
  return names;
}

Status check(const PoseSet& poses) {
  if (poses.rest.empty() || poses.triangles.empty())
    return Status::error(ErrorCode::kInvalidArgument, "glTF export: the mesh has %zu vertices and %zu triangles",
                         poses.rest.size(), poses.triangles.size());
  if (!poses.names.empty() && poses.names.size() != poses.examples.size())
    return Status::error(ErrorCode::kInvalidArgument, "glTF export: %zu names for %zu examples", poses.names.size(),
                         poses.examples.size());
  // One buffer: indices, rest and every target, each 4 bytes per number.
  const double bytes = 12.0 * static_cast<double>(poses.triangles.size()) +
                       12.0 * static_cast<double>(poses.rest.size()) * static_cast<double>(1 + poses.examples.size());
  if (bytes > static_cast<double>(std::numeric_limits<std::uint32_t>::max()) / 2)
    return Status::error(ErrorCode::kInvalidArgument, "glTF export: the mesh is too big for one buffer");
  for (std::size_t t = 0; t < poses.triangles.size(); ++t)
    for (std::int32_t v : poses.triangles[t])
      if (v < 0 || static_cast<std::size_t>(v) >= poses.rest.size())
        return Status::error(ErrorCode::kInvalidArgument, "glTF export: triangle %zu uses vertex %d of %zu", t, v,
                             poses.rest.size());
  for (std::size_t e = 0; e <= poses.examples.size(); ++e) {
    const std::vector<Vec3>& pose = e == 0 ? poses.rest : poses.examples[e - 1];
    if (pose.size() != poses.rest.size())
      return Status::error(ErrorCode::kInvalidArgument, "glTF export: example %zu has %zu vertices, rest %zu", e - 1,
                           pose.size(), poses.rest.size());
    for (const Vec3& p : pose)
      if (!p.allFinite()) return Status::error(ErrorCode::kInvalidArgument, "glTF export: a non-finite position");
  }
  return Status::ok_status();
}

}  // namespace

void start_gltf_model(tinygltf::Model* model, const std::string& generator) {
  model->asset.version = "2.0";
  model->asset.generator = generator;
  model->buffers.resize(1);
}

void add_gltf_scene(tinygltf::Model* model, int mesh, const std::string& node_name) {
  tinygltf::Node node;
  node.name = node_name;
  node.mesh = mesh;
  model->nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes.push_back(static_cast<int>(model->nodes.size() - 1));
  model->scenes.push_back(scene);
  model->defaultScene = static_cast<int>(model->scenes.size() - 1);
}

int append_gltf_view(tinygltf::Model* model, const void* bytes, std::size_t size, int target) {
  std::vector<unsigned char>& data = model->buffers[0].data;
  data.resize((data.size() + 3) & ~std::size_t{3});
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = data.size();
  view.byteLength = size;
  view.target = target;
  const auto* p = static_cast<const unsigned char*>(bytes);
  data.insert(data.end(), p, p + size);
  model->bufferViews.push_back(view);
  return static_cast<int>(model->bufferViews.size() - 1);
}

int append_gltf_accessor(tinygltf::Model* model, int view, int component_type, int type, std::size_t count,
                         std::vector<double> min, std::vector<double> max) {
  tinygltf::Accessor accessor;
  accessor.bufferView = view;
  accessor.componentType = component_type;
  accessor.type = type;
  accessor.count = count;
  accessor.minValues = std::move(min);
  accessor.maxValues = std::move(max);
  model->accessors.push_back(accessor);
  return static_cast<int>(model->accessors.size() - 1);
}

int append_gltf_indices(tinygltf::Model* model, std::span<const std::uint32_t> indices) {
  const int view = append_gltf_view(model, indices.data(), indices.size_bytes(), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  return append_gltf_accessor(model, view, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, indices.size());
}

int append_gltf_vec3(tinygltf::Model* model, std::span<const float> xyz, bool bounds) {
  const int view = append_gltf_view(model, xyz.data(), xyz.size_bytes(), TINYGLTF_TARGET_ARRAY_BUFFER);
  std::vector<double> lo, hi;
  if (bounds) {
    lo.assign(3, std::numeric_limits<double>::infinity());
    hi.assign(3, -std::numeric_limits<double>::infinity());
    for (std::size_t i = 0; i < xyz.size(); ++i) {
      lo[i % 3] = std::min(lo[i % 3], static_cast<double>(xyz[i]));
      hi[i % 3] = std::max(hi[i % 3], static_cast<double>(xyz[i]));
    }
    if (xyz.empty()) lo = hi = {0, 0, 0};
  }
  return append_gltf_accessor(model, view, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, xyz.size() / 3,
                              std::move(lo), std::move(hi));
}

Status write_glb(const tinygltf::Model& model, std::vector<std::byte>* glb) {
  if (glb == nullptr) return Status::error(ErrorCode::kInvalidArgument, "glTF export: no output");
  std::ostringstream stream;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&model, stream, /*prettyPrint=*/false, /*writeBinary=*/true))
    return Status::error(ErrorCode::kInvalidArgument, "glTF export: tinygltf could not write the model");
  const std::string bytes = stream.str();
  glb->resize(bytes.size());
  std::memcpy(glb->data(), bytes.data(), bytes.size());
  return Status::ok_status();
}

Status write_glb(const tinygltf::Model& model, const std::string& path) {
  std::vector<std::byte> bytes;
  if (Status s = write_glb(model, &bytes); !s.ok()) return Status::error(s.code(), "%s: %s", path.c_str(), s.message());
  return write_file_atomically(path, bytes);
}

PoseSet quantize_pose_set_for_gltf(const PoseSet& poses) {
  PoseSet out;
  out.triangles = poses.triangles;
  out.names = target_names(poses);
  out.rest.reserve(poses.rest.size());
  for (const Vec3& p : poses.rest) out.rest.push_back(p.cast<float>().cast<double>());
  for (const std::vector<Vec3>& example : poses.examples) {
    std::vector<Vec3> q(example.size());
    for (std::size_t v = 0; v < example.size() && v < out.rest.size(); ++v)
      q[v] = out.rest[v] + (example[v] - out.rest[v]).cast<float>().cast<double>();
    out.examples.push_back(std::move(q));
  }
  return out;
}

Status export_pose_set_glb(const PoseSet& poses, std::vector<std::byte>* glb) {
  return export_pose_set_glb(poses, std::span<const PaintedAttribute>{}, glb);
}

Status export_pose_set_glb(const PoseSet& poses, std::span<const PaintedAttribute> attributes,
                           std::vector<std::byte>* glb) {
  if (glb == nullptr) return Status::error(ErrorCode::kInvalidArgument, "glTF export: no output");
  if (Status s = check(poses); !s.ok()) return s;
  for (const auto& [name, values] : attributes) {
    if (name.size() < 2 || name[0] != '_')
      return Status::error(ErrorCode::kInvalidArgument, "glTF export: attribute '%s' must be named _NAME", name.c_str());
    if (values.size() != poses.rest.size())
      return Status::error(ErrorCode::kInvalidArgument, "glTF export: attribute '%s' has %zu values for %zu vertices",
                           name.c_str(), values.size(), poses.rest.size());
    for (std::size_t v = 0; v < values.size(); ++v)
      if (!std::isfinite(values[v]))
        return Status::error(ErrorCode::kInvalidArgument, "glTF export: attribute '%s' of vertex %zu is not finite",
                             name.c_str(), v);
  }
  tinygltf::Model model;
  start_gltf_model(&model, "shellik");

  std::vector<std::uint32_t> indices;
  indices.reserve(poses.triangles.size() * 3);
  for (const Triangle& t : poses.triangles)
    for (std::int32_t v : t) indices.push_back(static_cast<std::uint32_t>(v));

  tinygltf::Primitive primitive;
  primitive.mode = TINYGLTF_MODE_TRIANGLES;
  primitive.indices = append_gltf_indices(&model, indices);
  std::vector<float> rest(poses.rest.size() * 3);
  for (std::size_t v = 0; v < poses.rest.size(); ++v)
    for (int c = 0; c < 3; ++c) rest[3 * v + static_cast<std::size_t>(c)] = static_cast<float>(poses.rest[v][c]);
  primitive.attributes["POSITION"] = append_gltf_vec3(&model, rest, /*bounds=*/true);
  for (const std::vector<Vec3>& example : poses.examples) {
    std::vector<float> delta(example.size() * 3);
    for (std::size_t v = 0; v < example.size(); ++v)
      for (int c = 0; c < 3; ++c) {
        const auto i = 3 * v + static_cast<std::size_t>(c);
        delta[i] = static_cast<float>(example[v][c] - static_cast<double>(rest[i]));
      }
    primitive.targets.push_back({{"POSITION", append_gltf_vec3(&model, delta, /*bounds=*/true)}});
  }
  for (const auto& [name, values] : attributes) {
    const int view = append_gltf_view(&model, values.data(), values.size() * sizeof(float), TINYGLTF_TARGET_ARRAY_BUFFER);
    primitive.attributes[name] =
        append_gltf_accessor(&model, view, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, values.size());
  }

  tinygltf::Mesh mesh;
  mesh.name = "shellik";
  mesh.primitives.push_back(primitive);
  mesh.weights.assign(poses.examples.size(), 0.0);
  tinygltf::Value::Array names;
  for (const std::string& name : target_names(poses)) names.emplace_back(name);
  tinygltf::Value::Object extras;
  extras["targetNames"] = tinygltf::Value(std::move(names));
  mesh.extras = tinygltf::Value(std::move(extras));
  model.meshes.push_back(mesh);
  add_gltf_scene(&model, 0, "");

  return write_glb(model, glb);
}

Status export_pose_set_glb(const PoseSet& poses, const std::string& path) {
  return export_pose_set_glb(poses, std::span<const PaintedAttribute>{}, path);
}

Status export_pose_set_glb(const PoseSet& poses, std::span<const PaintedAttribute> attributes,
                           const std::string& path) {
  std::vector<std::byte> bytes;
  if (Status s = export_pose_set_glb(poses, attributes, &bytes); !s.ok())
    return Status::error(s.code(), "%s: %s", path.c_str(), s.message());
  return write_file_atomically(path, bytes);
}

}  // namespace shellik::baker

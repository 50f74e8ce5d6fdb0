#include "export_glb.h"

#include <algorithm>
#include <cstring>
#include <limits>

#include <tiny_gltf.h>

namespace shellik::demo {
namespace {

// Appends `bytes` to the buffer (4-byte aligned) and returns its view index.
int add_view(tinygltf::Model& model, const void* bytes, std::size_t size, int target) {
  std::vector<unsigned char>& data = model.buffers[0].data;
  data.resize((data.size() + 3) & ~std::size_t{3});
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = data.size();
  view.byteLength = size;
  view.target = target;
  const auto* p = static_cast<const unsigned char*>(bytes);
  data.insert(data.end(), p, p + size);
  model.bufferViews.push_back(view);
  return static_cast<int>(model.bufferViews.size() - 1);
}

int add_accessor(tinygltf::Model& model, int view, int component, int type, std::size_t count,
                 std::vector<double> min = {}, std::vector<double> max = {}) {
  tinygltf::Accessor a;
  a.bufferView = view;
  a.componentType = component;
  a.type = type;
  a.count = count;
  a.minValues = std::move(min);
  a.maxValues = std::move(max);
  model.accessors.push_back(a);
  return static_cast<int>(model.accessors.size() - 1);
}

int add_vec3(tinygltf::Model& model, const std::vector<float>& xyz, bool bounds) {
  const int view = add_view(model, xyz.data(), xyz.size() * sizeof(float), TINYGLTF_TARGET_ARRAY_BUFFER);
  std::vector<double> lo, hi;
  if (bounds) {
    lo.assign(3, std::numeric_limits<double>::max());
    hi.assign(3, std::numeric_limits<double>::lowest());
    for (std::size_t i = 0; i < xyz.size(); ++i) {
      lo[i % 3] = std::min(lo[i % 3], static_cast<double>(xyz[i]));
      hi[i % 3] = std::max(hi[i % 3], static_cast<double>(xyz[i]));
    }
    if (xyz.empty()) lo = hi = {0, 0, 0};
  }
  return add_accessor(model, view, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, xyz.size() / 3, lo, hi);
}

}  // namespace

std::string export_glb(const std::string& path, const Asset& asset, const std::vector<std::vector<RenderVertex>>& frames,
                       double fps) {
  const std::size_t n = asset.render_vertex_count();
  if (frames.empty()) return "nothing to export (no frames played)";
  for (const auto& f : frames)
    if (f.size() != n) return "a played frame has the wrong vertex count";

  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "shellik-demo";
  model.buffers.resize(1);

  const auto triangles = asset.render_triangles();
  const int index_view = add_view(model, triangles.data(), triangles.size_bytes(), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  const int indices = add_accessor(model, index_view, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR,
                                   triangles.size());

  std::vector<float> base(3 * n), base_normal(3 * n), delta(3 * n);
  const auto rest = asset.render_rest();
  for (std::size_t v = 0; v < n; ++v) {
    base[3 * v] = rest[v].x;
    base[3 * v + 1] = rest[v].y;
    base[3 * v + 2] = rest[v].z;
    for (int c = 0; c < 3; ++c) base_normal[3 * v + c] = frames[0][v].normal[c];
  }
  tinygltf::Primitive primitive;
  primitive.mode = TINYGLTF_MODE_TRIANGLES;
  primitive.indices = indices;
  primitive.attributes["POSITION"] = add_vec3(model, base, true);
  primitive.attributes["NORMAL"] = add_vec3(model, base_normal, false);
  tinygltf::Value::Array target_names;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    std::map<std::string, int> target;
    for (std::size_t v = 0; v < n; ++v)
      for (int c = 0; c < 3; ++c) delta[3 * v + c] = frames[f][v].position[c] - base[3 * v + c];
    target["POSITION"] = add_vec3(model, delta, true);
    for (std::size_t v = 0; v < n; ++v)
      for (int c = 0; c < 3; ++c) delta[3 * v + c] = frames[f][v].normal[c] - base_normal[3 * v + c];
    target["NORMAL"] = add_vec3(model, delta, false);
    primitive.targets.push_back(target);
    target_names.emplace_back("frame_" + std::to_string(f));
  }
  tinygltf::Mesh mesh;
  mesh.name = "shellik_played";
  mesh.primitives.push_back(primitive);
  mesh.weights.assign(frames.size(), 0.0);
  mesh.weights[0] = 1.0;
  tinygltf::Value::Object extras;
  extras["targetNames"] = tinygltf::Value(target_names);
  mesh.extras = tinygltf::Value(extras);
  model.meshes.push_back(mesh);

  tinygltf::Node node;
  node.name = "shellik_played";
  node.mesh = 0;
  model.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes.push_back(0);
  model.scenes.push_back(scene);
  model.defaultScene = 0;

  // Weights animation: frame f shows target f alone, held (STEP) until the next.
  const std::size_t k = frames.size();
  std::vector<float> times(k), weights(k * k, 0.0f);
  for (std::size_t f = 0; f < k; ++f) {
    times[f] = static_cast<float>(static_cast<double>(f) / fps);
    weights[f * k + f] = 1.0f;
  }
  const int time_view = add_view(model, times.data(), times.size() * sizeof(float), 0);
  const int time_accessor = add_accessor(model, time_view, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, k,
                                         {times.front()}, {times.back()});
  const int weight_view = add_view(model, weights.data(), weights.size() * sizeof(float), 0);
  const int weight_accessor =
      add_accessor(model, weight_view, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, weights.size());
  tinygltf::Animation animation;
  animation.name = "played";
  tinygltf::AnimationSampler sampler;
  sampler.input = time_accessor;
  sampler.output = weight_accessor;
  sampler.interpolation = "STEP";
  animation.samplers.push_back(sampler);
  tinygltf::AnimationChannel channel;
  channel.sampler = 0;
  channel.target_node = 0;
  channel.target_path = "weights";
  animation.channels.push_back(channel);
  model.animations.push_back(animation);

  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToFile(&model, path, /*embedImages=*/true, /*embedBuffers=*/true, /*prettyPrint=*/false,
                                   /*writeBinary=*/true))
    return path + ": cannot write the glTF file";
  return "";
}

}  // namespace shellik::demo

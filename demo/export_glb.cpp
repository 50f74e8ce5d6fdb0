#include "export_glb.h"

#include <tiny_gltf.h>

#include "shellik/baker/export_gltf.h"

namespace shellik::demo {

using baker::append_gltf_accessor;
using baker::append_gltf_vec3;
using baker::append_gltf_view;

std::string export_glb(const std::string& path, const Asset& asset, const std::vector<std::vector<RenderVertex>>& frames,
                       double fps) {
  const std::size_t n = asset.render_vertex_count();
  if (frames.empty()) return "nothing to export (no frames played)";
  for (const auto& f : frames)
    if (f.size() != n) return "a played frame has the wrong vertex count";

  tinygltf::Model model;
  baker::start_gltf_model(&model, "shellik-demo");

  const auto triangles = asset.render_triangles();
  const int indices = baker::append_gltf_indices(&model, triangles);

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
  primitive.attributes["POSITION"] = append_gltf_vec3(&model, base, true);
  primitive.attributes["NORMAL"] = append_gltf_vec3(&model, base_normal, false);
  tinygltf::Value::Array target_names;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    std::map<std::string, int> target;
    for (std::size_t v = 0; v < n; ++v)
      for (int c = 0; c < 3; ++c) delta[3 * v + c] = frames[f][v].position[c] - base[3 * v + c];
    target["POSITION"] = append_gltf_vec3(&model, delta, true);
    for (std::size_t v = 0; v < n; ++v)
      for (int c = 0; c < 3; ++c) delta[3 * v + c] = frames[f][v].normal[c] - base_normal[3 * v + c];
    target["NORMAL"] = append_gltf_vec3(&model, delta, false);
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
  baker::add_gltf_scene(&model, 0, "shellik_played");

  // Weights animation: frame f shows target f alone, held (STEP) until the next.
  const std::size_t k = frames.size();
  std::vector<float> times(k), weights(k * k, 0.0f);
  for (std::size_t f = 0; f < k; ++f) {
    times[f] = static_cast<float>(static_cast<double>(f) / fps);
    weights[f * k + f] = 1.0f;
  }
  const int time_view = append_gltf_view(&model, times.data(), times.size() * sizeof(float), 0);
  const int time_accessor = append_gltf_accessor(&model, time_view, TINYGLTF_COMPONENT_TYPE_FLOAT,
                                                 TINYGLTF_TYPE_SCALAR, k, {times.front()}, {times.back()});
  const int weight_view = append_gltf_view(&model, weights.data(), weights.size() * sizeof(float), 0);
  const int weight_accessor =
      append_gltf_accessor(&model, weight_view, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, weights.size());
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

  const Status written = baker::write_glb(model, path);
  return written.ok() ? "" : written.message();
}

}  // namespace shellik::demo

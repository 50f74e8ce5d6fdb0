#include "skinned_bar.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <numbers>
#include <string>
#include <tuple>
#include <utility>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "shellik/content/shapes.h"
#include "glb_writer.h"
#include "test_files.h"

namespace shellik::testing {
namespace {

using nlohmann::json;

constexpr int kJoints = 5;         // j0..j3 carry the bar, "tip" carries nothing
constexpr double kBlendHalf = 0.25;  // half-width of the blend about an inner joint

// (joint, weight) pairs of a vertex at height z.
std::array<std::pair<int, float>, 2> weights_at(double z) {
  for (int b = 1; b < kJoints - 1; ++b) {
    if (std::abs(z - b) < kBlendHalf) {
      const auto upper = static_cast<float>((z - (b - kBlendHalf)) / (2 * kBlendHalf));
      return {{{b - 1, 1.0f - upper}, {b, upper}}};
    }
  }
  const int j = std::clamp(static_cast<int>(std::floor(z)), 0, kJoints - 2);
  return {{{j, 1.0f}, {0, 0.0f}}};
}

void push_quaternion(std::vector<float>* out, double degrees, const Vec3& axis) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(degrees * std::numbers::pi / 180.0, axis));
  out->insert(out->end(), {static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z()),
                           static_cast<float>(q.w())});
}

}  // namespace

std::vector<unsigned char> skinned_bar_glb(bool second_mesh_node) {
  const PoseSet bar = content::make_bar();  // length 4, 33 rings of 12
  GlbWriter b("shellik tests (skinned_bar.cpp)");

  const int index_accessor = b.triangles(bar.triangles);
  const int position_accessor = b.points(bar.rest, true);
  std::vector<std::uint8_t> joints;
  std::vector<float> weights;
  for (const Vec3& p : bar.rest) {
    const auto w = weights_at(p.z());
    joints.insert(joints.end(), {static_cast<std::uint8_t>(w[0].first), static_cast<std::uint8_t>(w[1].first), 0, 0});
    weights.insert(weights.end(), {w[0].second, w[1].second, 0.0f, 0.0f});
  }
  const std::size_t n = bar.rest.size();
  const int joint_accessor = b.integers(joints.data(), joints.size(), 5121, "VEC4", n);
  const int weight_accessor = b.floats(weights, "VEC4", n);
  std::vector<float> ibm;
  for (int j = 0; j < kJoints; ++j) {
    ibm.insert(ibm.end(), {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, -static_cast<float>(j), 1});
  }
  const int ibm_accessor = b.floats(ibm, "MAT4", kJoints);

  json& doc = b.doc;
  doc["scene"] = 0;
  doc["scenes"] = json::array();
  doc["scenes"].push_back({{"nodes", json::array({0, 1})}});
  doc["nodes"] = json::array();
  doc["nodes"].push_back({{"name", "bar"}, {"mesh", 0}, {"skin", 0}});
  const char* names[kJoints] = {"j0", "j1", "j2", "j3", "tip"};
  for (int j = 0; j < kJoints; ++j) {
    json node = {{"name", names[j]}, {"translation", {0.0, 0.0, j == 0 ? 0.0 : 1.0}}};
    if (j + 1 < kJoints) node["children"] = json::array({j + 2});
    doc["nodes"].push_back(node);
  }
  const json primitive = {{"attributes",
                           {{"POSITION", position_accessor}, {"JOINTS_0", joint_accessor}, {"WEIGHTS_0", weight_accessor}}},
                          {"indices", index_accessor},
                          {"mode", 4}};
  doc["meshes"] = json::array();
  doc["meshes"].push_back({{"name", "bar"}, {"primitives", json::array({primitive})}});
  if (second_mesh_node) {  // the same mesh data as a second mesh on node 6, skinned by skin 0
    doc["meshes"].push_back({{"name", "bar_copy"}, {"primitives", json::array({primitive})}});
    doc["nodes"].push_back({{"name", "copy"}, {"mesh", 1}, {"skin", 0}, {"translation", {5.0, 0.0, 0.0}}});
    doc["scenes"][0]["nodes"].push_back(6);
  }
  doc["skins"] = json::array();
  doc["skins"].push_back({{"joints", json::array({1, 2, 3, 4, 5})}, {"skeleton", 1}, {"inverseBindMatrices", ibm_accessor}});

  // Clips: periodic keys at 24 fps.
  doc["animations"] = json::array();
  const auto clip = [&](const char* name, double seconds, const auto& channels) {
    const int keys = static_cast<int>(std::lround(seconds * 24.0)) + 1;
    std::vector<float> times;
    for (int k = 0; k < keys; ++k) times.push_back(static_cast<float>(k / 24.0));
    const int input = b.floats(times, "SCALAR", times.size(), true);
    json animation = {{"name", name}, {"channels", json::array()}, {"samplers", json::array()}};
    for (const auto& [node, path, value] : channels) {
      std::vector<float> out;
      for (int k = 0; k < keys; ++k) {
        const double s = std::sin(2.0 * std::numbers::pi * k / (keys - 1));
        value(s, &out);
      }
      const bool rotation = std::string(path) == "rotation";
      const int output = b.floats(out, rotation ? "VEC4" : "VEC3", static_cast<std::size_t>(keys));
      animation["samplers"].push_back({{"input", input}, {"output", output}, {"interpolation", "LINEAR"}});
      animation["channels"].push_back(
          {{"sampler", animation["samplers"].size() - 1}, {"target", {{"node", node}, {"path", path}}}});
    }
    doc["animations"].push_back(animation);
  };
  using Channel = std::tuple<int, const char*, std::function<void(double, std::vector<float>*)>>;
  const auto rotate = [](double degrees, Vec3 axis) {
    return [degrees, axis](double s, std::vector<float>* out) { push_quaternion(out, degrees * s, axis); };
  };
  clip("Bend", 1.0,
       std::vector<Channel>{
           {1, "translation",
            [](double s, std::vector<float>* out) { out->insert(out->end(), {0.0f, static_cast<float>(0.2 * s), 0.0f}); }},
           {2, "rotation", rotate(20, Vec3::UnitX())},
           {3, "rotation", rotate(30, Vec3::UnitX())},
           {4, "rotation", rotate(40, Vec3::UnitX())}});
  clip("Twist", 1.5,
       std::vector<Channel>{
           {1, "rotation", rotate(15, Vec3::UnitY())},
           {2, "rotation", rotate(45, Vec3::UnitZ())},
           {3, "rotation", rotate(45, Vec3::UnitZ())},
           {4, "rotation", rotate(45, Vec3::UnitZ())},
           {5, "scale", [](double s, std::vector<float>* out) {
              const auto f = static_cast<float>(1.0 + 0.5 * s);
              out->insert(out->end(), {f, f, f});
            }}});
  return b.glb();
}

std::filesystem::path write_skinned_bar_glb(const std::filesystem::path& path, bool second_mesh_node) {
  const std::vector<unsigned char> bytes = skinned_bar_glb(second_mesh_node);
  write_bytes(path, bytes.data(), bytes.size());
  return path;
}

}  // namespace shellik::testing

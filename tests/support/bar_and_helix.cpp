#include "bar_and_helix.h"

#include <nlohmann/json.hpp>

#include "glb_writer.h"
#include "shellik/content/shapes.h"

namespace shellik::testing {

BarAndHelix bar_and_helix_glb(bool second_mesh, bool shared_mesh) {
  constexpr std::size_t kTargets = 3;
  BarAndHelix out;
  out.bar = content::make_bar_pose_set();
  out.bar.examples.resize(kTargets);
  out.bar.names.resize(kTargets);
  out.helix = content::make_helix_pose_set();
  for (std::vector<Vec3>* pose : {&out.helix.rest, &out.helix.examples[0], &out.helix.examples[1], &out.helix.examples[2]})
    for (Vec3& p : *pose) p += Vec3(3.0, 0.0, 0.0);

  GlbWriter w("shellik tests (bar_and_helix.cpp)");
  const auto primitive = [&w](const PoseSet& part) {
    nlohmann::json targets = nlohmann::json::array();
    for (std::size_t t = 0; t < kTargets; ++t) {
      std::vector<Vec3> delta(part.rest.size());
      for (std::size_t v = 0; v < delta.size(); ++v) delta[v] = part.examples[t][v] - part.rest[v];
      targets.push_back({{"POSITION", w.points(delta, true)}});
    }
    return nlohmann::json{{"attributes", {{"POSITION", w.points(part.rest, true)}}},
                          {"indices", w.triangles(part.triangles)},
                          {"targets", targets}};
  };
  const nlohmann::json names = {"first", "second", "third"};
  w.doc["meshes"] = nlohmann::json::array();
  w.doc["meshes"].push_back({{"name", "BarAndHelix"},
                             {"primitives", nlohmann::json::array({primitive(out.bar), primitive(out.helix)})},
                             {"extras", {{"targetNames", names}}}});
  w.doc["nodes"] = nlohmann::json::array();
  w.doc["nodes"].push_back({{"mesh", 0}, {"name", "BarAndHelixNode"}});
  nlohmann::json scene_nodes = nlohmann::json::array({0});
  if (second_mesh) {
    // Its own targets (other names): not merged with mesh 0 by default.
    w.doc["meshes"].push_back({{"name", "HelixOnly"},
                               {"primitives", nlohmann::json::array({primitive(out.helix)})},
                               {"extras", {{"targetNames", {"helix_first", "helix_second", "helix_third"}}}}});
    w.doc["nodes"].push_back({{"mesh", 1}, {"name", "HelixOnlyNode"}});
    scene_nodes.push_back(static_cast<int>(w.doc["nodes"].size()) - 1);
  }
  if (shared_mesh) {
    // The bar again as mesh "Cap", driven by the same three targets, shown
    // 5 along +z while mesh 0's node stands at +1 along x.
    w.doc["nodes"][0]["translation"] = {1.0, 0.0, 0.0};
    w.doc["meshes"].push_back({{"name", "Cap"},
                               {"primitives", nlohmann::json::array({primitive(out.bar)})},
                               {"extras", {{"targetNames", names}}}});
    for (const double z : {5.0, -5.0}) {  // shown twice: two instances
      w.doc["nodes"].push_back({{"mesh", static_cast<int>(w.doc["meshes"].size()) - 1},
                                {"name", z > 0 ? "CapNode" : "CapNode2"},
                                {"translation", {0.0, 0.0, z}}});
      scene_nodes.push_back(static_cast<int>(w.doc["nodes"].size()) - 1);
    }
    out.cap_shift = Vec3(-1.0, 0.0, 5.0);
    out.cap_shift2 = Vec3(-1.0, 0.0, -5.0);
  }
  w.doc["scenes"] = nlohmann::json::array();
  w.doc["scenes"].push_back({{"nodes", scene_nodes}});
  w.doc["scene"] = 0;
  out.glb = w.glb();
  return out;
}

}  // namespace shellik::testing

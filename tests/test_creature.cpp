// The project's own creature (content/creature.h): a valid shell in every
// pose, feet on the ground, a bit-exact glb round trip, a sane gallop track,
// and the baked creature following that gallop through the runtime. Also the
// assets the build bakes into SHELLIK_CONTENT_DIR, when they are there.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "shellik/asset.h"
#include "shellik/baker/asset_writer.h"
#include "shellik/baker/bake.h"
#include "shellik/baker/export_gltf.h"
#include "shellik/baker/import.h"
#include "shellik/content/creature.h"
#include "shellik/content/mesh_checks.h"
#include "shellik/content/track.h"
#include "shellik/frame_job.h"
#include "shellik/instance.h"
#include "shellik/shell_model.h"
#include "shellik/topology.h"

namespace shellik {
namespace {

const content::Creature& creature() {
  static const content::Creature c = [] {
    const auto t = std::chrono::steady_clock::now();
    content::Creature made = content::make_creature();
    std::printf("[ creature ] %zu vertices, %zu triangles, %zu examples, generated in %.0f ms\n", made.poses.rest.size(),
                made.poses.triangles.size(), made.poses.examples.size(),
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count());
    return made;
  }();
  return c;
}

double signed_volume(std::span<const Vec3> p, std::span<const Triangle> triangles) {
  double v = 0;
  for (const Triangle& t : triangles)
    v += p[static_cast<std::size_t>(t[0])].dot(p[static_cast<std::size_t>(t[1])].cross(p[static_cast<std::size_t>(t[2])]));
  return v / 6.0;
}

TEST(Creature, EveryPoseIsAValidClosedShell) {
  const content::Creature& c = creature();
  ASSERT_GE(c.poses.rest.size(), 3000u);
  ASSERT_LE(c.poses.rest.size(), 6000u);
  ASSERT_EQ(c.poses.examples.size(), 6u);
  ASSERT_EQ(c.poses.names.size(), 6u);
  EXPECT_EQ(c.poses.names[0], "gallop_extend");
  EXPECT_EQ(c.poses.names[3], "tail_curled");
  MeshTopology topology;
  const Status t = MeshTopology::build(static_cast<std::int32_t>(c.poses.rest.size()), c.poses.triangles, &topology);
  ASSERT_TRUE(t.ok()) << t.message();
  EXPECT_EQ(topology.boundary_edge_count(), 0);
  // Closed and genus 0: V - E + F = 2.
  EXPECT_EQ(static_cast<std::int64_t>(c.poses.rest.size()) - static_cast<std::int64_t>(topology.edges().size()) +
                static_cast<std::int64_t>(c.poses.triangles.size()),
            2);
  ShellModel model;
  const Status s = ShellModel::build(c.poses, &model);
  ASSERT_TRUE(s.ok()) << s.message();
  for (std::size_t e = 0; e <= c.poses.examples.size(); ++e) {
    const std::vector<Vec3>& pose = e == 0 ? c.poses.rest : c.poses.examples[e - 1];
    const std::string name = e == 0 ? "rest" : c.poses.names[e - 1];
    PoseSet alone;
    alone.rest = pose;
    alone.triangles = c.poses.triangles;
    ShellModel m;
    const Status b = ShellModel::build(alone, &m);
    EXPECT_TRUE(b.ok()) << name << ": " << b.message();
    EXPECT_GT(signed_volume(pose, c.poses.triangles), 0.0) << name << " faces inwards";
    EXPECT_EQ(content::count_self_intersections(pose, c.poses.triangles), 0) << name;
    const double area = content::min_relative_triangle_area(pose, c.poses.triangles);
    EXPECT_GT(area, 0.05) << name << ": a nearly degenerate triangle";
    // The examples differ from the rest pose (each moves something).
    if (e > 0) {
      double moved = 0;
      for (std::size_t v = 0; v < pose.size(); ++v) moved = std::max(moved, (pose[v] - c.poses.rest[v]).norm());
      EXPECT_GT(moved, 0.05 * c.body_length) << name;
    }
  }
}

TEST(Creature, IsDeterministic) {
  const content::Creature again = content::make_creature();
  EXPECT_EQ(again.poses.rest, creature().poses.rest);
  EXPECT_EQ(again.poses.triangles, creature().poses.triangles);
  EXPECT_EQ(again.poses.examples, creature().poses.examples);
  EXPECT_EQ(again.feet, creature().feet);
  EXPECT_EQ(again.torso, creature().torso);
}

TEST(Creature, FeetAreTheLowestPointsOnTheGround) {
  const content::Creature& c = creature();
  EXPECT_GT(c.body_length, 2.5);
  EXPECT_LT(c.body_length, 4.0);
  double lowest = 1e300;
  for (const Vec3& p : c.poses.rest) lowest = std::min(lowest, p.y());
  EXPECT_EQ(lowest, 0.0);
  for (std::size_t f = 0; f < 4; ++f) {
    ASSERT_GE(c.feet[f], 0);
    const Vec3& p = c.poses.rest[static_cast<std::size_t>(c.feet[f])];
    EXPECT_EQ(p.y(), 0.0) << content::kFootHandleNames[f];
    EXPECT_EQ(p.z() > 0, f < 2) << content::kFootHandleNames[f] << " is not at its end of the body";
    EXPECT_EQ(p.x() > 0, f % 2 == 0) << content::kFootHandleNames[f] << " is not on its side (left = +x)";
  }
  // The torso patch sits on the back, high above the feet, and is small
  // enough for the coarsest level to keep.
  ASSERT_GE(c.torso.size(), 10u);
  EXPECT_LE(c.torso.size(), 60u);
  for (std::int32_t v : c.torso) EXPECT_GT(c.poses.rest[static_cast<std::size_t>(v)].y(), 0.35 * c.body_length);
}

TEST(Creature, GlbRoundTripsThroughTheImporterBitExactly) {
  const PoseSet& poses = creature().poses;
  const std::string path = (std::filesystem::temp_directory_path() / "shellik_test_creature.glb").string();
  ASSERT_TRUE(baker::export_pose_set_glb(poses, path).ok());
  PoseSet back;
  const Status s = baker::import_pose_set_gltf(path, &back);
  ASSERT_TRUE(s.ok()) << s.message();
  const PoseSet want = baker::quantize_pose_set_for_gltf(poses);
  EXPECT_EQ(back.rest, want.rest);
  EXPECT_EQ(back.triangles, want.triangles);
  EXPECT_EQ(back.examples, want.examples);
  EXPECT_EQ(back.names, poses.names);
  // Quantising is a projection: the imported set exports to the same bytes.
  std::vector<std::byte> first, second;
  ASSERT_TRUE(baker::export_pose_set_glb(poses, &first).ok());
  ASSERT_TRUE(baker::export_pose_set_glb(back, &second).ok());
  EXPECT_EQ(first, second);
  EXPECT_EQ(baker::quantize_pose_set_for_gltf(back).examples, back.examples);
  std::filesystem::remove(path);

  PoseSet broken = poses;
  broken.examples[1].pop_back();
  EXPECT_FALSE(baker::export_pose_set_glb(broken, &first).ok());
  broken = poses;
  broken.rest[3].x() = std::nan("");
  EXPECT_FALSE(baker::export_pose_set_glb(broken, &first).ok());
}

// The track file as the demo reads it: checks the format and returns the
// point keys per handle name.
std::map<std::string, std::vector<content::TrackKey>> parse_track(const std::string& text, bool* ok) {
  std::map<std::string, std::vector<content::TrackKey>> out;
  *ok = false;
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return out;
  EXPECT_EQ(j.value("loop", false), true);
  const std::string interpolation = j.value("interpolation", "");
  EXPECT_TRUE(interpolation == "linear" || interpolation == "catmull_rom") << interpolation;
  if (!j.contains("handles") || !j["handles"].is_object()) return out;
  for (auto it = j["handles"].begin(); it != j["handles"].end(); ++it) {
    std::vector<content::TrackKey>& keys = out[it.key()];
    for (const nlohmann::json& k : it.value()) {
      content::TrackKey key;
      key.t = k.at("t").get<double>();
      if (k.contains("m")) {
        key.has_transform = true;
        EXPECT_EQ(k["m"].size(), 16u);
        for (int r = 0; r < 4; ++r)
          for (int c = 0; c < 4; ++c) key.m(r, c) = k["m"][static_cast<std::size_t>(4 * r + c)].get<double>();
      } else {
        EXPECT_EQ(k.at("p").size(), 3u);
        for (int c = 0; c < 3; ++c) key.p[c] = k["p"][static_cast<std::size_t>(c)].get<double>();
      }
      keys.push_back(key);
    }
    EXPECT_GE(keys.size(), 2u) << it.key();
    for (std::size_t k = 1; k < keys.size(); ++k) EXPECT_GT(keys[k].t, keys[k - 1].t) << it.key() << " key " << k;
    // A loop closes: the last key repeats the first.
    if (!keys.empty()) {
      EXPECT_EQ(keys.front().p, keys.back().p) << it.key();
      EXPECT_EQ(keys.front().m, keys.back().m) << it.key();
    }
  }
  *ok = true;
  return out;
}

TEST(Creature, GallopTrackHasFourFeetWithinTheExamplesReach) {
  const content::Creature& c = creature();
  const content::Track track = content::make_gallop_track(c);
  bool ok = false;
  const auto parsed = parse_track(content::track_to_json(track), &ok);
  ASSERT_TRUE(ok);
  ASSERT_EQ(parsed.size(), 4u);
  for (std::size_t f = 0; f < 4; ++f) {
    const std::string name = content::kFootHandleNames[f];
    ASSERT_EQ(parsed.count(name), 1u) << name;
    const auto& keys = parsed.at(name);
    EXPECT_NEAR(keys.back().t - keys.front().t, 1.0, 1e-12);  // a ~1 s cycle
    // The parsed keys are the generated ones, exactly (shortest round-trip numbers).
    for (std::size_t k = 0; k < keys.size(); ++k) EXPECT_EQ(keys[k].p, track.handles[f].keys[k].p);
    // Reach: the examples move this foot at least as far as the track does.
    const Vec3 rest = c.poses.rest[static_cast<std::size_t>(c.feet[f])];
    double reach = 0, travel = 0, lift = 0, on_ground = 0;
    for (const auto& example : c.poses.examples)
      reach = std::max(reach, (example[static_cast<std::size_t>(c.feet[f])] - rest).norm());
    for (int s = 0; s < 200; ++s) {
      const Vec3 p = content::evaluate_point_track(keys, true, content::TrackInterpolation::kCatmullRom, s / 200.0);
      travel = std::max(travel, (p - rest).norm());
      lift = std::max(lift, p.y());
      EXPECT_GT(p.y(), -1e-3 * c.body_length) << name << " goes under the ground";
      on_ground += p.y() < 0.02 * c.body_length ? 1 : 0;
    }
    EXPECT_LT(travel, reach) << name;
    EXPECT_GT(lift, 0.04 * c.body_length) << name << " never lifts";
    EXPECT_GT(on_ground, 30) << name << " never touches the ground";
  }
  // Rotary gallop: the feet do not move in pairs.
  const Vec3 a = content::evaluate_point_track(parsed.at("foot_fl"), true, content::TrackInterpolation::kCatmullRom, 0.3);
  const Vec3 b = content::evaluate_point_track(parsed.at("foot_fr"), true, content::TrackInterpolation::kCatmullRom, 0.3);
  EXPECT_GT(std::abs(a.z() - b.z()), 0.01);
}

TEST(Creature, EvaluatePointTrackInterpolatesTheKeys) {
  std::vector<content::TrackKey> keys(4);
  for (int k = 0; k < 4; ++k) keys[static_cast<std::size_t>(k)].t = k;
  keys[1].p = Vec3(1, 0, 0);
  keys[2].p = Vec3(1, 1, 0);  // keys[3] = keys[0] = origin: a closed loop
  for (auto mode : {content::TrackInterpolation::kLinear, content::TrackInterpolation::kCatmullRom}) {
    for (int k = 0; k < 4; ++k)
      EXPECT_LT((content::evaluate_point_track(keys, true, mode, k) - keys[static_cast<std::size_t>(k)].p).norm(), 1e-12);
    EXPECT_LT((content::evaluate_point_track(keys, true, mode, 4.5) - content::evaluate_point_track(keys, true, mode, 1.5))
                  .norm(),
              1e-12);
  }
  EXPECT_LT((content::evaluate_point_track(keys, true, content::TrackInterpolation::kLinear, 0.5) - Vec3(0.5, 0, 0)).norm(),
            1e-12);
  // Catmull–Rom at mid-segment: (p1 + p2) / 2 + (m1 - m2) / 8 with the
  // finite-difference tangents m1 = (p2 - p0) / 2, m2 = (p3 - p1) / 2.
  const Vec3 m1 = (keys[2].p - keys[0].p) / 2, m2 = (keys[3].p - keys[1].p) / 2;
  const Vec3 want = 0.5 * (keys[1].p + keys[2].p) + (m1 - m2) / 8;
  EXPECT_LT((content::evaluate_point_track(keys, true, content::TrackInterpolation::kCatmullRom, 1.5) - want).norm(), 1e-12);
}

baker::BakeDescription creature_description(const content::Creature& c) {
  baker::BakeDescription d;
  d.levels = {500, 150};
  for (std::size_t f = 0; f < 4; ++f) {
    baker::HandleSpec h;
    h.name = content::kFootHandleNames[f];
    h.vertices = {c.feet[f]};
    d.handles.push_back(h);
  }
  baker::HandleSpec torso;
  torso.name = "torso";
  torso.vertices = c.torso;
  torso.frozen = true;
  d.handles.push_back(torso);
  return d;
}

TEST(Creature, BakedCreatureGallopsWithItsFeetOnTheTargets) {
  const content::Creature& c = creature();
  std::vector<std::byte> bytes;
  baker::BakeReport report;
  auto t = std::chrono::steady_clock::now();
  const Status s = baker::bake(c.poses, {}, creature_description(c), &bytes, &report);
  ASSERT_TRUE(s.ok()) << s.message();
  const double bake_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
  Asset asset;
  const Status o = Asset::open(bytes, &asset);
  ASSERT_TRUE(o.ok()) << o.message();
  ASSERT_EQ(asset.level_count(), 2u);
  EXPECT_EQ(asset.example_count(), 6u);

  InstanceConfig config;
  config.level = 0;
  config.solve_alpha = true;
  std::unique_ptr<Instance> instance;
  ASSERT_TRUE(Instance::create(asset, config, &instance).ok());
  const content::Track track = content::make_gallop_track(c);
  std::array<std::int32_t, 4> handle{};
  for (std::size_t f = 0; f < 4; ++f) {
    handle[f] = asset.find_handle(content::kFootHandleNames[f]);
    ASSERT_GE(handle[f], 0);
  }
  const std::int32_t torso = asset.find_handle("torso");
  ASSERT_GE(torso, 0);
  EXPECT_EQ(asset.handle_kind(static_cast<std::uint32_t>(torso)), asset::HandleKind::kFrozen);

  std::vector<Float3> positions(asset.render_vertex_count()), normals(asset.render_vertex_count());
  const int frames = 60;  // one 1 s cycle at 60 frames per second, and back to its start
  double worst = 0, worst_torso = 0;
  t = std::chrono::steady_clock::now();
  for (int frame = 0; frame <= frames; ++frame) {
    const double time = static_cast<double>(frame) / frames;
    std::array<HandleTarget, 4> targets;
    for (std::size_t f = 0; f < 4; ++f) {
      targets[f].handle = handle[f];
      targets[f].kind = HandleTarget::Kind::kPoint;
      targets[f].point = content::evaluate_point_track(track.handles[f].keys, true, track.interpolation, time);
    }
    FrameJob job;
    job.instance = instance.get();
    job.targets = targets;
    job.settings.max_iterations = 10;
    job.positions = positions;
    job.normals = normals;
    ASSERT_TRUE(job.run().ok()) << "frame " << frame << ": " << job.result.status.message();
    for (const Float3& p : positions) ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
    for (std::size_t f = 0; f < 4; ++f) {
      const Float3& p = positions[static_cast<std::size_t>(c.feet[f])];
      const double error = (Vec3(p.x, p.y, p.z) - targets[f].point).norm();
      worst = std::max(worst, error);
      EXPECT_LT(error, 1e-3 * c.body_length) << content::kFootHandleNames[f] << " frame " << frame;
    }
    for (std::int32_t v : c.torso) {
      const Float3& p = positions[static_cast<std::size_t>(v)];
      worst_torso = std::max(worst_torso, (Vec3(p.x, p.y, p.z) - c.poses.rest[static_cast<std::size_t>(v)]).norm());
    }
  }
  const double play_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
  EXPECT_LT(worst_torso, 1e-3 * c.body_length);
  std::printf("[ gallop ] bake %.0f ms (levels %d, %d); %d frames, %.1f ms per frame; worst foot error %.2e, "
              "torso drift %.2e (body length %.3f); alpha at the end:",
              bake_ms, report.levels[0].vertices, report.levels[1].vertices, frames + 1, play_ms / (frames + 1), worst,
              worst_torso, c.body_length);
  for (double a : instance->alpha()) std::printf(" %.3f", a);
  std::printf("\n");
}

#ifdef SHELLIK_CONTENT_DIR
std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// What the build's pipeline made (content/CMakeLists.txt): each asset opens,
// has the handles its track drives, and plays its track.
TEST(BuiltContent, EveryAssetOpensAndPlaysItsTrack) {
  const std::filesystem::path dir(SHELLIK_CONTENT_DIR);
  for (const char* name : {"creature", "bar", "helix"}) {
    const auto shk = dir / (std::string(name) + ".shk");
    const auto track_file = dir / (std::string(name) + ".track.json");
    if (!std::filesystem::exists(shk) || !std::filesystem::exists(track_file))
      GTEST_SKIP() << shk << " not built yet (the shellik_content_assets target makes it)";
    const std::string text = read_text(shk);
    std::vector<std::byte> bytes(text.size());
    std::memcpy(bytes.data(), text.data(), text.size());
    Asset asset;
    const Status o = Asset::open(bytes, &asset);
    ASSERT_TRUE(o.ok()) << name << ": " << o.message();
    bool ok = false;
    const auto track = parse_track(read_text(track_file), &ok);
    ASSERT_TRUE(ok) << name;
    std::unique_ptr<Instance> instance;
    ASSERT_TRUE(Instance::create(asset, {}, &instance).ok());
    std::vector<Float3> positions(asset.render_vertex_count()), normals(asset.render_vertex_count());
    // Play the keys themselves, one per frame.
    std::size_t key_count = 0;
    for (const auto& [handle, keys] : track) {
      ASSERT_GE(asset.find_handle(handle), 0) << name << ": the track drives an unknown handle " << handle;
      key_count = std::max(key_count, keys.size());
    }
    double worst = 0;
    for (std::size_t k = 0; k < key_count; ++k) {
      std::vector<HandleTarget> targets;
      for (const auto& [handle, keys] : track) {
        const content::TrackKey& key = keys[std::min(k, keys.size() - 1)];
        HandleTarget target;
        target.handle = asset.find_handle(handle);
        target.kind = key.has_transform ? HandleTarget::Kind::kTransform : HandleTarget::Kind::kPoint;
        target.point = key.p;
        target.transform = key.m.topRows<3>();
        targets.push_back(target);
      }
      FrameJob job;
      job.instance = instance.get();
      job.targets = targets;
      job.settings.max_iterations = 10;
      job.positions = positions;
      job.normals = normals;
      ASSERT_TRUE(job.run().ok()) << name << " key " << k << ": " << job.result.status.message();
      for (const Float3& p : positions) ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
      worst = std::max(worst, job.result.max_handle_error);
    }
    EXPECT_LT(worst, 1e-3 * asset.bbox_diagonal()) << name;
    std::printf("[ built ] %s: %u render vertices, %u examples, %u handles, %zu keys played, worst handle error %.2e\n",
                name, asset.render_vertex_count(), asset.example_count(), asset.handle_count(), key_count, worst);
  }
}
#endif

}  // namespace
}  // namespace shellik

// Painted inertia (issue 25 item 2): a vertex attribute in [0, 1] that the
// baker stores on every level (kLevelInertia), Asset::open checks, and the
// dynamic mode weighs each vertex's mass by. 0 is the quasi-static body, 1
// fully dynamic.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <span>
#include <limits>
#include <string>
#include <vector>

#include "asset_patch.h"
#include "baked_bar.h"
#include "shellik/asset.h"
#include "shellik/asset_schema.h"
#include "shellik/baker/bake.h"
#include "shellik/content/shapes.h"
#include "shellik/instance.h"
#include "shellik/solver.h"
#include "test_files.h"
#include "test_meshes.h"

namespace shellik {
namespace {

// The bar's paint: 0 up to z = 2, rising to 1 at the top (z = 4).
float paint_at(const Vec3& p) { return static_cast<float>(std::clamp((p.z() - 2.0) / 2.0, 0.0, 1.0)); }

std::vector<std::byte> painted_bar(const std::vector<float>& paint, Status* status) {
  const PoseSet bar = content::make_bar_pose_set();
  baker::BakeDescription d = testing::bar_description(bar, /*frozen_bottom=*/true);
  d.levels = {300, 120};
  d.inertia_attribute = "_INERTIA";
  baker::BakeExtras extras;
  extras.vertex_attributes.emplace_back("_INERTIA", paint);
  std::vector<std::byte> bytes;
  *status = baker::bake(bar, extras, d, &bytes);
  return bytes;
}

std::vector<float> bar_paint() {
  const PoseSet bar = content::make_bar_pose_set();
  std::vector<float> paint;
  for (const Vec3& p : bar.rest) paint.push_back(paint_at(p));
  return paint;
}

TEST(PaintedInertia, EveryLevelCarriesThePaintOfItsShellVertices) {
  Status s;
  const auto bytes = painted_bar(bar_paint(), &s);
  ASSERT_TRUE(s.ok()) << s.message();
  Asset asset;
  ASSERT_TRUE(Asset::open(bytes, &asset).ok());
  ASSERT_EQ(asset.level_count(), 2u);
  for (std::uint32_t l = 0; l < asset.level_count(); ++l) {
    const AssetLevel& level = asset.level(l);
    ASSERT_EQ(level.inertia.size(), static_cast<std::size_t>(level.model.vertex_count())) << "level " << l;
    int zero = 0, one = 0;
    for (std::int32_t c = 0; c < level.model.vertex_count(); ++c) {
      const Vec3& p = level.model.rest_positions()[static_cast<std::size_t>(c)];
      EXPECT_NEAR(level.inertia[static_cast<std::size_t>(c)], paint_at(p), 1e-6) << "level " << l << " vertex " << c;
      zero += level.inertia[static_cast<std::size_t>(c)] == 0.0f ? 1 : 0;
      one += level.inertia[static_cast<std::size_t>(c)] == 1.0f ? 1 : 0;
    }
    EXPECT_GT(zero, 0);
    EXPECT_GT(one, 0);
  }
  // Without the attribute no section is written, and every vertex is 1.
  const PoseSet bar = content::make_bar_pose_set();
  std::vector<std::byte> plain;
  ASSERT_TRUE(baker::bake(bar, {}, testing::bar_description(bar, true), &plain).ok());
  Asset unpainted;
  ASSERT_TRUE(Asset::open(plain, &unpainted).ok());
  EXPECT_TRUE(unpainted.level(0).inertia.empty());
}

TEST(PaintedInertia, TheBakerRefusesAPaintOutsideZeroToOne) {
  for (const float bad : {-0.1f, 1.5f, std::numeric_limits<float>::quiet_NaN()}) {
    std::vector<float> paint = bar_paint();
    paint[17] = bad;
    Status s;
    const auto bytes = painted_bar(paint, &s);
    EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument) << bad;
    EXPECT_NE(std::string(s.message()).find("inertia '_INERTIA' of vertex 17"), std::string::npos) << s.message();
    EXPECT_TRUE(bytes.empty());
  }
  const PoseSet bar = content::make_bar_pose_set();
  baker::BakeDescription d = testing::bar_description(bar, true);
  d.inertia_attribute = "_MISSING";
  std::vector<std::byte> bytes;
  const Status s = baker::bake(bar, {}, d, &bytes);
  EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument);
  EXPECT_NE(std::string(s.message()).find("_MISSING"), std::string::npos) << s.message();
  // The description file's key.
  baker::BakeDescription parsed;
  ASSERT_TRUE(baker::parse_bake_description(R"({"inertia_attribute": "_EARS"})", "bake.json", &parsed).ok());
  EXPECT_EQ(parsed.inertia_attribute, "_EARS");
  EXPECT_FALSE(baker::parse_bake_description(R"({"inertia_attribute": 3})", "bake.json", &parsed).ok());
}

TEST(PaintedInertia, ACorruptSectionIsRefusedWithItsLevelAndVertex) {
  Status s;
  const auto bytes = painted_bar(bar_paint(), &s);
  ASSERT_TRUE(s.ok()) << s.message();
  for (const float bad : {2.0f, -1.0f, std::numeric_limits<float>::infinity()}) {
    const auto broken = testing::patched_section(bytes, asset::level_section(1, asset::kLevelInertia), 4 * 9, bad);
    Asset asset;
    const Status o = Asset::open(broken, &asset);
    EXPECT_EQ(o.code(), ErrorCode::kCorruptAsset) << bad;
    EXPECT_NE(std::string(o.message()).find("level 1 inertia of vertex 9"), std::string::npos) << o.message();
  }
}

TEST(PaintedInertia, AVertexPaintedZeroIsQuasiStaticInTheDynamicMode) {
  // A solver whose paint is 0 everywhere solves, in the dynamic mode, bit for
  // bit as the quasi-static one: the mass term weighs nothing.
  const PoseSet bar = content::make_bar();
  ShellModel model;
  ASSERT_TRUE(ShellModel::build(bar, &model).ok());
  std::vector<std::int32_t> clamp;
  for (std::int32_t v = 0; v < 12; ++v) clamp.push_back(v);
  const std::vector<float> none(bar.rest.size(), 0.0f);
  SolverConfig quiet, painted;
  quiet.hard_handles = clamp;
  painted.hard_handles = clamp;
  painted.inertia = none;
  std::unique_ptr<Solver> a, b;
  ASSERT_TRUE(Solver::create(model, quiet, &a).ok());
  ASSERT_TRUE(Solver::create(model, painted, &b).ok());
  SolveSettings still = frame_settings(2), dynamic = frame_settings(2);
  dynamic.dynamics.mass = 1.0;
  for (int f = 0; f < 20; ++f) {
    std::vector<Vec3> targets;
    for (std::int32_t v : clamp) targets.push_back(bar.rest[static_cast<std::size_t>(v)] + Vec3(0.05 * f, 0.0, 0.0));
    SolveInput in;
    in.handle_targets = targets;
    ASSERT_TRUE(a->solve(in, still).status.ok());
    ASSERT_TRUE(b->solve(in, dynamic).status.ok());
    ASSERT_EQ(0, std::memcmp(a->positions().data(), b->positions().data(), a->positions().size() * sizeof(Vec3)))
        << "frame " << f;
  }
  // The paint's checks.
  std::vector<float> wrong(bar.rest.size(), 0.5f);
  wrong[3] = 1.5f;
  painted.inertia = wrong;
  std::unique_ptr<Solver> c;
  Status s = Solver::create(model, painted, &c);
  EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument);
  EXPECT_NE(std::string(s.message()).find("inertia of vertex 3"), std::string::npos) << s.message();
  wrong.pop_back();
  wrong[3] = 0.5f;
  painted.inertia = wrong;
  s = Solver::create(model, painted, &c);
  EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument);
}

// The coarse positions of the bar's level-1 Instance after `frames` frames of
// its top handle swaying sideways, in the given settings.
std::vector<Vec3> swayed(const Asset& asset, const SolveSettings& settings, int frames) {
  InstanceConfig config;
  config.level = 1;
  std::unique_ptr<Instance> instance;
  EXPECT_TRUE(Instance::create(asset, config, &instance).ok());
  const std::int32_t top = asset.find_handle("top");
  EXPECT_GE(top, 0);
  for (int f = 0; f < frames; ++f) {
    HandleTarget t;
    t.handle = top;
    t.point = Vec3(0.4 * std::sin(0.25 * f), 0.0, 4.0);
    EXPECT_TRUE(instance->set_targets(std::span<const HandleTarget>(&t, 1)).ok());
    const SolveResult r = instance->solve(settings);
    EXPECT_TRUE(r.status.ok()) << r.status.message();
  }
  return {instance->coarse_positions().begin(), instance->coarse_positions().end()};
}

TEST(PaintedInertia, AnInstanceWeighsItsMassByThePaint) {
  // Painted 0 everywhere, the dynamic mode is the quasi-static solve, bit for
  // bit; painted as the ramp, the swaying top drags the painted part behind.
  Status s;
  const auto zero_bytes = painted_bar(std::vector<float>(bar_paint().size(), 0.0f), &s);
  ASSERT_TRUE(s.ok()) << s.message();
  const auto ramp_bytes = painted_bar(bar_paint(), &s);
  ASSERT_TRUE(s.ok()) << s.message();
  Asset zero, ramp;
  ASSERT_TRUE(Asset::open(zero_bytes, &zero).ok());
  ASSERT_TRUE(Asset::open(ramp_bytes, &ramp).ok());
  SolveSettings still = frame_settings(3), dynamic = frame_settings(3);
  dynamic.dynamics.mass = 1.0;
  dynamic.dynamics.time_step = 1.0 / 30.0;
  const auto a = swayed(zero, still, 30), b = swayed(zero, dynamic, 30);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)));
  const auto c = swayed(ramp, still, 30), d = swayed(ramp, dynamic, 30);
  double moved = 0.0;
  for (std::size_t v = 0; v < c.size(); ++v) moved = std::max(moved, (c[v] - d[v]).norm());
  EXPECT_GT(moved / ramp.bbox_diagonal(), 1e-3) << "the painted part did not lag";
}

#ifdef SHELLIK_CONTENT_DIR
// The project's creature comes painted (content/src/creature.cpp: its tail's
// skin weight as "_INERTIA"), and the build's bake stores it on both levels.
TEST(PaintedInertia, TheBuildsCreatureHasItsTailPainted) {
  testing::BuiltAsset built;
  std::string why;
  if (!testing::open_built_asset("creature.shk", &built, &why)) GTEST_SKIP() << why;
  const Asset& asset = built.asset;
  for (std::uint32_t l = 0; l < asset.level_count(); ++l) {
    const AssetLevel& level = asset.level(l);
    ASSERT_EQ(level.inertia.size(), static_cast<std::size_t>(level.model.vertex_count())) << "level " << l;
    // The tail is the rear end (−z); the feet and the torso carry none.
    std::int32_t rearmost = 0;
    for (std::int32_t v = 0; v < level.model.vertex_count(); ++v)
      if (level.model.rest_positions()[static_cast<std::size_t>(v)].z() <
          level.model.rest_positions()[static_cast<std::size_t>(rearmost)].z())
        rearmost = v;
    EXPECT_GT(level.inertia[static_cast<std::size_t>(rearmost)], 0.9f) << "level " << l << ": the tail tip";
    for (std::uint32_t h = 0; h < asset.handle_count(); ++h)
      for (std::size_t k = 0; k < asset.handle_shell_vertices(h).size(); ++k)
        EXPECT_EQ(level.inertia[level.handle_vertices[asset.handle_first_vertex(h) + k]], 0.0f)
            << "level " << l << ", handle " << asset.handle_name(h);
  }
}
#endif

}  // namespace
}  // namespace shellik

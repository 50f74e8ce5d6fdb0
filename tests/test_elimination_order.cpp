// The solver's elimination order, baked into the asset (asset_schema.h,
// kLevelEliminationOrder): every level carries one, an asset without it (baked
// before it existed) still opens and poses the same, a corrupt one is refused,
// and a SolverConfig order that is not a permutation is refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "asset_patch.h"
#include "baked_bar.h"
#include "shellik/asset.h"
#include "shellik/asset_container.h"
#include "shellik/asset_schema.h"
#include "shellik/baker/asset_writer.h"
#include "shellik/baker/bake.h"
#include "shellik/content/shapes.h"
#include "shellik/frame_job.h"
#include "shellik/instance.h"
#include "shellik/solver.h"

namespace shellik {
namespace {

std::vector<std::byte> two_level_bar_asset() {
  const PoseSet bar = content::make_bar_pose_set();
  baker::BakeDescription d = testing::bar_description(bar, /*frozen_bottom=*/true);
  d.levels = {300, 120};
  std::vector<std::byte> bytes;
  const Status s = baker::bake(bar, {}, d, &bytes);
  EXPECT_TRUE(s.ok()) << s.message();
  return bytes;
}

bool is_elimination_order(std::uint32_t type) {
  return type >= 0x1000u && (type & 0xfffu) == asset::kLevelEliminationOrder;
}

// The same asset written again without its elimination orders: what the
// baker wrote before they existed.
std::vector<std::byte> without_elimination_orders(const std::vector<std::byte>& bytes) {
  asset::Container c;
  EXPECT_TRUE(asset::Container::open(bytes, &c).ok());
  baker::AssetWriter w;
  for (std::uint32_t i = 0; i < c.section_count(); ++i) {
    const asset::SectionInfo s = c.section_at(i);
    if (is_elimination_order(s.type)) continue;
    EXPECT_TRUE(w.add_section(s.type, s.element_size, s.bytes).ok());
  }
  std::vector<std::byte> out;
  EXPECT_TRUE(w.finish(&out).ok());
  return out;
}

// A few frames of the top ring moving; the render positions of the last.
std::vector<Float3> pose(const Asset& asset, std::uint32_t level) {
  InstanceConfig config;
  config.level = level;
  std::unique_ptr<Instance> instance;
  EXPECT_TRUE(Instance::create(asset, config, &instance).ok());
  std::vector<Float3> positions(asset.render_vertex_count()), normals(asset.render_vertex_count());
  HandleTarget target{0, HandleTarget::Kind::kPoint, Vec3(0, 0, 4)};
  FrameJob job;
  job.instance = instance.get();
  job.targets = std::span(&target, 1);
  job.positions = positions;
  job.normals = normals;
  for (int f = 0; f < 6; ++f) {
    target.point = Vec3(0.3 * f, 0.1 * f, 4 - 0.1 * f);
    const Status s = job.run();
    EXPECT_TRUE(s.ok()) << s.message();
  }
  return positions;
}

TEST(EliminationOrder, EveryBakedLevelCarriesAPermutation) {
  const auto bytes = two_level_bar_asset();
  Asset asset;
  ASSERT_TRUE(Asset::open(bytes, &asset).ok());
  ASSERT_EQ(asset.level_count(), 2u);
  for (std::uint32_t l = 0; l < asset.level_count(); ++l) {
    const AssetLevel& level = asset.level(l);
    ASSERT_EQ(level.elimination_order.size(), static_cast<std::size_t>(level.model.vertex_count())) << "level " << l;
    std::vector<int> seen(level.elimination_order.size(), 0);
    for (std::int32_t v : level.elimination_order) ++seen[static_cast<std::size_t>(v)];
    for (int count : seen) EXPECT_EQ(count, 1);
    // It is what the solver would choose for the level's model with every
    // handle vertex fixed, as Instance::create fixes them.
    const std::vector<std::int32_t> fixed(level.handle_vertices.begin(), level.handle_vertices.end());
    std::vector<std::int32_t> planned;
    ASSERT_TRUE(Solver::plan_elimination_order(level.model, fixed, &planned).ok());
    EXPECT_TRUE(std::equal(planned.begin(), planned.end(), level.elimination_order.begin())) << "level " << l;
  }
}

TEST(EliminationOrder, AnAssetWithoutItOpensAndPosesTheSame) {
  const auto bytes = two_level_bar_asset();
  const auto old_bytes = without_elimination_orders(bytes);
  ASSERT_LT(old_bytes.size(), bytes.size());
  Asset asset, old_asset;
  ASSERT_TRUE(Asset::open(bytes, &asset).ok());
  ASSERT_TRUE(Asset::open(old_bytes, &old_asset).ok());
  for (std::uint32_t l = 0; l < asset.level_count(); ++l) {
    EXPECT_TRUE(old_asset.level(l).elimination_order.empty());
    const auto a = pose(asset, l), b = pose(old_asset, l);
    double worst = 0;
    for (std::size_t v = 0; v < a.size(); ++v)
      worst = std::max({worst, double{std::fabs(a[v].x - b[v].x)}, double{std::fabs(a[v].y - b[v].y)},
                        double{std::fabs(a[v].z - b[v].z)}});
    // The baked order is the one create() would choose: the same factor,
    // bit for bit.
    EXPECT_EQ(worst, 0.0) << "level " << l;
  }
}

TEST(EliminationOrder, ACorruptOrderIsRefusedWithItsLevelAndEntry) {
  const auto bytes = two_level_bar_asset();
  auto patched = [&](std::uint32_t level, std::size_t entry, std::int32_t value) {
    return testing::patched_section(bytes, asset::level_section(level, asset::kLevelEliminationOrder), 4 * entry, value);
  };
  Asset asset;
  ASSERT_TRUE(Asset::open(bytes, &asset).ok());
  const std::int32_t first = asset.level(1).elimination_order[0];
  const std::int32_t n = asset.level(1).model.vertex_count();
  for (const std::int32_t bad : {-1, n, first}) {  // negative, out of range, a repeat
    Asset broken;
    const Status s = Asset::open(patched(1, 5, bad), &broken);
    EXPECT_EQ(s.code(), ErrorCode::kCorruptAsset) << bad;
    EXPECT_NE(std::string(s.message()).find("level 1 elimination order entry"), std::string::npos) << s.message();
  }
}

TEST(EliminationOrder, SolverCreateRefusesAnOrderThatIsNotAPermutation) {
  const PoseSet bar = content::make_bar_pose_set();
  ShellModel model;
  ASSERT_TRUE(ShellModel::build(bar, &model).ok());
  const std::int32_t handle = 0;
  std::vector<std::int32_t> order;
  ASSERT_TRUE(Solver::plan_elimination_order(model, std::span(&handle, 1), &order).ok());
  const std::int32_t bad_vertex = model.vertex_count();
  EXPECT_EQ(Solver::plan_elimination_order(model, std::span(&bad_vertex, 1), &order).code(),
            ErrorCode::kIndexOutOfRange);
  ASSERT_TRUE(Solver::plan_elimination_order(model, std::span(&handle, 1), &order).ok());
  EXPECT_EQ(order.back(), handle) << "fixed vertices come last";
  SolverConfig config;
  config.hard_handles = std::span(&handle, 1);
  config.solve_alpha = true;
  std::unique_ptr<Solver> solver;
  config.elimination_order = order;
  EXPECT_TRUE(Solver::create(model, config, &solver).ok());

  std::vector<std::int32_t> short_order(order.begin(), order.end() - 1);
  config.elimination_order = short_order;
  EXPECT_EQ(Solver::create(model, config, &solver).code(), ErrorCode::kInvalidArgument);
  std::vector<std::int32_t> repeat = order;
  repeat[3] = repeat[4];
  config.elimination_order = repeat;
  const Status s = Solver::create(model, config, &solver);
  EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument);
  EXPECT_NE(std::string(s.message()).find("not a permutation"), std::string::npos) << s.message();
}

}  // namespace
}  // namespace shellik

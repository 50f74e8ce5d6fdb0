// Regions at bake time (issue 31): every level gets a smooth, sparse
// partition of unity from how its vertices move across the examples, stored
// in an optional versioned section that Asset::open checks; one region is
// the asset of a bake without the option, bit for bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "asset_patch.h"
#include "baked_bar.h"
#include "shellik/asset.h"
#include "shellik/asset_schema.h"
#include "shellik/baker/bake.h"
#include "shellik/content/shapes.h"
#include "shellik/frame_job.h"
#include "shellik/instance.h"

namespace shellik {
namespace {

std::vector<std::byte> bake_bar(std::int32_t regions, const std::string& method = "motion", Status* status = nullptr) {
  const PoseSet bar = content::make_bar_pose_set();
  baker::BakeDescription d = testing::bar_description(bar, /*frozen_bottom=*/true);
  d.levels = {300, 120};
  d.regions = regions;
  d.region_method = method;
  std::vector<std::byte> bytes;
  const Status s = baker::bake(bar, {}, d, &bytes);
  if (status != nullptr) *status = s;
  EXPECT_TRUE(status != nullptr || s.ok()) << s.message();
  return bytes;
}

TEST(BakeRegions, OneRegionIsTheAssetWithoutTheOptionBitForBit) {
  const PoseSet bar = content::make_bar_pose_set();
  baker::BakeDescription d = testing::bar_description(bar, true);
  d.levels = {300, 120};
  std::vector<std::byte> plain;
  ASSERT_TRUE(baker::bake(bar, {}, d, &plain).ok());
  EXPECT_EQ(bake_bar(1), plain);
  Asset asset;
  ASSERT_TRUE(Asset::open(plain, &asset).ok());
  for (std::uint32_t l = 0; l < asset.level_count(); ++l) {
    EXPECT_EQ(asset.level(l).model.region_count(), 1);
    EXPECT_TRUE(asset.level(l).region_weights.empty());
  }
}

TEST(BakeRegions, EveryLevelGetsASmoothSparsePartitionOfUnityDeterministically) {
  for (const char* method : {"motion", "rest"}) {
    const std::vector<std::byte> bytes = bake_bar(6, method);
    EXPECT_EQ(bake_bar(6, method), bytes) << method << ": the same input gives the same bytes";
    Asset asset;
    const Status s = Asset::open(bytes, &asset);
    ASSERT_TRUE(s.ok()) << s.message();
    for (std::uint32_t l = 0; l < asset.level_count(); ++l) {
      const ShellModel& m = asset.level(l).model;
      ASSERT_GE(m.region_count(), 4) << method << " level " << l;
      ASSERT_LE(m.region_count(), 6);
      EXPECT_EQ(asset.level(l).region_weights.size(), static_cast<std::size_t>(m.vertex_count()));
      std::set<std::int32_t> used;
      std::int32_t blended = 0;
      for (std::int32_t v = 0; v < m.vertex_count(); ++v) {
        double sum = 0;
        const auto regions = m.vertex_regions(v);
        ASSERT_GE(regions.size(), 1u);
        ASSERT_LE(regions.size(), static_cast<std::size_t>(ShellModel::kMaxRegionsPerVertex));
        for (const RegionWeight& w : regions) {
          sum += w.weight;
          used.insert(w.region);
        }
        EXPECT_NEAR(sum, 1.0, 1e-12);
        blended += regions.size() > 1 ? 1 : 0;
      }
      EXPECT_EQ(used.size(), static_cast<std::size_t>(m.region_count()));
      // Smooth across borders: some vertices are shared, most belong to one region.
      EXPECT_GT(blended, 0);
      EXPECT_LT(blended, m.vertex_count());
      // Touching regions: a chain along the bar at least.
      EXPECT_GE(m.region_adjacency().size(), static_cast<std::size_t>(m.region_count() - 1));
      // A weight changes by less than 0.75 along any edge.
      for (const EdgeStencil& e : m.topology().edges())
        for (std::int32_t r = 0; r < m.region_count(); ++r) {
          auto weight = [&](std::int32_t v) {
            for (const RegionWeight& w : m.vertex_regions(v))
              if (w.region == r) return w.weight;
            return 0.0;
          };
          EXPECT_LT(std::abs(weight(e.p1) - weight(e.p2)), 0.75);
        }
    }
  }
}

TEST(BakeRegions, ARegionalAssetPlaysWithItsRegionsAndItsRenderMeshFollows) {
  const std::vector<std::byte> bytes = bake_bar(6);
  Asset asset;
  ASSERT_TRUE(Asset::open(bytes, &asset).ok());
  for (std::uint32_t level = 0; level < asset.level_count(); ++level) {
    std::unique_ptr<Instance> fast, reference;
    InstanceConfig config;
    config.level = level;
    ASSERT_TRUE(Instance::create(asset, config, &fast).ok());
    config.upsampler = CpuUpsampler::kReference;
    ASSERT_TRUE(Instance::create(asset, config, &reference).ok());
    EXPECT_EQ(fast->region_count(), asset.level(level).model.region_count());
    const std::int32_t top = asset.find_handle("top");
    ASSERT_GE(top, 0);
    std::vector<Float3> a(asset.render_vertex_count()), b(asset.render_vertex_count());
    for (int frame = 0; frame < 8; ++frame) {
      HandleTarget t;
      t.handle = top;
      t.kind = HandleTarget::Kind::kTransform;
      const double angle = 0.15 * frame;
      t.transform.leftCols<3>() = Eigen::AngleAxisd(angle, Vec3::UnitZ()).toRotationMatrix();
      t.transform.col(3) = Vec3(0.2 * frame / 8.0, 0, 0);
      for (Instance* i : {fast.get(), reference.get()}) {
        FrameJob job;
        job.instance = i;
        job.targets = std::span<const HandleTarget>(&t, 1);
        job.positions = i == fast.get() ? std::span<Float3>(a) : std::span<Float3>(b);
        ASSERT_TRUE(job.run().ok());
      }
    }
    // Per coarse vertex the mix of its regions, and the fast path agrees with the reference.
    const auto coarse = fast->coarse_alpha_float();
    ASSERT_EQ(coarse.size(), static_cast<std::size_t>(asset.level(level).model.vertex_count()) * asset.example_count());
    double worst = 0;
    for (std::size_t v = 0; v < a.size(); ++v)
      worst = std::max({worst, static_cast<double>(std::abs(a[v].x - b[v].x)), static_cast<double>(std::abs(a[v].y - b[v].y)),
                        static_cast<double>(std::abs(a[v].z - b[v].z))});
    EXPECT_LT(worst, 1e-5 * asset.bbox_diagonal());
    EXPECT_EQ(fast->region_alpha().size(), static_cast<std::size_t>(fast->region_count()) * asset.example_count());
  }
}

TEST(BakeRegions, ACorruptRegionSectionIsRefusedWithItsLevelAndVertex) {
  const std::vector<std::byte> bytes = bake_bar(6);
  const auto weights = asset::level_section(1, asset::kLevelRegionWeights);
  auto refused = [&](const std::vector<std::byte>& patched, ErrorCode code, const std::string& words) {
    Asset asset;
    const Status s = Asset::open(patched, &asset);
    EXPECT_EQ(s.code(), code) << s.message();
    EXPECT_NE(std::string(s.message()).find(words), std::string::npos) << s.message();
  };
  // Vertex 3's first weight doubled: its weights no longer sum to 1.
  const std::size_t vertex = 3, record = sizeof(asset::RegionInfluences);
  Asset plain;
  ASSERT_TRUE(Asset::open(bytes, &plain).ok());
  const float w0 = plain.level(1).region_weights[vertex].weight[0];
  refused(testing::patched_section(bytes, weights, vertex * record + 16, 2.0f * w0 + 0.5f), ErrorCode::kCorruptAsset,
          "level 1");
  refused(testing::patched_section(bytes, weights, vertex * record + 16, 2.0f * w0 + 0.5f), ErrorCode::kCorruptAsset,
          "vertex 3");
  refused(testing::patched_section(bytes, weights, vertex * record + 16, std::nanf("")), ErrorCode::kCorruptAsset,
          "vertex 3");
  refused(testing::patched_section(bytes, weights, vertex * record, std::uint32_t{99}), ErrorCode::kCorruptAsset,
          "vertex 3");
  // A newer section version is refused by name and number.
  refused(testing::patched_section(bytes, asset::level_section(0, asset::kLevelRegionInfo), 0, std::uint32_t{2}),
          ErrorCode::kUnsupportedVersion, "version 2");
  // A pair naming a region past the count.
  refused(testing::patched_section(bytes, asset::level_section(0, asset::kLevelRegionAdjacency), 4, std::uint32_t{40}),
          ErrorCode::kCorruptAsset, "level 0");
}

TEST(BakeRegions, TheBakerRefusesARegionCountOrMethodItCannotMake) {
  Status s;
  bake_bar(0, "motion", &s);
  EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument);
  bake_bar(65, "motion", &s);
  EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument);
  bake_bar(4, "skeleton", &s);
  EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument);
  EXPECT_NE(std::string(s.message()).find("skeleton"), std::string::npos) << s.message();
  baker::BakeDescription d;
  EXPECT_TRUE(baker::parse_bake_description(R"({"regions": 8, "region_method": "rest"})", "x.json", &d).ok());
  EXPECT_EQ(d.regions, 8);
  EXPECT_EQ(d.region_method, "rest");
  EXPECT_FALSE(baker::parse_bake_description(R"({"regions": 0})", "x.json", &d).ok());
  EXPECT_FALSE(baker::parse_bake_description(R"({"region_method": "bones"})", "x.json", &d).ok());
}

}  // namespace
}  // namespace shellik

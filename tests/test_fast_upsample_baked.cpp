// The fast upsampler's normals against the reference's recomputed ones on
// real bakes (the baker's bindings and detail, poses the solver finds):
// the error bound of docs/DECISIONS.md, "Fast CPU upsampler". Positions too.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "shellik/asset.h"
#include "shellik/baker/bake.h"
#include "shellik/baker/import.h"
#include "shellik/content/creature.h"
#include "shellik/content/selection.h"
#include "shellik/fast_upsample.h"
#include "shellik/instance.h"
#include "test_files.h"
#include "test_meshes.h"

namespace shellik {
namespace {

struct Pose {
  std::vector<HandleTarget> targets;
  std::vector<double> alpha;  // empty: the solver finds α
};

struct Errors {
  std::vector<double> degrees;  // per render vertex and pose
  double position = 0;          // largest |Δp| / diagonal
  int aligned = 0;              // poses whose signs phase 1 aligned
  double largest() const { return degrees.empty() ? 0.0 : *std::max_element(degrees.begin(), degrees.end()); }
  double quantile(double q) {
    if (degrees.empty()) return 0.0;
    std::sort(degrees.begin(), degrees.end());
    return degrees[static_cast<std::size_t>(q * static_cast<double>(degrees.size() - 1))];
  }
  double mean() const {
    double s = 0;
    for (double d : degrees) s += d;
    return degrees.empty() ? 0.0 : s / static_cast<double>(degrees.size());
  }
};

double angle_degrees(const Float3& a, const Float3& b) {
  const double d = std::clamp(double(a.x) * b.x + double(a.y) * b.y + double(a.z) * b.z, -1.0, 1.0);
  return std::acos(d) * 180.0 / 3.14159265358979323846;
}

// Solves each pose on level 0 and compares the fast path with the reference.
void measure(const Asset& asset, const std::vector<Pose>& poses, Errors* errors) {
  const UpsampleData& data = asset.level(0).upsample;
  UpsampleLayout layout;
  ASSERT_TRUE(UpsampleLayout::create(data, &layout).ok());
  UpsampleFrame frame;
  ASSERT_TRUE(frame.create(layout).ok());
  const std::size_t n = data.render_vertex_count;
  std::vector<Float3> ref_p(n), ref_n(n), fast_p(n), fast_n(n), scratch(data.shell_vertex_count);
  for (const Pose& pose : poses) {
    InstanceConfig config;
    config.solve_alpha = pose.alpha.empty();
    std::unique_ptr<Instance> character;
    ASSERT_TRUE(Instance::create(asset, config, &character).ok());
    ASSERT_TRUE(character->set_targets(pose.targets).ok());
    SolveSettings settings;
    settings.max_iterations = 10;
    const SolveResult r = pose.alpha.empty() ? character->solve(settings) : character->solve(settings, pose.alpha);
    ASSERT_TRUE(r.status.ok()) << r.status.message();
    ASSERT_TRUE(character->upsample(ref_p, ref_n).ok());
    UpsampleFrameJob prepare{&layout, character->frames(), &frame};
    ASSERT_TRUE(prepare.run().ok());
    errors->aligned += frame.signs_aligned() ? 1 : 0;
    UpsamplePositionsJob positions;
    positions.layout = &layout;
    positions.frame = &frame;
    positions.alpha = character->alpha_float();
    positions.end = static_cast<std::uint32_t>(n);
    positions.positions = fast_p;
    ASSERT_TRUE(positions.run().ok());
    const UpsampleNormalsJob normals{&layout, &frame, 0, static_cast<std::uint32_t>(n), fast_n};
    ASSERT_TRUE(normals.run().ok());
    for (std::size_t v = 0; v < n; ++v) {
      errors->degrees.push_back(angle_degrees(ref_n[v], fast_n[v]));
      const double dp = std::sqrt(std::pow(double(ref_p[v].x) - fast_p[v].x, 2) +
                                  std::pow(double(ref_p[v].y) - fast_p[v].y, 2) +
                                  std::pow(double(ref_p[v].z) - fast_p[v].z, 2));
      errors->position = std::max(errors->position, dp / asset.bbox_diagonal());
    }
  }
}

// The bound asserted below (degrees between the fast and the reference
// normal, over every render vertex of every pose), and what was measured.
struct Bound {
  double largest, p99, mean;
};

void check(const char* name, const Asset& asset, const std::vector<Pose>& poses, const Bound& bound) {
  Errors fast;
  measure(asset, poses, &fast);
  std::printf("  %s: %u render vertices, %zu poses: fast normals vs reference: max %.2f deg, p99 %.2f, p50 %.3f, "
              "mean %.3f; |dp|/diag %.2g; signs aligned in %d\n",
              name, asset.render_vertex_count(), poses.size(), fast.largest(), fast.quantile(0.99),
              fast.quantile(0.5), fast.mean(), fast.position, fast.aligned);
  EXPECT_LE(fast.position, 1e-5);
  EXPECT_LE(fast.largest(), bound.largest);
  EXPECT_LE(fast.quantile(0.99), bound.p99);
  EXPECT_LE(fast.mean(), bound.mean);
}

// Measured (DECISIONS.md): max 0.04 deg, p99 0.03, mean 0.008 on both.
constexpr Bound kBound = {0.25, 0.1, 0.05};

std::vector<double> unit(std::size_t count, std::size_t i) {
  std::vector<double> a(count, 0.0);
  a[i] = 1.0;
  return a;
}

// Each foot where example i puts it, α = e_i, then α solved; and a blend.
std::vector<Pose> foot_poses(const PoseSet& set, const std::array<std::int32_t, 4>& feet) {
  std::vector<Pose> poses;
  for (std::size_t i = 0; i < set.examples.size(); ++i) {
    Pose p;
    for (int f = 0; f < 4; ++f)
      p.targets.push_back({f, HandleTarget::Kind::kPoint, set.examples[i][static_cast<std::size_t>(feet[static_cast<std::size_t>(f)])]});
    p.alpha = unit(set.examples.size(), i);
    poses.push_back(p);
    p.alpha.clear();
    poses.push_back(p);
  }
  Pose blend = poses.front();
  blend.alpha.assign(set.examples.size(), 0.0);
  blend.alpha[0] = 0.8;
  if (set.examples.size() > 2) blend.alpha[2] = 0.4;
  poses.push_back(blend);
  return poses;
}

struct Baked {
  std::vector<std::byte> bytes;
  Asset asset;
};

void bake(const PoseSet& set, const std::array<std::int32_t, 4>& feet, const char* const* names, Baked* out) {
  baker::BakeDescription description;
  description.levels = {500};
  for (int f = 0; f < 4; ++f) {
    baker::HandleSpec h;
    h.name = names[f];
    h.vertices = {feet[static_cast<std::size_t>(f)]};
    description.handles.push_back(h);
  }
  const Status b = baker::bake(set, {}, description, &out->bytes);
  ASSERT_TRUE(b.ok()) << b.message();
  const Status o = Asset::open(out->bytes, &out->asset);
  ASSERT_TRUE(o.ok()) << o.message();
}

TEST(FastUpsampleBaked, CreatureNormalsWithinBound) {
  const content::Creature creature = content::make_creature();
  Baked baked;
  ASSERT_NO_FATAL_FAILURE(bake(creature.poses, creature.feet, content::kFootHandleNames.data(), &baked));
  check("creature", baked.asset, foot_poses(creature.poses, creature.feet), kBound);
}

TEST(FastUpsampleBaked, LionNormalsWithinBound) {
  const std::string path = testing::shared_data_file("poses/sumner_lion_poses.glb");
  if (path.empty()) GTEST_SKIP() << "shared test data not found: poses/sumner_lion_poses.glb under " << testing::test_data_dir().string();
  PoseSet lion;
  ASSERT_TRUE(baker::import_pose_set_gltf(path, &lion).ok());
  const auto feet = content::lowest_vertex_per_quadrant(lion.rest, Vec3::UnitY(), Vec3::UnitZ());
  const char* const names[4] = {"foot0", "foot1", "foot2", "foot3"};
  Baked baked;
  ASSERT_NO_FATAL_FAILURE(bake(lion, feet, names, &baked));
  check("lion", baked.asset, foot_poses(lion, feet), kBound);
}

}  // namespace
}  // namespace shellik

// How good the baked pipeline is, measured rather than assumed (issue 3):
// leave-one-out posing through the hierarchy against a linear blend of the
// examples, and the coarse solve + upsampling against a full-resolution solve.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "alignment.h"
#include "baselines.h"
#include "quadruped_feet.h"
#include "shellik/asset.h"
#include "shellik/baker/bake.h"
#include "shellik/baker/import.h"
#include "shellik/content/selection.h"
#include "shellik/frame_job.h"
#include "shellik/frames.h"
#include "shellik/instance.h"
#include "shellik/solver.h"
#include "test_meshes.h"

namespace shellik {
namespace {

const auto& kFeet = testing::kFootNames;

bool load_quadruped(const char* file, PoseSet* poses, std::array<std::int32_t, 4>* feet) {
  const std::string path = testing::pose_set_file(file);
  if (path.empty()) return false;
  const Status s = baker::import_pose_set_gltf(path, poses);
  EXPECT_TRUE(s.ok()) << s.message();  // a file that is there must import
  if (!s.ok()) return false;
  // Sumner's poses carry arbitrary rigid placements: register them to the
  // rest pose so that the feet say how the animal moved, not where the file put it.
  for (auto& example : poses->examples) example = testing::rigidly_aligned(example, poses->rest);
  *feet = content::lowest_vertex_per_quadrant(poses->rest, Vec3::UnitY(), Vec3::UnitZ());
  return true;
}

using testing::feet_description;

std::vector<Vec3> to_vec3(std::span<const Float3> p) {
  std::vector<Vec3> out;
  for (const Float3& f : p) out.emplace_back(f.x, f.y, f.z);
  return out;
}

class LeaveOneOut : public ::testing::TestWithParam<const char*> {};

// Bake without pose j, drive the four feet to pose j's feet, compare the
// render mesh with pose j (after rigid alignment: the feet leave a little
// rigid freedom) next to the linear blend. The shell must win on most poses.
TEST_P(LeaveOneOut, ShellThroughTheHierarchyBeatsTheLinearBlend) {
  PoseSet all;
  std::array<std::int32_t, 4> feet{};
  if (!load_quadruped(GetParam(), &all, &feet)) GTEST_SKIP() << "shared data poses/" << GetParam() << " not found";
  const std::vector<std::int32_t> handles(feet.begin(), feet.end());
  int wins = 0;
  double shell_sum = 0, linear_sum = 0;
  for (std::size_t j = 0; j < all.examples.size(); ++j) {
    baker::BakeDescription d = feet_description(feet);
    d.exclude_examples = {all.names[j]};
    std::vector<std::byte> bytes;
    ASSERT_TRUE(baker::bake(all, {}, d, &bytes).ok());
    Asset asset;
    ASSERT_TRUE(Asset::open(bytes, &asset).ok());
    std::unique_ptr<Instance> instance;
    ASSERT_TRUE(Instance::create(asset, {}, &instance).ok());
    std::vector<HandleTarget> targets;
    std::vector<Vec3> target_points;
    for (int f = 0; f < 4; ++f) {
      const Vec3 p = all.examples[j][static_cast<std::size_t>(feet[static_cast<std::size_t>(f)])];
      targets.push_back({asset.find_handle(kFeet[f]), HandleTarget::Kind::kPoint, p});
      target_points.push_back(p);
    }
    std::vector<Float3> positions(asset.render_vertex_count());
    FrameJob job;
    job.instance = instance.get();
    job.targets = targets;
    job.positions = positions;
    job.settings = SolveSettings{};  // a solve to convergence, not a frame's budget
    job.settings.substeps = 4;
    ASSERT_TRUE(job.run().ok()) << job.result.status.message();
    PoseSet rest_of;
    rest_of.rest = all.rest;
    for (std::size_t i = 0; i < all.examples.size(); ++i)
      if (i != j) rest_of.examples.push_back(all.examples[i]);
    const double diag = asset.bbox_diagonal();
    const double shell = testing::aligned_pose_distance(to_vec3(positions), all.examples[j]).mean / diag;
    const std::vector<Vec3> blend = testing::linear_blend_fit(rest_of, handles, target_points);
    const double linear = testing::aligned_pose_distance(blend, all.examples[j]).mean / diag;
    std::printf("[ leave-one-out ] %s without %s: shell %.3f%%, linear blend %.3f%% of the diagonal (mean); feet off by "
                "%.2e\n",
                GetParam(), all.names[j].c_str(), 100 * shell, 100 * linear, job.result.max_handle_error / diag);
    wins += shell < linear ? 1 : 0;
    shell_sum += shell;
    linear_sum += linear;
    EXPECT_LT(job.result.max_handle_error, 1e-3 * diag);
  }
  const auto n = static_cast<double>(all.examples.size());
  std::printf("[ leave-one-out ] %s: shell wins %d of %zu, mean %.3f%% against %.3f%%\n", GetParam(), wins,
              all.examples.size(), 100 * shell_sum / n, 100 * linear_sum / n);
  // On average the shell wins clearly (lion 7.4% vs 9.1%, cat 7.1% vs 8.1%
  // when written), and on most poses; where it loses, the held-out pose lies
  // outside what the remaining examples span and the blend's α extrapolates
  // the right way by luck of linearity (see the closing note of issue 3).
  EXPECT_LT(shell_sum, 0.9 * linear_sum);
  EXPECT_GE(2 * wins, static_cast<int>(all.examples.size()));
}

INSTANTIATE_TEST_SUITE_P(Sumner, LeaveOneOut, ::testing::Values("sumner_lion_poses.glb", "sumner_cat_poses.glb"));
// The project's own pose sets (the build's content/creature.glb and gallop.glb): no shared data.
// The bar's and the helix's three or four examples are too unlike each other
// for one to be predicted from the rest: the quadrupeds only.
INSTANTIATE_TEST_SUITE_P(OwnContent, LeaveOneOut, ::testing::ValuesIn(testing::kOwnQuadrupeds),
                         testing::own_pose_set_name);

// The upsampling against a full-resolution solve with the same handles and
// α (each example's feet, α = that example blended halfway with the next).
// Two numbers per level:
//   upsampling only: the full-resolution answer at the coarse vertices, then
//     frames and upsampling: what the binding + detail lose;
//   end to end: the coarse solve + upsampling. Here the two solves can differ
//     for a reason unrelated to upsampling: each resolution's Gauss–Newton
//     lands in its own local minimum (Sumner's poses are far from isometric;
//     from the blend, the full-resolution solve moves 1–3% of the diagonal and
//     the coarse ones 1–5%), so this is reported, not asserted. It read
//     1.7–2.6% while heavy damping (ν = 1e-3) kept every solve near the blend;
//     10.2% (500) and 9.3% (150) since.
class UpsamplingQuality : public ::testing::TestWithParam<const char*> {};

TEST_P(UpsamplingQuality, AgainstAFullResolutionSolve) {
  PoseSet all;
  std::array<std::int32_t, 4> feet{};
  if (!load_quadruped(GetParam(), &all, &feet)) GTEST_SKIP() << "shared data poses/" << GetParam() << " not found";
  std::vector<std::byte> bytes;
  ASSERT_TRUE(baker::bake(all, {}, feet_description(feet), &bytes).ok());
  Asset asset;
  ASSERT_TRUE(Asset::open(bytes, &asset).ok());
  ShellModel full;
  ASSERT_TRUE(ShellModel::build(all, &full).ok());
  SolverConfig config;
  const std::vector<std::int32_t> handles(feet.begin(), feet.end());
  config.hard_handles = handles;
  std::unique_ptr<Solver> reference;
  ASSERT_TRUE(Solver::create(full, config, &reference).ok());
  const double diag = asset.bbox_diagonal();
  const std::size_t k = all.examples.size();
  const std::size_t cases[3] = {0, k / 3, 2 * k / 3};  // the lion's 9 examples: 0, 3, 6
  std::vector<std::vector<Vec3>> references;
  std::vector<std::vector<double>> alphas;
  std::vector<std::vector<HandleTarget>> targets_of;
  for (std::size_t i : cases) {
    std::vector<double> alpha(k, 0.0);
    alpha[i] = 0.5;
    alpha[(i + 1) % k] = 0.5;
    std::vector<Vec3> blend_feet;
    std::vector<HandleTarget> targets;
    for (int f = 0; f < 4; ++f) {
      const auto v = static_cast<std::size_t>(feet[static_cast<std::size_t>(f)]);
      const Vec3 p = 0.5 * (all.examples[i][v] + all.examples[(i + 1) % k][v]);
      blend_feet.push_back(p);
      targets.push_back({asset.find_handle(kFeet[f]), HandleTarget::Kind::kPoint, p});
    }
    ASSERT_TRUE(reference->reset_to_blend(alpha).ok());
    SolveInput input;
    input.handle_targets = blend_feet;
    input.alpha = alpha;
    SolveSettings settings;
    settings.max_iterations = 30;
    ASSERT_TRUE(reference->solve(input, settings).status.ok());
    references.emplace_back(reference->positions().begin(), reference->positions().end());
    alphas.push_back(alpha);
    targets_of.push_back(targets);
  }
  for (std::uint32_t level = 0; level < asset.level_count(); ++level) {
    const AssetLevel& L = asset.level(level);
    double up_mean = 0, up_max = 0, e2e_mean = 0, e2e_max = 0;
    for (std::size_t c = 0; c < references.size(); ++c) {
      // Upsampling only.
      std::vector<Vec3> coarse;
      for (std::uint32_t sv : L.shell_vertex) coarse.push_back(references[c][sv]);
      std::vector<CoarseFrame> frames(coarse.size());
      reset_frames(L.model.rest_positions(), frames);
      FrameFitJob fit;
      fit.rest = L.model.rest_positions();
      fit.ring_offsets = L.ring_offsets;
      fit.ring_vertices = L.ring_vertices;
      fit.deformed = coarse;
      fit.frames = frames;
      fit.cold_start = true;
      ASSERT_TRUE(fit.run().ok());
      std::vector<float> alpha_f(alphas[c].begin(), alphas[c].end());
      std::vector<Float3> scratch(asset.shell_vertex_count()), positions(asset.render_vertex_count());
      UpsampleJob up;
      up.data = &L.upsample;
      up.frames = frames;
      up.alpha = alpha_f;
      up.shell_scratch = scratch;
      up.positions = positions;
      ASSERT_TRUE(up.run().ok());
      const auto u = testing::pose_distance(to_vec3(positions), references[c]);
      up_mean += u.mean / diag / static_cast<double>(references.size());
      up_max = std::max(up_max, u.max / diag);
      // End to end.
      InstanceConfig ic;
      ic.level = level;
      ic.solve_alpha = false;
      std::unique_ptr<Instance> instance;
      ASSERT_TRUE(Instance::create(asset, ic, &instance).ok());
      FrameJob job;
      job.instance = instance.get();
      job.targets = targets_of[c];
      job.alpha = alphas[c];
      job.positions = positions;
      job.settings = SolveSettings{};  // a solve to convergence
      ASSERT_TRUE(job.run().ok());
      const auto e = testing::pose_distance(to_vec3(positions), references[c]);
      e2e_mean += e.mean / diag / static_cast<double>(references.size());
      e2e_max = std::max(e2e_max, e.max / diag);
    }
    std::printf("[ upsampling ] %s level %u (%d vertices) vs full-resolution solve, %% of the diagonal: upsampling "
                "only mean %.3f max %.3f; end to end mean %.3f max %.3f\n",
                GetParam(), level, L.model.vertex_count(), 100 * up_mean, 100 * up_max, 100 * e2e_mean, 100 * e2e_max);
    EXPECT_LT(up_mean, 0.005);
  }
}

// On the project's own pose sets (what it asserts does not depend on the
// mesh; the figures above were the lion's), so that it runs without the
// shared data.
INSTANTIATE_TEST_SUITE_P(Sumner, UpsamplingQuality, ::testing::Values("sumner_lion_poses.glb"),
                         [](const auto&) { return std::string("lion"); });
INSTANTIATE_TEST_SUITE_P(OwnContent, UpsamplingQuality, ::testing::ValuesIn(testing::kOwnPoseSets),
                         testing::own_pose_set_name);

}  // namespace
}  // namespace shellik

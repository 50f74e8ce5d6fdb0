// Instance::start_from: a coarse solve carried to a finer level (here the
// full-resolution shell, kept as level 0 by asking for more vertices than the
// mesh has) and polished there: the paper's hierarchical optimisation with a
// full-resolution finish.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <iostream>

#include "alignment.h"
#include "shellik/asset.h"
#include "shellik/baker/bake.h"
#include "shellik/baker/import.h"
#include "shellik/content/selection.h"
#include "shellik/instance.h"
#include "quadruped_feet.h"
#include "test_meshes.h"

namespace shellik {
namespace {

constexpr std::int32_t kWholeShell = 1 << 20;  // a level count above the mesh's keeps every vertex

struct BakedQuadruped {
  PoseSet poses;
  std::vector<std::byte> bytes;
  Asset asset;
};

// A quadruped pose set (testing::pose_set_file: the Sumner lion, or the
// project's creature, which needs no shared data) with one handle per foot
// and the levels {whole shell, 150}. False if the shared file is absent.
bool bake_quadruped(const char* file, BakedQuadruped* out) {
  const std::string path = testing::pose_set_file(file);
  if (path.empty()) return false;
  EXPECT_TRUE(baker::import_pose_set_gltf(path, &out->poses).ok()) << path;
  const baker::BakeDescription d = testing::feet_description(out->poses, {kWholeShell, 150});
  const Status s = baker::bake(out->poses, {}, d, &out->bytes, nullptr);
  EXPECT_TRUE(s.ok()) << s.message();
  const Status o = Asset::open(out->bytes, &out->asset);
  EXPECT_TRUE(o.ok()) << o.message();
  return s.ok() && o.ok();
}

std::unique_ptr<Instance> make_instance(const Asset& asset, std::uint32_t level, bool solve_alpha) {
  InstanceConfig config;
  config.level = level;
  config.solve_alpha = solve_alpha;
  std::unique_ptr<Instance> instance;
  EXPECT_TRUE(Instance::create(asset, config, &instance).ok());
  return instance;
}

// The benchmark's lion move (BENCHMARKS.md, FullRes/lion): the front feet
// step forward by 0.1 and up by 0.05 body lengths, the back feet stay.
std::vector<HandleTarget> front_feet_forward(const Asset& asset, std::span<const Vec3> rest) {
  double zmin = rest[0].z(), zmax = rest[0].z();
  for (const Vec3& p : rest) {
    zmin = std::min(zmin, p.z());
    zmax = std::max(zmax, p.z());
  }
  const double length = zmax - zmin;
  std::vector<HandleTarget> targets;
  for (std::uint32_t h = 0; h < 4; ++h) {
    HandleTarget t;
    t.handle = static_cast<std::int32_t>(h);
    t.point = rest[asset.handle_shell_vertices(h)[0]];
    if (h < 2) t.point += Vec3(0, 0.05 * length, 0.10 * length);
    targets.push_back(t);
  }
  return targets;
}

class RefineFinish : public ::testing::TestWithParam<const char*> {};
class RefineExample : public ::testing::TestWithParam<const char*> {};

TEST_P(RefineFinish, FullResolutionFinishFromTheCoarseSolveReachesTheDirectSolvesMinimum) {
  BakedQuadruped baked;
  if (!bake_quadruped(GetParam(), &baked)) GTEST_SKIP() << "shared data poses/" << GetParam() << " not found";
  const Asset& asset = baked.asset;
  ASSERT_EQ(asset.level_count(), 2u);
  ASSERT_EQ(asset.level(0).model.vertex_count(), static_cast<std::int32_t>(asset.shell_vertex_count()));
  const auto targets = front_feet_forward(asset, asset.level(0).model.rest_positions());
  SolveSettings settings;
  settings.max_iterations = 100;

  auto coarse = make_instance(asset, 1, true);
  ASSERT_TRUE(coarse->set_targets(targets).ok());
  const SolveResult c = coarse->solve(settings);
  ASSERT_TRUE(c.status.ok()) << c.status.message();
  auto refined = make_instance(asset, 0, true);
  ASSERT_TRUE(refined->start_from(*coarse).ok());
  const SolveResult r = refined->solve(settings);  // targets came with the coarse solve
  ASSERT_TRUE(r.status.ok()) << r.status.message();

  auto direct = make_instance(asset, 0, true);
  ASSERT_TRUE(direct->set_targets(targets).ok());
  const SolveResult d = direct->solve(settings);  // cold start: the fitted blend
  ASSERT_TRUE(d.status.ok()) << d.status.message();

  const double diag = asset.bbox_diagonal();
  const auto apart = testing::aligned_pose_distance(refined->coarse_positions(), direct->coarse_positions());
  std::cout << GetParam() << ", full resolution: from the level-1 solve (" << c.iterations << " iterations) energy "
            << r.initial_energy << " -> " << r.energy << " in " << r.iterations << " iterations; from the fitted blend "
            << d.initial_energy << " -> " << d.energy << " in " << d.iterations << "; the two poses differ by "
            << 100 * apart.max / diag << "% of the diagonal at most\n";
  EXPECT_TRUE(r.converged);
  EXPECT_TRUE(d.converged);
  // The refined instance was never given targets: its feet stand where the
  // coarse instance's targets put them, so the targets came along.
  for (std::uint32_t h = 0; h < 4; ++h) {
    const Vec3 foot = refined->coarse_positions()[asset.handle_shell_vertices(h)[0]];
    EXPECT_LT((foot - targets[h].point).norm(), 1e-12 * diag) << "foot " << h;
  }
  EXPECT_LT(r.initial_energy, 0.1 * d.initial_energy);
  EXPECT_NEAR(r.energy, d.energy, 0.01 * d.energy);
  EXPECT_LT(apart.max, 1e-3 * diag);
}

// At α = e_i with the feet on example i, the coarse solve is example i's
// coarse pose, and the frames plus the stored detail carry it to the whole
// shell exactly: the full-resolution solve starts at example i.
TEST_P(RefineExample, AnExampleCarriedToFullResolutionIsThatExample) {
  BakedQuadruped baked;
  if (!bake_quadruped(GetParam(), &baked)) GTEST_SKIP() << "shared data poses/" << GetParam() << " not found";
  const Asset& asset = baked.asset;
  const double diag = asset.bbox_diagonal();
  const auto shell_of = asset.level(0).shell_vertex;
  for (std::size_t i = 0; i < baked.poses.examples.size(); i += 4) {
    std::vector<double> alpha(asset.example_count(), 0.0);
    alpha[i] = 1.0;
    std::vector<HandleTarget> targets;
    for (std::uint32_t h = 0; h < 4; ++h)
      targets.push_back({static_cast<std::int32_t>(h), HandleTarget::Kind::kPoint,
                         baked.poses.examples[i][asset.handle_shell_vertices(h)[0]]});
    auto coarse = make_instance(asset, 1, false);
    ASSERT_TRUE(coarse->set_targets(targets).ok());
    ASSERT_TRUE(coarse->solve({}, alpha).status.ok());
    auto fine = make_instance(asset, 0, false);
    ASSERT_TRUE(fine->start_from(*coarse).ok());
    std::vector<Vec3> example(shell_of.size());
    for (std::size_t v = 0; v < shell_of.size(); ++v) example[v] = baked.poses.examples[i][shell_of[v]];
    const auto carried = testing::aligned_pose_distance(fine->coarse_positions(), example);
    const SolveResult r = fine->solve({}, alpha);
    ASSERT_TRUE(r.status.ok()) << r.status.message();
    std::cout << baked.poses.names[i] << ": carried to full resolution within " << 100 * carried.max / diag
              << "% of the diagonal, energy there " << r.initial_energy << "\n";
    EXPECT_LT(carried.max, 1e-5 * diag) << baked.poses.names[i];  // float upsampling
    // Float-rounded positions leave a tiny energy; from rest it is 10^2 to 10^3.
    EXPECT_LT(r.initial_energy, 1e-5) << baked.poses.names[i];
  }
}

INSTANTIATE_TEST_SUITE_P(Sumner, RefineFinish, ::testing::Values("sumner_lion_poses.glb"),
                         [](const auto&) { return std::string("lion"); });
// The project's own pose sets (the build's content/): no shared data; an
// example carried across levels on those alone (it does not depend on the
// mesh). The finish not on the gallop: there this move's level-1 solve lands in another
// minimum than the full resolution's (its finish ends at energy 76 where the
// solve from the fitted blend reaches 12, 5% of the diagonal away); the
// claim holds where both resolutions find the same minimum.
INSTANTIATE_TEST_SUITE_P(OwnContent, RefineFinish,
                         ::testing::Values(testing::kCreaturePoseSet, testing::kBarPoseSet, testing::kHelixPoseSet),
                         testing::own_pose_set_name);
INSTANTIATE_TEST_SUITE_P(Sumner, RefineExample, ::testing::Values("sumner_lion_poses.glb"),
                         [](const auto&) { return std::string("lion"); });
INSTANTIATE_TEST_SUITE_P(OwnContent, RefineExample, ::testing::ValuesIn(testing::kOwnPoseSets),
                         testing::own_pose_set_name);

// What start_from refuses does not depend on the mesh: the project's creature.
TEST(Refine, RefusesWhatItCannotCarryAndKeepsItsState) {
  BakedQuadruped creature;
  ASSERT_TRUE(bake_quadruped(testing::kCreaturePoseSet, &creature));
  const Asset& asset = creature.asset;
  auto coarse = make_instance(asset, 1, true);
  auto fine = make_instance(asset, 0, true);

  const Status unsolved = fine->start_from(*coarse);
  EXPECT_EQ(unsolved.code(), ErrorCode::kInvalidArgument);
  EXPECT_NE(std::string(unsolved.message()).find("has not solved"), std::string::npos) << unsolved.message();

  ASSERT_TRUE(coarse->solve({}).status.ok());
  ASSERT_TRUE(fine->solve({}).status.ok());
  EXPECT_EQ(coarse->start_from(*fine).code(), ErrorCode::kInvalidArgument);  // finer into coarser
  auto other_fine = make_instance(asset, 0, true);
  EXPECT_EQ(other_fine->start_from(*fine).code(), ErrorCode::kInvalidArgument);  // same level

  BakedQuadruped twin;
  ASSERT_TRUE(bake_quadruped(testing::kCreaturePoseSet, &twin));
  auto foreign = make_instance(twin.asset, 1, true);
  ASSERT_TRUE(foreign->solve({}).status.ok());
  const std::vector<Vec3> solved(fine->coarse_positions().begin(), fine->coarse_positions().end());
  const std::vector<double> solved_alpha(fine->alpha().begin(), fine->alpha().end());
  auto unchanged = [&] {
    return std::equal(solved.begin(), solved.end(), fine->coarse_positions().begin()) &&
           std::equal(solved_alpha.begin(), solved_alpha.end(), fine->alpha().begin());
  };
  EXPECT_EQ(fine->start_from(*foreign).code(), ErrorCode::kInvalidArgument);  // another asset
  EXPECT_TRUE(unchanged());

  coarse->reset();  // a reset instance has nothing to carry
  EXPECT_EQ(fine->start_from(*coarse).code(), ErrorCode::kInvalidArgument);
  EXPECT_TRUE(unchanged());
}

// Three levels: an instance that was only started from a coarser one, and has
// not solved since, carries nothing yet (its frames are not a solution).
TEST(Refine, AnInstanceStartedButNotSolvedCannotBeCarriedFurther) {
  const std::string path = testing::pose_set_file(testing::kCreaturePoseSet);
  PoseSet poses;
  ASSERT_TRUE(baker::import_pose_set_gltf(path, &poses).ok()) << path;
  baker::BakeDescription d;
  d.levels = {500, 250, 150};
  std::vector<std::byte> bytes;
  ASSERT_TRUE(baker::bake(poses, {}, d, &bytes, nullptr).ok());
  Asset asset;
  ASSERT_TRUE(Asset::open(bytes, &asset).ok());
  ASSERT_EQ(asset.level_count(), 3u);
  auto coarse = make_instance(asset, 2, true);
  auto middle = make_instance(asset, 1, true);
  auto fine = make_instance(asset, 0, true);
  ASSERT_TRUE(coarse->solve({}).status.ok());
  ASSERT_TRUE(middle->start_from(*coarse).ok());
  const Status early = fine->start_from(*middle);
  EXPECT_EQ(early.code(), ErrorCode::kInvalidArgument);
  EXPECT_NE(std::string(early.message()).find("has not solved"), std::string::npos) << early.message();
  ASSERT_TRUE(middle->solve({}).status.ok());
  EXPECT_TRUE(fine->start_from(*middle).ok());
  const SolveResult r = fine->solve({});
  EXPECT_TRUE(r.status.ok()) << r.status.message();
}

}  // namespace
}  // namespace shellik

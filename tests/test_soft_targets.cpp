// Soft targets in the Instance API (issue 22): per-handle weights on the
// handles an InstanceConfig lists as soft, 0 = off, larger = nearer the
// target, refused before anything changes when bad. On the build's
// gallop asset (four hooves), with one hoof made soft.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <memory>
#include <vector>

#include "shellik/asset.h"
#include "shellik/frame_job.h"

namespace shellik {
namespace {

#ifdef SHELLIK_CONTENT_DIR

class SoftTargets : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::filesystem::path path = std::filesystem::path(SHELLIK_CONTENT_DIR) / "gallop.shk";
    if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not built";
    std::ifstream in(path, std::ios::binary);
    const std::vector<char> text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    bytes_.resize(text.size());
    std::memcpy(bytes_.data(), text.data(), text.size());
    ASSERT_TRUE(Asset::open(bytes_, &asset_).ok());
    soft_ = asset_.find_handle("foot_fl");
    hard_ = asset_.find_handle("foot_br");
    ASSERT_GE(soft_, 0);
    ASSERT_GE(hard_, 0);
    config_.level = asset_.level_count() - 1;
    config_.soft_handles = std::span<const std::int32_t>(&soft_, 1);
  }

  std::unique_ptr<Instance> make() const {
    std::unique_ptr<Instance> out;
    const Status s = Instance::create(asset_, config_, &out);
    EXPECT_TRUE(s.ok()) << s.message();
    return out;
  }

  // The soft hoof's rest centroid moved forward and up by 5% of the diagonal.
  HandleTarget lifted(double weight) const {
    const AssetLevel& lv = asset_.level(config_.level);
    const std::uint32_t h = static_cast<std::uint32_t>(soft_);
    Vec3 c = Vec3::Zero();
    for (std::size_t e = asset_.handle_first_vertex(h);
         e < asset_.handle_first_vertex(h) + asset_.handle_shell_vertices(h).size(); ++e)
      c += lv.model.rest_positions()[lv.handle_vertices[e]];
    c /= static_cast<double>(asset_.handle_shell_vertices(h).size());
    HandleTarget t;
    t.handle = soft_;
    t.point = c + 0.05 * lv.model.bbox_diagonal() * Vec3(0, 1, 1).normalized();
    t.weight = weight;
    return t;
  }

  // Where the soft hoof's vertex ends after a converged solve with `weight`.
  double miss(double weight) const {
    auto instance = make();
    const HandleTarget t = lifted(weight);
    EXPECT_TRUE(instance->set_targets({&t, 1}).ok());
    const SolveResult r = instance->solve(SolveSettings{});
    EXPECT_TRUE(r.status.ok()) << r.status.message();
    const AssetLevel& lv = asset_.level(config_.level);
    const std::uint32_t v = lv.handle_vertices[asset_.handle_first_vertex(static_cast<std::uint32_t>(soft_))];
    return (instance->coarse_positions()[v] - t.point).norm() / lv.model.bbox_diagonal();
  }

  std::vector<std::byte> bytes_;
  Asset asset_;
  InstanceConfig config_;
  std::int32_t soft_ = -1, hard_ = -1;
};

bool same_pose(const Instance& a, const Instance& b) {
  return std::memcmp(a.coarse_positions().data(), b.coarse_positions().data(), a.coarse_positions().size_bytes()) ==
             0 &&
         std::memcmp(a.alpha().data(), b.alpha().data(), a.alpha().size_bytes()) == 0;
}

TEST_F(SoftTargets, AHeavierWeightPullsTheHandleNearerItsTarget) {
  const double off = miss(0.0), light = miss(10.0), medium = miss(1e3), heavy = miss(1e6);
  EXPECT_GT(off, 0.03);  // off: the hoof stays near where the shell wants it
  EXPECT_LT(light, off);
  EXPECT_LT(medium, light);
  EXPECT_LT(heavy, medium);
  EXPECT_LT(heavy, 1e-3);  // nearly hard
  std::printf("[ soft ] miss in diagonals: w=0 %.4f, 10 %.4f, 1e3 %.4f, 1e6 %.2e\n", off, light, medium, heavy);
}

TEST_F(SoftTargets, WeightZeroIsOff) {
  // Two different targets at weight 0 give the same pose, bit for bit.
  auto a = make(), b = make();
  HandleTarget t = lifted(0.0);
  ASSERT_TRUE(a->set_targets({&t, 1}).ok());
  t.point += Vec3(1, 2, 3);
  ASSERT_TRUE(b->set_targets({&t, 1}).ok());
  for (int f = 0; f < 5; ++f) {
    ASSERT_TRUE(a->solve(frame_settings()).status.ok());
    ASSERT_TRUE(b->solve(frame_settings()).status.ok());
    EXPECT_TRUE(same_pose(*a, *b)) << "frame " << f;
  }
}

TEST_F(SoftTargets, BadWeightsAreRefusedBeforeAnythingChanges) {
  auto a = make(), b = make();
  const HandleTarget good = lifted(100.0);
  ASSERT_TRUE(a->set_targets({&good, 1}).ok());
  ASSERT_TRUE(b->set_targets({&good, 1}).ok());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Bad {
    HandleTarget target;
    ErrorCode code;
  };
  std::vector<Bad> bad;
  HandleTarget moved = lifted(100.0);
  moved.point += Vec3(0.1, 0, 0);
  for (const auto& [w, code] : {std::pair{nan, ErrorCode::kNonFiniteInput}, std::pair{-1.0, ErrorCode::kInvalidArgument},
                                std::pair{HandleTarget::kHard, ErrorCode::kInvalidArgument},
                                std::pair{2 * Solver::kMaxSoftWeight, ErrorCode::kOutOfReach}}) {
    HandleTarget t = moved;
    t.weight = w;
    bad.push_back({t, code});
  }
  HandleTarget on_hard;
  on_hard.handle = hard_;
  on_hard.point = Vec3::Zero();
  on_hard.weight = 5.0;  // a weight on a hard handle
  bad.push_back({on_hard, ErrorCode::kInvalidArgument});
  for (std::size_t i = 0; i < bad.size(); ++i) {
    // In a batch after a good target: nothing of the batch is applied.
    const HandleTarget batch[2] = {moved, bad[i].target};
    const Status s = a->set_targets(batch);
    EXPECT_EQ(s.code(), bad[i].code) << "case " << i << ": " << s.message();
    FrameJob job;
    job.instance = a.get();
    job.targets = batch;
    EXPECT_EQ(job.run().code(), bad[i].code) << "case " << i;
    ASSERT_TRUE(a->solve(frame_settings()).status.ok());
    ASSERT_TRUE(b->solve(frame_settings()).status.ok());
    EXPECT_TRUE(same_pose(*a, *b)) << "case " << i;
  }
}

TEST_F(SoftTargets, TheRootTargetHoldsTheHandleWhereTheCharacterTransformPutsItsRest) {
  // Under any root transform, the root target of a soft handle with a large
  // weight keeps that handle at its rest pose in model space.
  auto a = make();
  Eigen::Isometry3d root = Eigen::Isometry3d::Identity();
  root.translate(Vec3(-4, 1, 2));
  root.rotate(Eigen::AngleAxisd(-1.1, Vec3::UnitY()));
  ASSERT_TRUE(a->set_root_transform(root).ok());
  std::vector<HandleTarget> targets = {a->root_target(soft_, 1e8)};
  // The other hooves lifted, so the shell alone would move the soft one.
  const AssetLevel& lv = asset_.level(config_.level);
  for (const char* name : {"foot_fr", "foot_bl", "foot_br"}) {
    HandleTarget t;
    t.handle = asset_.find_handle(name);
    const std::uint32_t v = lv.handle_vertices[asset_.handle_first_vertex(static_cast<std::uint32_t>(t.handle))];
    t.point = root * (lv.model.rest_positions()[v] + Vec3(0, 0.05 * lv.model.bbox_diagonal(), 0));
    targets.push_back(t);
  }
  ASSERT_TRUE(a->set_targets(targets).ok());
  ASSERT_TRUE(a->solve(SolveSettings{}).status.ok());
  const std::uint32_t v = lv.handle_vertices[asset_.handle_first_vertex(static_cast<std::uint32_t>(soft_))];
  EXPECT_LT((a->coarse_positions()[v] - lv.model.rest_positions()[v]).norm(), 1e-4 * lv.model.bbox_diagonal());
  // On a hard handle it is refused like any weighted target.
  const HandleTarget on_hard = a->root_target(hard_, 10.0);
  EXPECT_EQ(a->set_targets({&on_hard, 1}).code(), ErrorCode::kInvalidArgument);
}

TEST_F(SoftTargets, CreateRefusesSoftHandlesThatCannotBe) {
  std::unique_ptr<Instance> out;
  InstanceConfig c = config_;
  const std::int32_t missing = static_cast<std::int32_t>(asset_.handle_count());
  c.soft_handles = std::span<const std::int32_t>(&missing, 1);
  EXPECT_EQ(Instance::create(asset_, c, &out).code(), ErrorCode::kInvalidArgument);
  EXPECT_EQ(out, nullptr);
}

TEST_F(SoftTargets, SoftTargetsFollowTheRootTransformAndCarryToFinerLevels) {
  if (asset_.level_count() < 2) GTEST_SKIP() << "one level";
  // World-space targets: the same pose in model space under any root transform.
  auto a = make(), b = make();
  Eigen::Isometry3d root = Eigen::Isometry3d::Identity();
  root.translate(Vec3(3, 0, -2));
  root.rotate(Eigen::AngleAxisd(0.7, Vec3::UnitY()));
  ASSERT_TRUE(b->set_root_transform(root).ok());
  HandleTarget t = lifted(1e3);
  ASSERT_TRUE(a->set_targets({&t, 1}).ok());
  t.point = root * t.point;
  ASSERT_TRUE(b->set_targets({&t, 1}).ok());
  const SolveResult ra = a->solve(SolveSettings{}), rb = b->solve(SolveSettings{});
  ASSERT_TRUE(ra.status.ok() && rb.status.ok());
  EXPECT_NEAR(ra.energy, rb.energy, 1e-9 * std::max(1.0, ra.energy));
  // start_from carries the soft target and its weight one level finer.
  InstanceConfig finer = config_;
  finer.level = config_.level - 1;
  std::unique_ptr<Instance> fine;
  ASSERT_TRUE(Instance::create(asset_, finer, &fine).ok());
  ASSERT_TRUE(fine->start_from(*a).ok());
  const SolveResult rf = fine->solve(SolveSettings{});
  ASSERT_TRUE(rf.status.ok());
  EXPECT_GT(rf.soft_energy, 0.0);
}

#endif  // SHELLIK_CONTENT_DIR

}  // namespace
}  // namespace shellik

// Soak test (issue 14): the build's creature, 10k frames of adversarial
// targets (jumps, stretch, collapse, NaN/Inf, huge values, bad settings),
// each block followed by reachable targets. Asserts:
//   - no accepted frame gives a non-finite output (coarse pose, α, frames,
//     render positions and normals);
//   - every refused call leaves the instance bit-identical: a twin instance
//     that gets only the accepted calls matches it bit for bit after every call;
//   - recovery without reset(): within 30 frames of reachable targets at one
//     iteration per frame, the pose is within 1% of the bbox diagonal of a
//     cold solve (a fresh instance) for the same targets.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "shellik/asset.h"
#include "shellik/frame_job.h"
#include "shellik/instance.h"

namespace shellik {
namespace {

#ifdef SHELLIK_CONTENT_DIR

// A small deterministic generator (the same sequence on every standard library).
struct Rng {
  std::uint64_t s = 0x9e3779b97f4a7c15ull;
  std::uint64_t next() {
    s ^= s << 13;
    s ^= s >> 7;
    s ^= s << 17;
    return s;
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
  double symmetric() { return 2.0 * uniform() - 1.0; }                        // [-1, 1)
  Vec3 vec() { return Vec3(symmetric(), symmetric(), symmetric()); }
  std::uint64_t below(std::uint64_t n) { return next() % n; }
};

template <typename T>
bool same_bits(std::span<const T> a, std::span<const T> b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size_bytes()) == 0);
}

bool same_state(const Instance& a, const Instance& b) {
  return same_bits(a.coarse_positions(), b.coarse_positions()) && same_bits(a.alpha(), b.alpha()) &&
         same_bits(a.alpha_float(), b.alpha_float()) && same_bits(a.frames(), b.frames());
}

bool all_finite_state(const Instance& a) {
  for (const Vec3& p : a.coarse_positions())
    if (!p.allFinite()) return false;
  for (double x : a.alpha())
    if (!std::isfinite(x)) return false;
  for (const CoarseFrame& f : a.frames())
    for (int c = 0; c < 4; ++c)
      if (!std::isfinite(f.rotation[c]) || !std::isfinite(f.translation[c])) return false;
  return true;
}

bool all_finite(std::span<const Float3> v) {
  return std::all_of(v.begin(), v.end(),
                     [](const Float3& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); });
}

double max_distance(std::span<const Vec3> a, std::span<const Vec3> b) {
  double worst = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, (a[i] - b[i]).norm());
  return worst;
}

class Soak : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::filesystem::path path = std::filesystem::path(SHELLIK_CONTENT_DIR) / "creature.shk";
    if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not built (the shellik_content_assets target makes it)";
    std::ifstream in(path, std::ios::binary);
    const std::vector<char> text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    bytes_.resize(text.size());
    std::memcpy(bytes_.data(), text.data(), text.size());
    const Status s = Asset::open(bytes_, &asset_);
    ASSERT_TRUE(s.ok()) << s.message();
    config_.level = asset_.level_count() - 1;  // the coarsest level, as the attack ran
    level_ = &asset_.level(config_.level);
    diagonal_ = level_->model.bbox_diagonal();
    for (std::uint32_t h = 0; h < asset_.handle_count(); ++h)
      if (asset_.handle_kind(h) != asset::HandleKind::kFrozen) movable_.push_back(h);
    ASSERT_FALSE(movable_.empty());
    ASSERT_GT(asset_.example_count(), 0u);
  }

  // The centroid of handle h's coarse vertices in example `example` (-1: rest).
  Vec3 centroid(std::uint32_t h, std::int32_t example) const {
    const auto pose = example < 0 ? level_->model.rest_positions() : level_->model.example_positions(example);
    const std::uint32_t first = asset_.handle_first_vertex(h);
    const std::size_t count = asset_.handle_shell_vertices(h).size();
    Vec3 c = Vec3::Zero();
    for (std::size_t e = first; e < first + count; ++e) c += pose[level_->handle_vertices[e]];
    return c / static_cast<double>(count);
  }

  // Reachable targets: every movable handle where example `example` (-1: rest) has it.
  std::vector<HandleTarget> reachable(std::int32_t example) const {
    std::vector<HandleTarget> t;
    for (std::uint32_t h : movable_) {
      HandleTarget target;
      target.handle = static_cast<std::int32_t>(h);
      target.point = centroid(h, example);
      t.push_back(target);
    }
    return t;
  }

  std::vector<std::byte> bytes_;
  Asset asset_;
  InstanceConfig config_;
  const AssetLevel* level_ = nullptr;
  double diagonal_ = 0.0;
  std::vector<std::uint32_t> movable_;
};

TEST_F(Soak, AdversarialTargetsThenReachableOnesRecoverWithoutReset) {
  std::unique_ptr<Instance> soak, twin;
  ASSERT_TRUE(Instance::create(asset_, config_, &soak).ok());
  ASSERT_TRUE(Instance::create(asset_, config_, &twin).ok());
  const std::size_t nr = asset_.render_vertex_count();
  std::vector<Float3> positions(nr), normals(nr), twin_positions(nr), twin_normals(nr);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();

  // The cold solves the recovery is measured against: a fresh instance per target set.
  std::vector<std::vector<HandleTarget>> goals;
  std::vector<std::vector<Vec3>> cold;
  for (std::int32_t e = -2; e < static_cast<std::int32_t>(asset_.example_count()); ++e) {
    if (e == -2) {  // halfway between rest and the first example: no example's own targets
      std::vector<HandleTarget> half = reachable(-1);
      const std::vector<HandleTarget> first = reachable(0);
      for (std::size_t i = 0; i < half.size(); ++i) half[i].point = 0.5 * (half[i].point + first[i].point);
      goals.push_back(half);
    } else {
      goals.push_back(reachable(e));
    }
    std::unique_ptr<Instance> fresh;
    ASSERT_TRUE(Instance::create(asset_, config_, &fresh).ok());
    ASSERT_TRUE(fresh->set_targets(goals.back()).ok());
    const SolveResult r = fresh->solve(SolveSettings{});
    ASSERT_TRUE(r.status.ok()) << r.status.message();
    cold.emplace_back(fresh->coarse_positions().begin(), fresh->coarse_positions().end());
  }

  Rng rng;
  std::vector<HandleTarget> targets;
  int accepted = 0, refused = 0, refused_far = 0, refused_nonfinite = 0, refused_settings = 0, restarted = 0;
  int worst_recovery_frames = 0;
  double worst_recovery_error = 0.0;
  std::uint64_t frame = 0;

  // One frame on the soak instance; the twin gets it only when it was accepted.
  auto play = [&](std::span<const HandleTarget> t, const SolveSettings& settings) {
    FrameJob job;
    job.instance = soak.get();
    job.targets = t;
    job.settings = settings;
    job.positions = positions;
    job.normals = normals;
    const Status s = job.run();
    ++frame;
    if (s.ok()) {
      ++accepted;
      if (job.result.restarted) ++restarted;
      FrameJob twin_job = job;
      twin_job.instance = twin.get();
      twin_job.positions = twin_positions;
      twin_job.normals = twin_normals;
      EXPECT_TRUE(twin_job.run().ok()) << "frame " << frame;
      EXPECT_TRUE(all_finite(positions) && all_finite(normals)) << "frame " << frame << ": non-finite render output";
      EXPECT_TRUE(all_finite_state(*soak)) << "frame " << frame << ": non-finite state";
    } else {
      ++refused;
      EXPECT_NE(std::string(s.message()), "");
      if (s.code() == ErrorCode::kNonFiniteInput) ++refused_nonfinite;
      if (std::string(s.message()).find("bbox diagonals") != std::string::npos) ++refused_far;
      if (std::string(s.message()).find("solve settings") != std::string::npos) ++refused_settings;
    }
    EXPECT_TRUE(same_state(*soak, *twin)) << "frame " << frame << ": a refused call changed the state ("
                                          << s.message() << ")";
    return s.ok();
  };

  // Reachable targets after a block: 30 frames at one iteration each, no reset().
  auto recover = [&](const char* after) {
    const std::size_t g = rng.below(goals.size());
    int frames_needed = -1;
    double error = 0.0;
    for (int f = 1; f <= 30; ++f) {
      ASSERT_TRUE(play(goals[g], frame_settings()));
      error = max_distance(soak->coarse_positions(), cold[g]);
      if (error < 0.01 * diagonal_) {
        frames_needed = f;
        break;
      }
    }
    EXPECT_GE(frames_needed, 1) << "after " << after << " (frame " << frame << "), target set " << g
                                << ": still " << error / diagonal_ << " diagonals from the cold solve after 30 frames";
    worst_recovery_frames = std::max(worst_recovery_frames, frames_needed < 0 ? 31 : frames_needed);
    worst_recovery_error = std::max(worst_recovery_error, error);
  };

  auto base = [&]() { return goals[rng.below(goals.size())]; };
  const char* kinds[] = {"jumps", "stretch", "collapse", "non-finite", "huge", "bad settings", "mixed"};
  const int kBlocks = 50, kFramesPerBlock = 200;  // 10,000 adversarial frames
  for (int block = 0; block < kBlocks; ++block) {
    const int kind = block % 7;
    for (int f = 0; f < kFramesPerBlock; ++f) {
      targets = base();
      SolveSettings settings = frame_settings(1 + static_cast<std::int32_t>(rng.below(3) == 0 ? rng.below(8) : 0));
      const int k = kind == 6 ? static_cast<int>(rng.below(6)) : kind;
      switch (k) {
        case 0:  // jumps of up to 10 diagonals, every handle its own way
          for (HandleTarget& t : targets) t.point += 10.0 * diagonal_ * rng.vec();
          break;
        case 1: {  // limbs stretched up to 5x from the body's centre, or pulled through it
          const Vec3 centre = level_->model.rest_positions()[0];
          const double s = rng.uniform() < 0.5 ? 1.0 + 4.0 * rng.uniform() : -2.0 * rng.uniform();
          for (HandleTarget& t : targets) t.point = centre + s * (t.point - centre);
          break;
        }
        case 2: {  // every handle at one point (or squashed flat)
          const Vec3 p = targets[rng.below(targets.size())].point;
          const bool flat = rng.uniform() < 0.3;
          for (HandleTarget& t : targets) {
            if (flat) t.point.y() = p.y();
            else t.point = p;
          }
          break;
        }
        case 3: {  // NaN and Inf in points and transforms: refused
          HandleTarget& t = targets[rng.below(targets.size())];
          const double bad = rng.uniform() < 0.5 ? nan : (rng.uniform() < 0.5 ? inf : -inf);
          if (rng.uniform() < 0.5) {
            t.point[static_cast<Eigen::Index>(rng.below(3))] = bad;
          } else {
            t.kind = HandleTarget::Kind::kTransform;
            t.transform(static_cast<Eigen::Index>(rng.below(3)), static_cast<Eigen::Index>(rng.below(4))) = bad;
          }
          break;
        }
        case 4: {  // huge values: 1e1 to 1e30 diagonals (within 1000 accepted, beyond refused)
          const double scale = std::pow(10.0, 1.0 + 29.0 * rng.uniform()) * diagonal_;
          HandleTarget& t = targets[rng.below(targets.size())];
          if (rng.uniform() < 0.7) {
            t.point += scale * rng.vec();
          } else {
            t.kind = HandleTarget::Kind::kTransform;
            t.transform.leftCols<3>() *= std::pow(10.0, 6.0 * rng.uniform());  // scaled transforms
            t.transform.col(3) = scale * rng.vec();
          }
          break;
        }
        case 5: {  // good targets with a bad setting: refused, the targets must not leak
          for (HandleTarget& t : targets) t.point += 2.0 * diagonal_ * rng.vec();
          const double bad = rng.uniform() < 0.5 ? nan : -1.0;
          switch (rng.below(4)) {
            case 0: settings.stretch_stiffness = bad; break;
            case 1: settings.blend_ridge = bad; break;
            case 2: settings.placement_anchor = bad; break;
            default: settings.substeps = 0; break;
          }
          break;
        }
        default: break;
      }
      // Some frames move only a few handles (or none): a leaked target of a
      // refused call would then survive into the next accepted frame.
      if (rng.below(4) == 0) targets.resize(rng.below(targets.size()));
      // A few refused calls outside FrameJob too: set_targets with a bad handle
      // after good ones (nothing may be half applied).
      if (rng.below(50) == 0) {
        std::vector<HandleTarget> partial = targets;
        HandleTarget bad;
        bad.handle = static_cast<std::int32_t>(asset_.handle_count());
        partial.push_back(bad);
        EXPECT_FALSE(soak->set_targets(partial).ok());
        EXPECT_TRUE(same_state(*soak, *twin));
      }
      play(targets, settings);
    }
    recover(kinds[kind]);
  }
  // And finally every reachable target set in turn.
  for (std::size_t g = 0; g < goals.size(); ++g) recover("the whole soak");

  std::printf("[ soak ] creature level %u (%d coarse vertices): %llu frames, %d accepted (%d restarted), %d refused "
              "(%d non-finite, %d too far, %d bad settings); recovery: worst %d frames, worst end error %.2e "
              "diagonals\n",
              config_.level, level_->model.vertex_count(), static_cast<unsigned long long>(frame), accepted, restarted,
              refused, refused_nonfinite, refused_far, refused_settings, worst_recovery_frames,
              worst_recovery_error / diagonal_);
  EXPECT_GT(refused_far, 0);
  EXPECT_GT(refused_nonfinite, 0);
  EXPECT_GT(refused_settings, 0);
  EXPECT_GT(accepted, refused);
}

// The bound itself: just inside 1000 diagonals is accepted, just outside refused, and
// Solver::solve makes the same test for callers that drive it directly.
TEST_F(Soak, TargetsBeyondTheReachBoundAreRefusedWithStateUnchanged) {
  std::unique_ptr<Instance> a, b;
  ASSERT_TRUE(Instance::create(asset_, config_, &a).ok());
  ASSERT_TRUE(Instance::create(asset_, config_, &b).ok());
  const auto rest = level_->model.rest_positions();
  Vec3 lo = rest[0], hi = rest[0];
  for (const Vec3& p : rest) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Vec3 centre = 0.5 * (lo + hi);
  const std::uint32_t h = movable_[0];
  // A point target moves the handle rigidly: its farthest vertex from the
  // handle's centroid sets how far the centroid may go.
  double spread = 0.0;
  for (std::size_t e = asset_.handle_first_vertex(h); e < asset_.handle_first_vertex(h) + asset_.handle_shell_vertices(h).size(); ++e)
    spread = std::max(spread, (rest[level_->handle_vertices[e]] - centroid(h, -1)).norm());
  const double reach = Solver::kMaxTargetDiagonals * diagonal_;
  HandleTarget t;
  t.handle = static_cast<std::int32_t>(h);
  t.point = centre + Vec3(reach + spread + 1e-6 * reach, 0, 0);
  const Status far = a->set_targets({&t, 1});
  EXPECT_EQ(far.code(), ErrorCode::kOutOfReach);
  EXPECT_NE(std::string(far.message()).find("bbox diagonals"), std::string::npos) << far.message();
  ASSERT_TRUE(a->solve(frame_settings()).status.ok());
  ASSERT_TRUE(b->solve(frame_settings()).status.ok());
  EXPECT_TRUE(same_state(*a, *b));
  t.point = centre + Vec3(reach - spread - 1e-6 * reach, 0, 0);
  EXPECT_TRUE(a->set_targets({&t, 1}).ok());
  t.point = Vec3(1e30, 0, 0);
  EXPECT_FALSE(a->validate_targets({&t, 1}).ok());

  // The solver directly.
  std::unique_ptr<Solver> solver;
  SolverConfig sc;
  std::vector<std::int32_t> hard;
  for (std::size_t e = 0; e < level_->handle_vertices.size(); ++e) {
    const auto v = static_cast<std::int32_t>(level_->handle_vertices[e]);
    if (std::find(hard.begin(), hard.end(), v) == hard.end()) hard.push_back(v);
  }
  sc.hard_handles = hard;
  sc.solve_alpha = true;
  ASSERT_TRUE(Solver::create(level_->model, sc, &solver).ok());
  std::vector<Vec3> ht;
  for (std::int32_t v : hard) ht.push_back(rest[static_cast<std::size_t>(v)]);
  SolveInput input;
  input.handle_targets = ht;
  ASSERT_TRUE(solver->solve(input, frame_settings()).status.ok());
  const std::vector<Vec3> before(solver->positions().begin(), solver->positions().end());
  const std::vector<double> alpha_before(solver->alpha().begin(), solver->alpha().end());
  ht[0] = Vec3(1e30, 0, 0);
  const SolveResult r = solver->solve(input, frame_settings());
  EXPECT_EQ(r.status.code(), ErrorCode::kOutOfReach);
  EXPECT_NE(std::string(r.status.message()).find("bbox diagonals"), std::string::npos) << r.status.message();
  EXPECT_TRUE(same_bits<Vec3>(before, solver->positions()));
  EXPECT_TRUE(same_bits<double>(alpha_before, solver->alpha()));
}

// Issue 22: every refusal comes before the commit. Example weights above
// float range or beyond their reach, settings past their bounds (substeps =
// INT_MAX took 62 hours, an anchor of 1e300 overflowed), bad soft weights:
// each refused call leaves the next frame bit-identical to a twin's.
TEST_F(Soak, RefusalsOfWeightsAndSettingsLeaveTheNextFrameIdentical) {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  const std::size_t k = asset_.example_count();
  // Fixed α.
  InstanceConfig fixed = config_;
  fixed.solve_alpha = false;
  std::unique_ptr<Instance> a, b;
  ASSERT_TRUE(Instance::create(asset_, fixed, &a).ok());
  ASSERT_TRUE(Instance::create(asset_, fixed, &b).ok());
  std::vector<double> alpha(k, 0.0), bad;
  alpha[0] = 0.6;
  auto next_frame_same = [&](Instance& x, Instance& y, std::span<const double> w) {
    EXPECT_TRUE(x.solve(frame_settings(), w).status.ok());
    EXPECT_TRUE(y.solve(frame_settings(), w).status.ok());
    return same_state(x, y);
  };
  ASSERT_TRUE(next_frame_same(*a, *b, alpha));
  for (const double w : {1e39, 1e300, -1e300, 1000.5, 1e6}) {
    bad = alpha;
    bad[0] = w;
    const SolveResult r = a->solve(frame_settings(), bad);
    EXPECT_EQ(r.status.code(), ErrorCode::kOutOfReach) << w << ": " << r.status.message();
    EXPECT_NE(std::string(r.status.message()).find("example weight"), std::string::npos);
    EXPECT_TRUE(next_frame_same(*a, *b, alpha)) << "after α = " << w;
  }
  bad = alpha;
  bad[0] = 999.0;  // within the reach: accepted
  EXPECT_TRUE(a->validate_solve(frame_settings(), bad).ok());
  // Settings past their bounds, on an example-driven pair.
  std::unique_ptr<Instance> c, d;
  ASSERT_TRUE(Instance::create(asset_, config_, &c).ok());
  ASSERT_TRUE(Instance::create(asset_, config_, &d).ok());
  ASSERT_TRUE(c->set_targets(reachable(0)).ok());
  ASSERT_TRUE(d->set_targets(reachable(0)).ok());
  ASSERT_TRUE(next_frame_same(*c, *d, {}));
  std::vector<SolveSettings> refused;
  auto with = [&](auto change) {
    SolveSettings s = frame_settings();
    change(s);
    refused.push_back(s);
  };
  with([](SolveSettings& s) { s.placement_anchor = 1e300; });
  with([](SolveSettings& s) { s.placement_anchor = 2 * SolveSettings::kMaxStiffness; });
  with([](SolveSettings& s) { s.stretch_stiffness = 1e300; });
  with([](SolveSettings& s) { s.alpha_regularization = 1e300; });
  with([](SolveSettings& s) { s.initial_damping = 1e300; });
  with([](SolveSettings& s) { s.blend_ridge = 1e300; });
  with([](SolveSettings& s) { s.energy_tolerance = 2.0; });
  with([](SolveSettings& s) { s.substeps = std::numeric_limits<std::int32_t>::max(); });
  with([](SolveSettings& s) { s.substeps = SolveSettings::kMaxSubsteps + 1; });
  with([](SolveSettings& s) { s.max_iterations = SolveSettings::kMaxIterations + 1; });
  with([](SolveSettings& s) { s.max_cg_iterations = std::numeric_limits<std::int32_t>::max(); });
  with([](SolveSettings& s) { s.refactor_interval = std::numeric_limits<std::int32_t>::max(); });
  with([](SolveSettings& s) { s.max_step_expansions = 1000; });
  with([](SolveSettings& s) { s.shadow_interval = -1; });
  with([](SolveSettings& s) { s.shadow_interval = SolveSettings::kMaxShadowInterval + 1; });
  with([](SolveSettings& s) { s.shadow_iterations = 0; });
  with([](SolveSettings& s) { s.shadow_lifetime = 0; });
  with([&](SolveSettings& s) { s.cg_tolerance = inf; });
  with([&](SolveSettings& s) { s.min_damping = nan; });
  for (std::size_t i = 0; i < refused.size(); ++i) {
    FrameJob job;
    job.instance = c.get();
    job.settings = refused[i];
    job.targets = {};
    EXPECT_FALSE(job.run().ok()) << "setting " << i;
    EXPECT_NE(std::string(job.result.status.message()).find("solve settings"), std::string::npos)
        << job.result.status.message();
    EXPECT_TRUE(next_frame_same(*c, *d, {})) << "after setting " << i;
  }
}

// A FrameJob refused for a bad setting leaks nothing: its targets are not
// committed (the issue: they used to reach the next frame).
TEST_F(Soak, RefusedFrameJobLeavesTheTargetsUncommitted) {
  std::unique_ptr<Instance> a, b;
  ASSERT_TRUE(Instance::create(asset_, config_, &a).ok());
  ASSERT_TRUE(Instance::create(asset_, config_, &b).ok());
  std::vector<HandleTarget> targets = reachable(0);
  FrameJob job;
  job.instance = a.get();
  job.targets = targets;
  job.settings.stretch_stiffness = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(job.run().ok());
  job.settings = frame_settings();
  job.targets = {};
  ASSERT_TRUE(job.run().ok());  // solves for whatever targets are set: rest, if nothing leaked
  FrameJob twin;
  twin.instance = b.get();
  ASSERT_TRUE(twin.run().ok());
  EXPECT_TRUE(same_state(*a, *b));
}

// The CPU upsampler never returns ok with a non-finite output: finite frames
// far apart (1e20) overflow the normals' float cross products, and nearer
// float's limit the positions themselves.
TEST_F(Soak, UpsamplerRefusesOutputsThatOverflow) {
  std::unique_ptr<Instance> a;
  ASSERT_TRUE(Instance::create(asset_, config_, &a).ok());
  ASSERT_TRUE(a->solve(frame_settings()).status.ok());
  const std::size_t nr = asset_.render_vertex_count();
  std::vector<Float3> positions(nr), normals(nr), scratch(asset_.shell_vertex_count());
  std::vector<CoarseFrame> frames(a->frames().begin(), a->frames().end());
  UpsampleJob job;
  job.data = &level_->upsample;
  job.alpha = a->alpha_float();
  job.shell_scratch = scratch;
  job.positions = positions;
  job.normals = normals;
  job.frames = frames;
  ASSERT_TRUE(job.run().ok());
  EXPECT_TRUE(all_finite(positions) && all_finite(normals));
  // Frames 1e20 apart: finite positions, overflowing normals.
  for (std::size_t j = 0; j < frames.size(); ++j)
    for (int c = 0; c < 3; ++c)
      frames[j].translation[c] = 1e20f * (a->frames()[j].translation[c] + static_cast<float>(j % 7));
  Status s = job.run();
  EXPECT_EQ(s.code(), ErrorCode::kNumericalFailure) << s.message();
  EXPECT_NE(std::string(s.message()).find("render vertex"), std::string::npos) << s.message();
  job.normals = {};  // the positions alone are finite: accepted
  EXPECT_TRUE(job.run().ok());
  EXPECT_TRUE(all_finite(positions));
  // Detail near float's limit at α = 2: the positions themselves overflow.
  job.frames = a->frames();
  job.normals = normals;
  UpsampleData data = level_->upsample;
  std::vector<Float4> detail(data.detail.size(), Float4{3e38f, 3e38f, 3e38f, 0.0f});
  data.detail = detail;
  std::vector<float> alpha(data.example_count, 2.0f);
  job.data = &data;
  job.alpha = alpha;
  s = job.run();
  EXPECT_EQ(s.code(), ErrorCode::kNumericalFailure) << s.message();
  EXPECT_NE(std::string(s.message()).find("shell vertex"), std::string::npos) << s.message();
  EXPECT_EQ(job.run_shell_pass().code(), ErrorCode::kNumericalFailure);
}

#endif  // SHELLIK_CONTENT_DIR

}  // namespace
}  // namespace shellik

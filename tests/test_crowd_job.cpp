// CrowdJob (issue 24): a crowd of one asset as ranges for an engine's job
// system. Each member's frame is exactly its FrameJob's, whichever split and
// thread runs it; a lower update rate carries members untouched; a refused
// member changes nothing, in it or in the others; nothing is allocated per
// frame. Also the C interface (shk_crowd_*). On the build's creature.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <memory>
#include <thread>
#include <vector>

#include "allocation_counter.h"
#include "shellik/asset.h"
#include "shellik/crowd_job.h"
#include "shellik/frame_job.h"
#include "shellik/shellik_c.h"

namespace shellik {
namespace {

#ifdef SHELLIK_CONTENT_DIR

constexpr int kCrowd = 6;

class Crowd : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::filesystem::path path = std::filesystem::path(SHELLIK_CONTENT_DIR) / "creature.shk";
    if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not built";
    std::ifstream in(path, std::ios::binary);
    const std::vector<char> text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    bytes_.resize(text.size());
    std::memcpy(bytes_.data(), text.data(), text.size());
    ASSERT_TRUE(Asset::open(bytes_, &asset_).ok());
    for (const char* name : {"foot_fl", "foot_fr", "foot_bl", "foot_br"}) {
      feet_.push_back(asset_.find_handle(name));
      ASSERT_GE(feet_.back(), 0) << name;
    }
    config_.level = asset_.level_count() - 1;
  }

  std::unique_ptr<Instance> make(std::uint32_t level) const {
    InstanceConfig config = config_;
    config.level = level;
    std::unique_ptr<Instance> out;
    EXPECT_TRUE(Instance::create(asset_, config, &out).ok());
    return out;
  }
  std::unique_ptr<Instance> make() const { return make(config_.level); }

  // Character c's feet at frame f: each foot a small circle, each character
  // at its own phase.
  std::vector<HandleTarget> targets(int c, int f) const {
    const AssetLevel& lv = asset_.level(config_.level);
    const double r = 0.04 * lv.model.bbox_diagonal();
    std::vector<HandleTarget> out;
    for (std::size_t h = 0; h < feet_.size(); ++h) {
      const auto handle = static_cast<std::uint32_t>(feet_[h]);
      Vec3 centre = Vec3::Zero();
      const std::size_t first = asset_.handle_first_vertex(handle), n = asset_.handle_shell_vertices(handle).size();
      for (std::size_t e = first; e < first + n; ++e) centre += lv.model.rest_positions()[lv.handle_vertices[e]];
      centre /= static_cast<double>(n);
      const double a = 0.3 * f + 0.9 * c + 1.57 * static_cast<double>(h);
      HandleTarget t;
      t.handle = feet_[h];
      t.point = centre + r * Vec3(0, 1 + std::sin(a), std::cos(a));
      out.push_back(t);
    }
    return out;
  }

  double expect_twins(std::uint32_t per_range, bool two_threads, const SolveSettings& settings, int frames);

  std::vector<std::byte> bytes_;
  Asset asset_;
  InstanceConfig config_;
  std::vector<std::int32_t> feet_;
};

// `frames` crowd frames split into ranges of `per_range` members, on one
// thread or two; every member must get the bits of its own FrameJob on a
// twin instance. Returns the largest inertia energy of any member's frame.
double Crowd::expect_twins(std::uint32_t per_range, bool two_threads, const SolveSettings& settings, int frames) {
  const std::size_t n = asset_.render_vertex_count();
  std::vector<std::unique_ptr<Instance>> crowd, twins;
  std::vector<std::vector<Float3>> positions(kCrowd, std::vector<Float3>(n)), normals = positions;
  std::vector<std::vector<Float3>> twin_positions = positions, twin_normals = positions;
  std::vector<CrowdMember> members(kCrowd);
  for (int c = 0; c < kCrowd; ++c) {
    crowd.push_back(make());
    twins.push_back(make());
    members[static_cast<std::size_t>(c)].instance = crowd.back().get();
    members[static_cast<std::size_t>(c)].positions = positions[static_cast<std::size_t>(c)];
    members[static_cast<std::size_t>(c)].normals = normals[static_cast<std::size_t>(c)];
  }
  double inertia = 0.0;
  for (int f = 0; f < frames; ++f) {
    std::vector<std::vector<HandleTarget>> frame_targets;
    for (int c = 0; c < kCrowd; ++c) frame_targets.push_back(targets(c, f));
    for (int c = 0; c < kCrowd; ++c) members[static_cast<std::size_t>(c)].targets = frame_targets[static_cast<std::size_t>(c)];
    CrowdJob job;
    job.members = members;
    job.settings = settings;
    job.frame = static_cast<std::uint64_t>(f);
    job.members_per_range = per_range;
    EXPECT_TRUE(job.validate().ok());
    if (two_threads) {
      // Ranges claimed from the two ends by two threads, as a job system would.
      std::thread other([&] {
        for (std::uint32_t r = job.range_count(); r-- > job.range_count() / 2;) EXPECT_TRUE(job.run_range(r).ok());
      });
      for (std::uint32_t r = 0; r < job.range_count() / 2; ++r) EXPECT_TRUE(job.run_range(r).ok());
      other.join();
    } else {
      EXPECT_TRUE(job.run().ok());
    }
    for (int c = 0; c < kCrowd; ++c) {
      const auto k = static_cast<std::size_t>(c);
      FrameJob twin;
      twin.instance = twins[k].get();
      twin.targets = frame_targets[k];
      twin.settings = settings;
      twin.positions = twin_positions[k];
      twin.normals = twin_normals[k];
      EXPECT_TRUE(twin.run().ok());
      EXPECT_TRUE(members[k].solved);
      EXPECT_EQ(members[k].result.energy, twin.result.energy)
          << "member " << c << " frame " << f << ", " << per_range << " a range, threads " << (two_threads ? 2 : 1);
      EXPECT_EQ(0, std::memcmp(positions[k].data(), twin_positions[k].data(), n * sizeof(Float3)));
      EXPECT_EQ(0, std::memcmp(normals[k].data(), twin_normals[k].data(), n * sizeof(Float3)));
      inertia = std::max(inertia, members[k].result.inertia_energy);
    }
  }
  return inertia;
}

// The crowd, whatever its ranges and threads, gives each member the bits of
// its own FrameJob on a twin instance.
TEST_F(Crowd, EveryMemberGetsTheBitsOfItsOwnFrameJobWhateverTheSplitAndThreads) {
  for (std::uint32_t per_range : {1u, 2u, 4u})
    for (bool two_threads : {false, true}) expect_twins(per_range, two_threads, frame_settings(), 8);
}

// The dynamic mode (issue 25) in a crowd: each member's velocity is its
// own, and its frames are its FrameJob twin's bits, on one thread or two.
TEST_F(Crowd, DynamicMembersGetTheBitsOfTheirOwnFrameJob) {
  SolveSettings dynamic = frame_settings();
  dynamic.dynamics.mass = 1.0;
  dynamic.dynamics.time_step = 1.0 / 60.0;
  dynamic.dynamics.damping = 2.0;
  for (bool two_threads : {false, true})
    EXPECT_GT(expect_twins(2, two_threads, dynamic, 10), 0.0) << "the mass term never weighed anything";
}

// update_interval 2: each member solves on its phase's frames and is carried
// on the others: its instance, frames and buffers exactly as left.
TEST_F(Crowd, AMemberAtHalfRateIsCarriedUntouchedBetweenItsFrames) {
  const std::size_t n = asset_.render_vertex_count();
  std::vector<std::unique_ptr<Instance>> crowd;
  std::vector<std::vector<Float3>> positions(2, std::vector<Float3>(n));
  std::vector<CrowdMember> members(2);
  for (int c = 0; c < 2; ++c) {
    crowd.push_back(make());
    members[static_cast<std::size_t>(c)].instance = crowd.back().get();
    members[static_cast<std::size_t>(c)].positions = positions[static_cast<std::size_t>(c)];
    members[static_cast<std::size_t>(c)].update_interval = 2;
    members[static_cast<std::size_t>(c)].phase = static_cast<std::uint32_t>(c);
  }
  for (int f = 0; f < 6; ++f) {
    std::vector<std::vector<HandleTarget>> frame_targets{targets(0, f), targets(1, f)};
    for (int c = 0; c < 2; ++c) members[static_cast<std::size_t>(c)].targets = frame_targets[static_cast<std::size_t>(c)];
    const std::vector<std::vector<Float3>> before = positions;
    const std::vector<CoarseFrame> frames_before(crowd[0]->frames().begin(), crowd[0]->frames().end());
    CrowdJob job;
    job.members = members;
    job.frame = static_cast<std::uint64_t>(f);
    ASSERT_TRUE(job.run().ok());
    for (int c = 0; c < 2; ++c) {
      const auto k = static_cast<std::size_t>(c);
      const bool due = f % 2 == c;
      EXPECT_EQ(members[k].solved, due) << "member " << c << " frame " << f;
      const bool same = std::memcmp(positions[k].data(), before[k].data(), n * sizeof(Float3)) == 0;
      EXPECT_EQ(same, !due) << "member " << c << " frame " << f;
    }
    if (f % 2 == 1) {  // member 0 carried: its frames as they were
      ASSERT_EQ(crowd[0]->frames().size(), frames_before.size());
      EXPECT_EQ(0, std::memcmp(crowd[0]->frames().data(), frames_before.data(), frames_before.size() * sizeof(CoarseFrame)));
    }
  }
}

// In the dynamic mode a member at half rate steps two crowd frames at once:
// its frames are the bits of a FrameJob twin stepping 2 h on the same frames.
TEST_F(Crowd, AHalfRateDynamicMemberStepsTwoFramesOfTime) {
  const std::size_t n = asset_.render_vertex_count();
  auto member_instance = make(), twin = make();
  std::vector<Float3> positions(n), twin_positions(n);
  SolveSettings settings = frame_settings();
  settings.dynamics.mass = 1.0;
  settings.dynamics.time_step = 1.0 / 60.0;
  settings.dynamics.damping = 2.0;
  SolveSettings twice = settings;
  twice.dynamics.time_step = 2.0 / 60.0;
  std::vector<CrowdMember> members(1);
  members[0].instance = member_instance.get();
  members[0].positions = positions;
  members[0].update_interval = 2;
  double inertia = 0.0;
  for (int f = 0; f < 10; ++f) {
    const std::vector<HandleTarget> t = targets(0, f);
    members[0].targets = t;
    CrowdJob job;
    job.members = members;
    job.settings = settings;
    job.frame = static_cast<std::uint64_t>(f);
    ASSERT_TRUE(job.run().ok());
    if (f % 2 != 0) continue;
    FrameJob reference;
    reference.instance = twin.get();
    reference.targets = t;
    reference.settings = twice;
    reference.positions = twin_positions;
    ASSERT_TRUE(reference.run().ok());
    EXPECT_EQ(members[0].result.energy, reference.result.energy) << "frame " << f;
    EXPECT_EQ(0, std::memcmp(positions.data(), twin_positions.data(), n * sizeof(Float3))) << "frame " << f;
    inertia = std::max(inertia, members[0].result.inertia_energy);
  }
  EXPECT_GT(inertia, 0.0) << "the mass term never weighed anything";
}

// What validate() refuses, and a member whose targets are refused at run:
// it is left bit-identical and says why; the others run as their twins.
TEST_F(Crowd, RefusalsChangeNothingInTheRefusedMemberOrTheOthers) {
  auto a = make(), b = make(), finer = make(config_.level > 0 ? config_.level - 1 : config_.level);
  std::vector<CrowdMember> members(2);
  members[0].instance = a.get();
  members[1].instance = b.get();
  CrowdJob job;
  job.members = members;
  EXPECT_TRUE(job.validate().ok());
  members[1].instance = a.get();
  EXPECT_NE(std::string(job.validate().message()).find("share one instance"), std::string::npos);
  members[1].instance = nullptr;
  EXPECT_EQ(job.validate().code(), ErrorCode::kInvalidArgument);
  if (config_.level > 0) {
    members[1].instance = finer.get();
    EXPECT_NE(std::string(job.validate().message()).find("another asset or level"), std::string::npos);
  }
  members[1].instance = b.get();
  for (std::uint32_t bad : {0u, CrowdMember::kMaxUpdateInterval + 1}) {
    members[1].update_interval = bad;
    EXPECT_EQ(job.validate().code(), ErrorCode::kInvalidArgument) << bad;
  }
  members[1].update_interval = 1;
  std::vector<Float3> short_buffer(3);
  members[1].positions = short_buffer;
  EXPECT_EQ(job.validate().code(), ErrorCode::kInvalidArgument);
  members[1].positions = {};
  job.members_per_range = 0;
  EXPECT_EQ(job.validate().code(), ErrorCode::kInvalidArgument);
  job.members_per_range = 1;
  job.members = {};
  EXPECT_EQ(job.validate().code(), ErrorCode::kInvalidArgument);

  // A NaN target on member 0: refused there, member 1 solves as its twin.
  auto twin = make();
  job.members = members;
  std::vector<HandleTarget> bad_targets = targets(0, 1), good_targets = targets(1, 1);
  bad_targets[0].point.x() = std::numeric_limits<double>::quiet_NaN();
  members[0].targets = bad_targets;
  members[1].targets = good_targets;
  const std::vector<CoarseFrame> frames_before(a->frames().begin(), a->frames().end());
  const Status s = job.run();
  EXPECT_EQ(s.code(), ErrorCode::kNonFiniteInput) << s.message();
  EXPECT_EQ(members[0].result.status.code(), ErrorCode::kNonFiniteInput);
  EXPECT_EQ(0, std::memcmp(a->frames().data(), frames_before.data(), frames_before.size() * sizeof(CoarseFrame)));
  EXPECT_TRUE(members[1].result.status.ok());
  FrameJob reference;
  reference.instance = twin.get();
  reference.targets = good_targets;
  ASSERT_TRUE(reference.run().ok());
  EXPECT_EQ(members[1].result.energy, reference.result.energy);
}

// Past its first frame a crowd frame allocates nothing (operator new).
// A frame's cost by phase (SolveTimings, issue 32): every phase is counted
// once, so the solve's named phases fit inside its whole time, and each
// phase that ran shows.
TEST_F(Crowd, AFramesPhasesAreEachCountedOnceInsideTheWhole) {
  std::unique_ptr<Instance> instance = make();
  const std::size_t n = asset_.render_vertex_count();
  std::vector<Float3> positions(n), normals(n);
  for (int f = 0; f < 12; ++f) {
    const std::vector<HandleTarget> t = targets(0, f);
    FrameJob job;
    job.instance = instance.get();
    job.targets = t;
    job.positions = positions;
    job.normals = normals;
    ASSERT_TRUE(job.run().ok());
    const SolveTimings& p = job.result.timings;
    for (double ms : {p.start_ms, p.assembly_ms, p.factorization_ms, p.back_substitution_ms, p.line_search_ms,
                      p.shadow_ms, p.solve_ms, p.frame_fit_ms, p.upsample_ms})
      EXPECT_GE(ms, 0.0);
    const double named =
        p.start_ms + p.assembly_ms + p.factorization_ms + p.back_substitution_ms + p.line_search_ms + p.shadow_ms;
    EXPECT_LE(named, p.solve_ms * (1 + 1e-9) + 1e-6) << "frame " << f;
    // The default frame runs the restart test, one warm and one shadow
    // iteration, the frame fit and the upsampling.
    EXPECT_GT(p.start_ms, 0.0) << "frame " << f;
    EXPECT_GT(p.assembly_ms, 0.0) << "frame " << f;
    EXPECT_GT(p.factorization_ms, 0.0) << "frame " << f;
    EXPECT_GT(p.frame_fit_ms, 0.0) << "frame " << f;
    EXPECT_GT(p.upsample_ms, 0.0) << "frame " << f;
    EXPECT_EQ(p.factorizations, job.result.iterations + job.result.shadow_iterations) << "frame " << f;
  }
}

// The frame budget (frame_settings(iterations, tolerance), issue 32): a
// frame iterates until the warm solve converges or the cap is reached, says
// how many it took, and is deterministic (a twin plays the same bits).
TEST_F(Crowd, AFrameBudgetEndsWhenTheWarmSolveConvergesAndIsDeterministic) {
  std::unique_ptr<Instance> a = make(), b = make();
  const SolveSettings budget = frame_settings(8, 1e-3);
  int early = 0;
  for (int f = 0; f < 12; ++f) {
    const std::vector<HandleTarget> t = targets(0, f);
    FrameJob ja, jb;
    ja.instance = a.get();
    jb.instance = b.get();
    ja.targets = jb.targets = t;
    ja.settings = jb.settings = budget;
    ASSERT_TRUE(ja.run().ok());
    ASSERT_TRUE(jb.run().ok());
    const SolveResult& r = ja.result;
    EXPECT_GE(r.iterations, 1);
    EXPECT_LE(r.iterations, 8);
    if (r.iterations < 8) {
      EXPECT_TRUE(r.converged || r.stalled) << "frame " << f << " stopped at " << r.iterations;
      ++early;
    }
    EXPECT_FALSE(r.time_limited);
    EXPECT_EQ(r.iterations, jb.result.iterations);
    EXPECT_EQ(r.energy, jb.result.energy) << "frame " << f;
    EXPECT_TRUE(std::equal(a->coarse_positions().begin(), a->coarse_positions().end(), b->coarse_positions().begin()));
  }
  EXPECT_GT(early, 0);  // on moving targets the tolerance ends some frames early
}

// Staggered shadows (SolveSettings::shadow_phase, issue 32): with an
// interval of 4, a crowd of 8 steps 2 shadows a frame, each member every 4th
// frame, instead of all 8 every 4th frame; each member plays the bits of a
// FrameJob with its own phase.
TEST_F(Crowd, ShadowsAreStaggeredAcrossTheMembers) {
  constexpr int kMembers = 8;
  std::vector<std::unique_ptr<Instance>> crowd, twins;
  std::vector<CrowdMember> members(kMembers);
  for (int c = 0; c < kMembers; ++c) {
    crowd.push_back(make());
    twins.push_back(make());
    members[static_cast<std::size_t>(c)].instance = crowd.back().get();
  }
  SolveSettings settings = frame_settings();
  settings.shadow_interval = 4;
  std::vector<int> steps(kMembers, 0);
  for (int f = 0; f < 12; ++f) {
    std::vector<std::vector<HandleTarget>> t;
    for (int c = 0; c < kMembers; ++c) t.push_back(targets(c, f));
    for (int c = 0; c < kMembers; ++c) members[static_cast<std::size_t>(c)].targets = t[static_cast<std::size_t>(c)];
    CrowdJob job;
    job.members = members;
    job.settings = settings;
    job.frame = static_cast<std::uint64_t>(f);
    ASSERT_TRUE(job.run().ok());
    int stepped = 0;
    for (int c = 0; c < kMembers; ++c) {
      const auto k = static_cast<std::size_t>(c);
      const SolveResult& r = members[k].result;
      if (r.shadow_iterations > 0) {
        ++stepped;
        ++steps[k];
      }
      if (r.restarted) continue;  // a restart is a fresh start: no shadow that frame
      // Due on the frames where (f + c) % 4 == 0 (no restarts in this motion
      // after the first frame, which the check above leaves out).
      EXPECT_EQ(r.shadow_iterations > 0, (f + c) % 4 == 0) << "member " << c << " frame " << f;
      FrameJob twin;
      twin.instance = twins[k].get();
      twin.targets = t[k];
      twin.settings = settings;
      twin.settings.shadow_phase = c % 4;
      ASSERT_TRUE(twin.run().ok());
      EXPECT_EQ(r.energy, twin.result.energy) << "member " << c << " frame " << f;
    }
    EXPECT_LE(stepped, kMembers / 4) << "frame " << f;
  }
  for (int c = 0; c < kMembers; ++c) EXPECT_GE(steps[static_cast<std::size_t>(c)], 2) << "member " << c;
}

TEST_F(Crowd, AFrameAllocatesNothing) {
  // Quasi-static, the dynamic mode, and the dynamic mode with internal steps.
  SolveSettings dynamic = frame_settings(), stepped;
  dynamic.dynamics.mass = 1.0;
  dynamic.dynamics.damping = 2.0;
  stepped = dynamic;
  stepped.dynamics.time_step = 1.0 / 30.0;
  stepped.dynamics.max_step = 1.0 / 120.0;
  for (const SolveSettings& settings : {frame_settings(), dynamic, stepped}) {
    const std::size_t n = asset_.render_vertex_count();
    std::vector<std::unique_ptr<Instance>> crowd;
    std::vector<std::vector<Float3>> positions(kCrowd, std::vector<Float3>(n)), normals = positions;
    std::vector<CrowdMember> members(kCrowd);
    std::vector<std::vector<HandleTarget>> frame_targets(kCrowd);
    for (int c = 0; c < kCrowd; ++c) {
      const auto k = static_cast<std::size_t>(c);
      crowd.push_back(make());
      members[k].instance = crowd.back().get();
      members[k].positions = positions[k];
      members[k].normals = normals[k];
      members[k].update_interval = 1 + k % 2;
      members[k].phase = static_cast<std::uint32_t>(k);
      frame_targets[k] = targets(c, 0);
      members[k].targets = frame_targets[k];
    }
    CrowdJob job;
    job.members = members;
    job.members_per_range = 2;
    job.settings = settings;
    ASSERT_TRUE(job.run().ok());  // the first frame may (cold start)
    long allocations = 0;
    for (int f = 1; f < 6; ++f) {
      for (int c = 0; c < kCrowd; ++c) {
        const std::vector<HandleTarget> t = targets(c, f);
        std::copy(t.begin(), t.end(), frame_targets[static_cast<std::size_t>(c)].begin());
      }
      job.frame = static_cast<std::uint64_t>(f);
      testing::AllocationCounter counter;
      ASSERT_TRUE(job.validate().ok());
      for (std::uint32_t r = 0; r < job.range_count(); ++r) ASSERT_TRUE(job.run_range(r).ok());
      allocations += counter.count();
    }
    EXPECT_EQ(allocations, 0) << "dynamic mass " << settings.dynamics.mass << ", max_step " << settings.dynamics.max_step;
  }
}

// The C interface: the same frames as the C++ job, member statuses, refusals.
TEST_F(Crowd, TheCInterfaceRunsTheSameFrames) {
  shk_asset* asset = nullptr;
  shk_error error{};
  ASSERT_EQ(shk_asset_open(bytes_.data(), bytes_.size(), &asset, &error), 0u) << error.message;
  const std::size_t n = shk_asset_render_vertex_count(asset);
  std::vector<shk_instance*> instances(2, nullptr);
  for (shk_instance*& i : instances) ASSERT_EQ(shk_instance_create(asset, config_.level, 1, &i, &error), 0u);
  std::vector<std::unique_ptr<Instance>> twins;
  std::vector<std::vector<float>> positions(2, std::vector<float>(3 * n));
  std::vector<shk_crowd_member> members(2);
  for (int c = 0; c < 2; ++c) {
    members[static_cast<std::size_t>(c)] = shk_crowd_member{};
    members[static_cast<std::size_t>(c)].instance = instances[static_cast<std::size_t>(c)];
    members[static_cast<std::size_t>(c)].positions = positions[static_cast<std::size_t>(c)].data();
    members[static_cast<std::size_t>(c)].update_interval = 1;
    twins.push_back(make());
  }
  for (int f = 0; f < 3; ++f) {
    for (int c = 0; c < 2; ++c)
      for (const HandleTarget& t : targets(c, f)) {
        const double xyz[3] = {t.point.x(), t.point.y(), t.point.z()};
        ASSERT_EQ(shk_instance_set_point_target(instances[static_cast<std::size_t>(c)], t.handle, xyz, &error), 0u);
      }
    ASSERT_EQ(shk_crowd_validate(members.data(), members.size(), 1, &error), 0u) << error.message;
    ASSERT_EQ(shk_crowd_run_range(members.data(), members.size(), 0, 2, 1, static_cast<std::uint64_t>(f), &error), 0u)
        << error.message;
    for (int c = 0; c < 2; ++c) {
      const auto k = static_cast<std::size_t>(c);
      std::vector<Float3> expected(n);
      const std::vector<HandleTarget> t = targets(c, f);
      FrameJob twin;
      twin.instance = twins[k].get();
      twin.targets = t;
      twin.positions = expected;
      ASSERT_TRUE(twin.run().ok());
      EXPECT_EQ(members[k].solved, 1);
      EXPECT_EQ(members[k].status, 0u);
      EXPECT_EQ(members[k].result.energy, twin.result.energy);
      EXPECT_EQ(0, std::memcmp(positions[k].data(), expected.data(), n * sizeof(Float3)));
    }
  }
  members[1].instance = instances[0];
  EXPECT_EQ(shk_crowd_validate(members.data(), members.size(), 1, &error),
            static_cast<std::uint32_t>(SHK_ERROR_INVALID_ARGUMENT));
  EXPECT_NE(std::strstr(error.message, "share one instance"), nullptr) << error.message;
  EXPECT_NE(shk_crowd_run_range(members.data(), members.size(), 1, 3, 1, 0, &error), 0u);
  // Run without shk_crowd_validate: a member the job cannot run is refused
  // by its own status, under its own index, never a division by zero.
  members[1].instance = instances[1];
  members[1].update_interval = 0;
  EXPECT_EQ(shk_crowd_run_range(members.data(), members.size(), 0, 2, 1, 5, &error),
            static_cast<std::uint32_t>(SHK_ERROR_INVALID_ARGUMENT));
  EXPECT_EQ(members[0].status, 0u);
  EXPECT_EQ(members[1].status, static_cast<std::uint32_t>(SHK_ERROR_INVALID_ARGUMENT));
  EXPECT_EQ(members[1].solved, 0);
  EXPECT_NE(std::strstr(error.message, "member 1: update_interval 0"), nullptr) << error.message;
  for (shk_instance* i : instances) shk_instance_destroy(i);
  shk_asset_destroy(asset);
}

#endif  // SHELLIK_CONTENT_DIR

}  // namespace
}  // namespace shellik

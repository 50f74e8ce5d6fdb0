// The fast upsampler in the runtime's own frame path (issue 15): Instance,
// FrameJob and their range jobs run it by default, within the documented
// tolerance of the reference (positions 1e-5 of the diagonal, normals 0.25
// degrees; docs/DECISIONS.md, "Fast CPU upsampler"), which stays selectable
// and is still the reference bit for bit. One layout per asset level, built
// once whatever the threads.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <thread>
#include <vector>

#include "baked_bar.h"
#include "shellik/asset.h"
#include "shellik/content/shapes.h"
#include "shellik/frame_job.h"

namespace shellik {
namespace {

constexpr double kPositionTolerance = 1e-5;  // of the diagonal
constexpr double kNormalDegrees = 0.25;

std::vector<std::byte> two_level_bar() {
  const PoseSet bar = content::make_bar_pose_set();
  baker::BakeDescription d = testing::bar_description(bar, /*frozen_bottom=*/false);
  d.levels = {150, 60};
  std::vector<std::byte> bytes;
  EXPECT_TRUE(baker::bake(bar, {}, d, &bytes).ok());
  return bytes;
}

bool same_bits(const std::vector<Float3>& a, const std::vector<Float3>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Float3)) == 0;
}

double degrees(const Float3& a, const Float3& b) {
  const double d = std::clamp(double(a.x) * b.x + double(a.y) * b.y + double(a.z) * b.z, -1.0, 1.0);
  return std::acos(d) * 180.0 / 3.14159265358979323846;
}

struct Character {
  std::unique_ptr<Instance> instance;
  std::vector<Float3> positions, normals;
};

Character make(const Asset& asset, std::uint32_t level, CpuUpsampler upsampler) {
  Character c;
  InstanceConfig config;
  config.level = level;
  config.upsampler = upsampler;
  const Status s = Instance::create(asset, config, &c.instance);
  EXPECT_TRUE(s.ok()) << s.message();
  c.positions.resize(asset.render_vertex_count());
  c.normals.resize(asset.render_vertex_count());
  return c;
}

// Frame f of a bend: the bar's top circles and dips.
Status play_frame(Character& c, int f, bool upsample = true) {
  HandleTarget top{0, HandleTarget::Kind::kPoint, Vec3(0.6 * std::sin(0.3 * f), 0.4 * std::cos(0.2 * f) - 0.4, 3.7)};
  FrameJob job;
  job.instance = c.instance.get();
  job.targets = std::span(&top, 1);
  job.settings.max_iterations = 2;
  if (upsample) {
    job.positions = c.positions;
    job.normals = c.normals;
  } else {
    job.prepare_ranges = true;
  }
  return job.run();
}

TEST(InstanceUpsample, TheFastPathIsTheDefaultAndWithinTheToleranceOfTheReference) {
  const auto bytes = two_level_bar();
  Asset asset;
  ASSERT_TRUE(Asset::open(bytes, &asset).ok());
  EXPECT_EQ(InstanceConfig{}.upsampler, CpuUpsampler::kFast);
  const double diagonal = asset.bbox_diagonal();
  for (std::uint32_t level = 0; level < asset.level_count(); ++level) {
    Character fast = make(asset, level, CpuUpsampler::kFast);
    Character reference = make(asset, level, CpuUpsampler::kReference);
    ASSERT_EQ(fast.instance->upsampler(), CpuUpsampler::kFast);
    ASSERT_NE(fast.instance->upsample_layout(), nullptr);
    ASSERT_EQ(reference.instance->upsample_layout(), nullptr);
    double position = 0, normal = 0;
    for (int f = 0; f < 20; ++f) {
      const Status fa = play_frame(fast, f), rb = play_frame(reference, f);
      ASSERT_TRUE(fa.ok()) << static_cast<int>(fa.code()) << " " << fa.message();
      ASSERT_TRUE(rb.ok()) << rb.message();
      // The solve does not depend on the upsampler: the same frames, the same α.
      ASSERT_EQ(0, std::memcmp(fast.instance->frames().data(), reference.instance->frames().data(),
                               fast.instance->frames().size_bytes()));
      for (std::size_t r = 0; r < fast.positions.size(); ++r) {
        const Float3 &a = fast.positions[r], &b = reference.positions[r];
        position = std::max(position, std::sqrt(double(a.x - b.x) * (a.x - b.x) + double(a.y - b.y) * (a.y - b.y) +
                                                double(a.z - b.z) * (a.z - b.z)) /
                                          diagonal);
        normal = std::max(normal, degrees(fast.normals[r], reference.normals[r]));
      }
    }
    EXPECT_LE(position, kPositionTolerance) << "level " << level;
    EXPECT_LE(normal, kNormalDegrees) << "level " << level;
    std::printf("[ fast vs reference ] level %u: positions %.2e of the diagonal, normals %.4f deg\n", level, position,
                normal);

    // The reference instance is UpsampleJob itself, bit for bit.
    std::vector<Float3> scratch(asset.shell_vertex_count()), p(asset.render_vertex_count()),
        n(asset.render_vertex_count());
    UpsampleJob job;
    job.data = &asset.level(level).upsample;
    job.frames = reference.instance->frames();
    job.alpha = reference.instance->alpha_float();
    job.shell_scratch = scratch;
    job.positions = p;
    job.normals = n;
    ASSERT_TRUE(job.run().ok());
    EXPECT_TRUE(same_bits(p, reference.positions));
    EXPECT_TRUE(same_bits(n, reference.normals));
  }
}

// FrameJob::prepare_ranges, then phases 2 and 3 over uneven ranges on two
// threads, give the bits of Instance::upsample.
TEST(InstanceUpsample, RangesOnTwoThreadsGiveTheBitsOfUpsample) {
  const auto bytes = two_level_bar();
  Asset asset;
  ASSERT_TRUE(Asset::open(bytes, &asset).ok());
  Character whole = make(asset, 0, CpuUpsampler::kFast);
  Character ranged = make(asset, 0, CpuUpsampler::kFast);
  const auto n = static_cast<std::uint32_t>(asset.render_vertex_count());
  const std::uint32_t split = n / 3 + 5;  // not a multiple of the block size
  for (int f = 0; f < 6; ++f) {
    ASSERT_TRUE(play_frame(whole, f).ok());
    ASSERT_TRUE(play_frame(ranged, f, /*upsample=*/false).ok());
    Status a, b;
    {
      std::thread t([&] { a = ranged.instance->upsample_positions_job(split, n, ranged.positions).run(); });
      b = ranged.instance->upsample_positions_job(0, split, ranged.positions).run();
      t.join();  // the barrier: normals read every position
    }
    ASSERT_TRUE(a.ok() && b.ok()) << a.message() << b.message();
    {
      std::thread t([&] { a = ranged.instance->upsample_normals_job(0, split, ranged.normals).run(); });
      b = ranged.instance->upsample_normals_job(split, n, ranged.normals).run();
      t.join();
    }
    ASSERT_TRUE(a.ok() && b.ok()) << a.message() << b.message();
    EXPECT_TRUE(same_bits(whole.positions, ranged.positions)) << "frame " << f;
    EXPECT_TRUE(same_bits(whole.normals, ranged.normals)) << "frame " << f;
  }
  // The portable kernel is there too, within its tolerance of the best one.
  std::vector<Float3> portable(n);
  UpsamplePositionsJob job = ranged.instance->upsample_positions_job(0, n, portable);
  job.kernel = UpsampleKernel::kPortable;
  ASSERT_TRUE(job.run().ok());
  for (std::uint32_t r = 0; r < n; ++r)
    EXPECT_NEAR(portable[r].x, ranged.positions[r].x, kPositionTolerance * asset.bbox_diagonal());
}

// Bad input is refused before anything is written; the reference instance
// has no ranges.
TEST(InstanceUpsample, RefusalsWriteNothing) {
  const auto bytes = two_level_bar();
  Asset asset;
  ASSERT_TRUE(Asset::open(bytes, &asset).ok());
  Character fast = make(asset, 0, CpuUpsampler::kFast);
  ASSERT_TRUE(play_frame(fast, 3).ok());
  const std::size_t n = asset.render_vertex_count();
  const Float3 sentinel{7, 7, 7};
  std::vector<Float3> p(n, sentinel), short_normals(n - 1, sentinel), long_positions(n + 1, sentinel);
  EXPECT_EQ(fast.instance->upsample(p, short_normals).code(), ErrorCode::kInvalidArgument);
  EXPECT_EQ(fast.instance->upsample(long_positions, {}).code(), ErrorCode::kInvalidArgument);
  EXPECT_TRUE(std::all_of(p.begin(), p.end(), [&](const Float3& v) { return v.x == 7 && v.y == 7 && v.z == 7; }));
  EXPECT_TRUE(std::all_of(long_positions.begin(), long_positions.end(), [](const Float3& v) { return v.x == 7; }));
  const auto count = static_cast<std::uint32_t>(n);
  EXPECT_EQ(fast.instance->upsample_positions_job(2, 1, p).run().code(), ErrorCode::kInvalidArgument);
  EXPECT_EQ(fast.instance->upsample_positions_job(0, count + 1, p).run().code(), ErrorCode::kInvalidArgument);
  EXPECT_EQ(fast.instance->upsample_normals_job(0, count, short_normals).run().code(), ErrorCode::kInvalidArgument);
  EXPECT_TRUE(std::all_of(p.begin(), p.end(), [](const Float3& v) { return v.x == 7; }));
  // Positions alone are fine (normals may be empty).
  EXPECT_TRUE(fast.instance->upsample(p, {}).ok());

  Character reference = make(asset, 0, CpuUpsampler::kReference);
  EXPECT_EQ(reference.instance->prepare_upsample().code(), ErrorCode::kInvalidArgument);
  EXPECT_FALSE(reference.instance->upsample_positions_job(0, count, p).validate().ok());
  EXPECT_FALSE(reference.instance->upsample_normals_job(0, count, fast.normals).validate().ok());
  FrameJob job;
  job.instance = reference.instance.get();
  job.prepare_ranges = true;
  EXPECT_EQ(job.validate().code(), ErrorCode::kInvalidArgument);

  InstanceConfig config;
  config.upsampler = static_cast<CpuUpsampler>(9);
  std::unique_ptr<Instance> unknown;
  EXPECT_EQ(Instance::create(asset, config, &unknown).code(), ErrorCode::kInvalidArgument);
  EXPECT_EQ(unknown, nullptr);
}

// One layout per level: none before a fast instance needs it (a reference or
// GPU-only engine never pays for it), then the same one for every instance of
// the level, even when four threads create the first instances at once.
TEST(InstanceUpsample, OneLayoutPerLevelWhateverTheThreads) {
  const auto bytes = two_level_bar();
  Asset asset;
  ASSERT_TRUE(Asset::open(bytes, &asset).ok());
  ASSERT_EQ(asset.level_count(), 2u);
  Character reference = make(asset, 1, CpuUpsampler::kReference);
  EXPECT_FALSE(asset.level(0).fast_upsample.built());
  EXPECT_FALSE(asset.level(1).fast_upsample.built());

  constexpr int kThreads = 4;
  std::vector<std::unique_ptr<Instance>> instances(2 * kThreads);
  std::vector<Status> status(instances.size());
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] {
      for (std::uint32_t level = 0; level < 2; ++level) {
        const std::size_t i = 2 * static_cast<std::size_t>(t) + level;
        InstanceConfig config;
        config.level = level;
        status[i] = Instance::create(asset, config, &instances[i]);
      }
    });
  for (std::thread& t : threads) t.join();
  for (std::size_t i = 0; i < instances.size(); ++i) {
    ASSERT_TRUE(status[i].ok()) << status[i].message();
    EXPECT_EQ(instances[i]->upsample_layout(), instances[i % 2]->upsample_layout());
  }
  EXPECT_NE(instances[0]->upsample_layout(), instances[1]->upsample_layout());
  EXPECT_TRUE(asset.level(0).fast_upsample.built());
  EXPECT_TRUE(asset.level(1).fast_upsample.built());
  EXPECT_EQ(instances[1]->upsample_layout()->render_vertex_count(), asset.render_vertex_count());
}

}  // namespace
}  // namespace shellik

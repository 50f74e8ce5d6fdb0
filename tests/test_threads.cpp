// DESIGN.md §8: many instances share one immutable Asset, and instances on
// different threads need no locks. Four characters play different motions on
// four threads; each must end bit for bit where the same character ends when
// the four play one after the other (no shared mutable state, deterministic
// results whatever the scheduling).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <thread>
#include <vector>

#include "baked_bar.h"
#include "shellik/asset.h"
#include "shellik/content/shapes.h"
#include "shellik/frame_job.h"

namespace shellik {
namespace {

struct Played {
  std::vector<Float3> positions, normals;
  std::vector<double> alpha;
  Status status;
};

// Character `id` plays 40 frames: the bar's top circles about a point of its
// own, with one solve (two Gauss–Newton iterations) and a CPU upsampling per frame.
Played play(const Asset& asset, int id) {
  Played out;
  std::unique_ptr<Instance> instance;
  out.status = Instance::create(asset, {}, &instance);
  if (!out.status.ok()) return out;
  out.positions.resize(asset.render_vertex_count());
  out.normals.resize(asset.render_vertex_count());
  HandleTarget top{asset.find_handle("top"), HandleTarget::Kind::kPoint, Vec3::Zero()};
  FrameJob job;
  job.instance = instance.get();
  job.targets = std::span(&top, 1);
  job.settings.max_iterations = 2;
  job.positions = out.positions;
  job.normals = out.normals;
  for (int frame = 0; frame < 40 && out.status.ok(); ++frame) {
    const double a = 2 * std::numbers::pi * frame / 40.0 + id;
    const double r = 0.3 + 0.1 * id;
    top.point = Vec3(r * std::cos(a) - r * std::cos(id), r * std::sin(a) - r * std::sin(id), 4.0 - 0.05 * id);
    out.status = job.run();
  }
  out.alpha.assign(instance->alpha().begin(), instance->alpha().end());
  return out;
}

bool same_bits(const std::vector<Float3>& a, const std::vector<Float3>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Float3)) == 0;
}

TEST(Threads, InstancesSharingAnAssetOnFourThreadsMatchASequentialRun) {
  const PoseSet bar = content::make_bar_pose_set();
  std::vector<std::byte> bytes;
  ASSERT_TRUE(baker::bake(bar, {}, testing::bar_description(bar), &bytes).ok());
  Asset asset;
  ASSERT_TRUE(Asset::open(bytes, &asset).ok());
  constexpr int kCharacters = 4;

  std::vector<Played> sequential(kCharacters), threaded(kCharacters);
  for (int id = 0; id < kCharacters; ++id) sequential[static_cast<std::size_t>(id)] = play(asset, id);
  std::vector<std::thread> threads;
  for (int id = 0; id < kCharacters; ++id)
    threads.emplace_back([&, id] { threaded[static_cast<std::size_t>(id)] = play(asset, id); });
  for (std::thread& t : threads) t.join();

  for (int id = 0; id < kCharacters; ++id) {
    const Played& s = sequential[static_cast<std::size_t>(id)];
    const Played& t = threaded[static_cast<std::size_t>(id)];
    ASSERT_TRUE(s.status.ok()) << s.status.message();
    ASSERT_TRUE(t.status.ok()) << t.status.message();
    EXPECT_TRUE(same_bits(s.positions, t.positions)) << "character " << id;
    EXPECT_TRUE(same_bits(s.normals, t.normals)) << "character " << id;
    EXPECT_EQ(s.alpha, t.alpha) << "character " << id;
  }
  // The characters really did different things (the comparison is not trivial).
  EXPECT_FALSE(same_bits(sequential[0].positions, sequential[1].positions));
  EXPECT_NE(sequential[0].alpha, sequential[3].alpha);
}

}  // namespace
}  // namespace shellik

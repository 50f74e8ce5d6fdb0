// The seed's flag (content/flag.h, issue 25): a cloth simulation in wind as
// content. Small flags here (the build's own is 651 vertices and 8 simulated
// seconds): the simulation is deterministic, its grommets ride the pole
// rigidly, the cloth stays cloth (no spring torn or crushed), its examples
// are its frames, another seed is another run, bad parameters give nothing;
// the walking track keeps its feet on the ground in stance; and the build's
// flag asset carries the corners as handles on two levels.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "shellik/asset.h"
#include "shellik/content/flag.h"
#include "shellik/shell_model.h"
#include "test_files.h"

namespace shellik {
namespace {

content::FlagParams small_flag() {
  content::FlagParams p;
  p.columns = 9;
  p.rows = 7;
  p.warm_up = 0.5;
  p.duration = 1.0;
  p.examples = 4;
  return p;
}

const content::Flag& flag() {
  static const content::Flag f = content::make_flag(small_flag());
  return f;
}

TEST(Flag, IsAFlatGridAtRestWithItsCornersAndFrames) {
  const content::Flag& f = flag();
  ASSERT_EQ(f.poses.rest.size(), 63u);
  EXPECT_EQ(f.poses.triangles.size(), 2u * 8u * 6u);
  for (const Vec3& p : f.poses.rest) EXPECT_EQ(p.z(), 0.0);
  EXPECT_EQ(f.frames.size(), 30u);  // 1 s at 30 fps
  EXPECT_EQ(f.fps, 30.0);
  const content::FlagParams p = small_flag();
  const Vec3 expected[4] = {{0, p.height, 0}, {0, 0, 0}, {p.length, p.height, 0}, {p.length, 0, 0}};
  for (std::size_t c = 0; c < 4; ++c)
    EXPECT_LT((f.poses.rest[static_cast<std::size_t>(f.corners[c])] - expected[c]).norm(), 1e-12) << content::kFlagCornerNames[c];
  ShellModel model;
  EXPECT_TRUE(ShellModel::build(f.poses, &model).ok()) << "the flag and its examples make a valid shell";
}

TEST(Flag, ItsExamplesAreEvenlySpacedFramesOfTheSimulation) {
  const content::Flag& f = flag();
  ASSERT_EQ(f.example_frames.size(), 4u);
  ASSERT_EQ(f.poses.examples.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(f.example_frames[i], static_cast<std::int32_t>(std::lround(static_cast<double>(i) * 30.0 / 4.0)) % 30);
    EXPECT_EQ(f.poses.examples[i], f.frames[static_cast<std::size_t>(f.example_frames[i])]);
  }
}

TEST(Flag, TheSimulationIsDeterministicAndTheSeedMakesAnotherRun) {
  const content::Flag again = content::make_flag(small_flag());
  ASSERT_EQ(again.frames.size(), flag().frames.size());
  for (std::size_t i = 0; i < again.frames.size(); ++i) EXPECT_EQ(again.frames[i], flag().frames[i]) << "frame " << i;
  content::FlagParams other = small_flag();
  other.seed = 2;
  const content::Flag run = content::make_flag(other);
  ASSERT_EQ(run.frames.size(), flag().frames.size());
  double differ = 0;
  for (std::size_t v = 0; v < run.frames.back().size(); ++v)
    differ = std::max(differ, (run.frames.back()[v] - flag().frames.back()[v]).norm());
  EXPECT_GT(differ, 0.05) << "another seed, another gust and pole";
}

TEST(Flag, TheGrommetsRideThePoleRigidlyAndTheFlyFlies) {
  const content::Flag& f = flag();
  const double height = small_flag().height;
  double fly_travel = 0;
  for (const auto& frame : f.frames) {
    const Vec3& top = frame[static_cast<std::size_t>(f.corners[0])];
    const Vec3& bottom = frame[static_cast<std::size_t>(f.corners[1])];
    EXPECT_NEAR((top - bottom).norm(), height, 1e-9) << "the pole is rigid";
    fly_travel = std::max(fly_travel, (frame[static_cast<std::size_t>(f.corners[2])] - f.frames[0][static_cast<std::size_t>(f.corners[2])]).norm());
  }
  EXPECT_GT(fly_travel, 0.1) << "the free corners move with the wind and the pole";
}

TEST(Flag, TheClothIsNeitherTornNorCrushed) {
  // Every triangle edge stays within 15% of its rest length in every frame
  // (stiff structural springs; an explicit step that did not resolve them
  // would blow up instead), and every position is finite.
  const content::Flag& f = flag();
  double worst = 0;
  for (const auto& frame : f.frames) {
    for (const Vec3& p : frame) ASSERT_TRUE(p.allFinite());
    for (const Triangle& t : f.poses.triangles)
      for (int a = 0; a < 3; ++a) {
        const auto i = static_cast<std::size_t>(t[a]), j = static_cast<std::size_t>(t[(a + 1) % 3]);
        const double rest = (f.poses.rest[i] - f.poses.rest[j]).norm();
        worst = std::max(worst, std::abs((frame[i] - frame[j]).norm() / rest - 1.0));
      }
  }
  EXPECT_LT(worst, 0.15);
}

TEST(Flag, BadParametersGiveNoFlag) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto with = [](auto change) {
    content::FlagParams p = small_flag();
    change(p);
    return content::make_flag(p);
  };
  EXPECT_TRUE(with([](auto& p) { p.columns = 2; }).poses.rest.empty());
  EXPECT_TRUE(with([](auto& p) { p.rows = 201; }).poses.rest.empty());
  EXPECT_TRUE(with([nan](auto& p) { p.length = nan; }).poses.rest.empty());
  EXPECT_TRUE(with([](auto& p) { p.mass = 0.0; }).poses.rest.empty());
  EXPECT_TRUE(with([](auto& p) { p.wind_speed = -1.0; }).poses.rest.empty());
  EXPECT_TRUE(with([](auto& p) { p.examples = 31; }).poses.rest.empty()) << "more examples than frames";
  EXPECT_TRUE(with([](auto& p) { p.time_step = 1.0 / 500; }).frames.empty()) << "a step the springs would blow up at";
  EXPECT_TRUE(with([](auto& p) { p.time_step = 1.0; }).frames.empty()) << "a step longer than a frame";
}

TEST(Flag, TheWalkKeepsItsFeetOnTheGroundInStance) {
  const content::Flag& f = flag();
  const content::FlagWalkParams walk;
  const content::Track track = content::make_flag_walk_track(f, walk);
  ASSERT_EQ(track.handles.size(), 4u);
  for (std::size_t c = 0; c < 4; ++c) {
    const content::HandleTrack& h = track.handles[c];
    EXPECT_EQ(h.handle, content::kFlagCornerNames[c]);
    ASSERT_EQ(h.keys.size(), static_cast<std::size_t>(walk.keys) + 1);
    EXPECT_EQ(h.keys.front().p, h.keys.back().p) << "the cycle closes";
    EXPECT_DOUBLE_EQ(h.keys.back().t, walk.period);
  }
  // The feet (bottom corners): on the ground for `duty` of the cycle, lifted
  // at mid-swing; half a cycle apart.
  for (const std::size_t foot : {std::size_t{1}, std::size_t{3}}) {
    std::int32_t grounded = 0;
    double highest = 0;
    for (std::int32_t k = 0; k < walk.keys; ++k) {
      const double y = track.handles[foot].keys[static_cast<std::size_t>(k)].p.y();
      grounded += y == 0.0 ? 1 : 0;
      highest = std::max(highest, y);
    }
    EXPECT_NEAR(static_cast<double>(grounded) / walk.keys, walk.duty, 1.5 / walk.keys) << "foot " << foot;
    EXPECT_NEAR(highest, walk.lift, 0.02) << "foot " << foot;
  }
  EXPECT_EQ(track.handles[1].keys[0].p.y(), 0.0) << "the hoist foot touches down at the start";
  EXPECT_GT(track.handles[3].keys[static_cast<std::size_t>(walk.keys) / 4].p.y(), 0.0) << "the fly foot swings then";
}

#ifdef SHELLIK_CONTENT_DIR
TEST(Flag, TheBuildsFlagHasItsCornersAsHandlesOnTwoLevels) {
  testing::BuiltAsset built;
  std::string why;
  if (!testing::open_built_asset("flag.shk", &built, &why)) GTEST_SKIP() << why;
  const Asset& asset = built.asset;
  EXPECT_EQ(asset.render_vertex_count(), 651u);
  EXPECT_EQ(asset.example_count(), 14u);
  ASSERT_EQ(asset.level_count(), 2u);
  EXPECT_GT(asset.level(0).model.vertex_count(), asset.level(1).model.vertex_count());
  for (const char* corner : content::kFlagCornerNames) EXPECT_GE(asset.find_handle(corner), 0) << corner;
  for (const char* truth : {"flag_wind.glb", "flag_wind.track.json", "flag.track.json"})
    EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(SHELLIK_CONTENT_DIR) / truth)) << truth;
}
#endif

}  // namespace
}  // namespace shellik

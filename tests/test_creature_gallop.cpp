// The creature's true gallop (Creature::gallop, content/creature.h): one
// periodic cycle posed by the creature's own rig, the ground truth that a
// fidelity harness compares the solver's gallop with. Checked on a coarse
// creature (edge length 0.08, about 1,100 vertices) so that it is quick.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "shellik/content/creature.h"
#include "shellik/content/mesh_checks.h"

namespace shellik {
namespace {

content::CreatureParams coarse(std::int32_t frames = 24) {
  content::CreatureParams params;
  params.edge_length = 0.08;
  params.gallop_frames = frames;
  return params;
}

const content::Creature& creature() {
  static const content::Creature c = content::make_creature(coarse());
  return c;
}

// The largest distance any vertex moves between two frames.
double max_step(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double m = 0;
  for (std::size_t v = 0; v < a.size(); ++v) m = std::max(m, (a[v] - b[v]).norm());
  return m;
}

// The largest second difference a - 2 b + c over the vertices (b in the middle).
double max_bend(const std::vector<Vec3>& a, const std::vector<Vec3>& b, const std::vector<Vec3>& c) {
  double m = 0;
  for (std::size_t v = 0; v < a.size(); ++v) m = std::max(m, (a[v] - 2 * b[v] + c[v]).norm());
  return m;
}

TEST(CreatureGallop, HasTheRequestedFramesOfTheRestMesh) {
  const content::Creature& c = creature();
  ASSERT_FALSE(c.poses.rest.empty());
  ASSERT_EQ(c.gallop.size(), 24u);
  for (std::size_t f = 0; f < c.gallop.size(); ++f) {
    ASSERT_EQ(c.gallop[f].size(), c.poses.rest.size()) << "frame " << f;
    for (const Vec3& p : c.gallop[f]) ASSERT_TRUE(p.allFinite()) << "frame " << f;
    EXPECT_GT(max_step(c.gallop[f], c.poses.rest), 0.05 * c.leg_length) << "frame " << f << " is the rest pose";
  }
  EXPECT_EQ(content::make_creature(coarse(7)).gallop.size(), 7u);
  // No gallop: the same creature otherwise (the gallop changes nothing else).
  const content::Creature none = content::make_creature(coarse(0));
  EXPECT_TRUE(none.gallop.empty());
  EXPECT_EQ(none.poses.rest, c.poses.rest);
  EXPECT_EQ(none.poses.examples, c.poses.examples);
  EXPECT_EQ(none.feet, c.feet);
  // Out of range: an empty creature, as for the other parameters.
  EXPECT_TRUE(content::make_creature(coarse(-1)).poses.rest.empty());
  EXPECT_TRUE(content::make_creature(coarse(1001)).poses.rest.empty());
}

TEST(CreatureGallop, FramesSampleOnePeriodicCycle) {
  const content::Creature& c = creature();
  const std::size_t n = c.gallop.size();
  ASSERT_GE(n, 4u);
  // Frame f is the pose at phase f / n: twice the frames give the same poses
  // at the even frames, bit for bit.
  const content::Creature twice = content::make_creature(coarse(48));
  ASSERT_EQ(twice.gallop.size(), 2 * n);
  for (std::size_t f = 0; f < n; ++f) EXPECT_EQ(twice.gallop[2 * f], c.gallop[f]) << "frame " << f;
  // Periodic: the step from the last frame back to frame 0 is like the steps
  // next to it, and every step is small next to the leg.
  std::vector<double> step(n);
  for (std::size_t f = 0; f < n; ++f) step[f] = max_step(c.gallop[f], c.gallop[(f + 1) % n]);
  const double largest = *std::max_element(step.begin(), step.end() - 1);
  EXPECT_LT(step[n - 1], 2.0 * std::max(step[n - 2], step[0]));
  EXPECT_GT(step[n - 1], 0.5 * std::min(step[n - 2], step[0]));
  EXPECT_LE(step[n - 1], largest);
  for (std::size_t f = 0; f < n; ++f) EXPECT_LT(step[f], 0.4 * c.leg_length) << "frame " << f;
  // Smooth: with twice the frames each step about halves (a jump would not),
  // and no second difference at the wrap stands out from the others.
  double largest_fine = 0;
  for (std::size_t f = 0; f < 2 * n; ++f)
    largest_fine = std::max(largest_fine, max_step(twice.gallop[f], twice.gallop[(f + 1) % (2 * n)]));
  EXPECT_LT(largest_fine, 0.65 * std::max(largest, step[n - 1]));
  double bend_inside = 0;
  for (std::size_t f = 1; f + 1 < n; ++f)
    bend_inside = std::max(bend_inside, max_bend(c.gallop[f - 1], c.gallop[f], c.gallop[f + 1]));
  EXPECT_LE(max_bend(c.gallop[n - 2], c.gallop[n - 1], c.gallop[0]), 1.5 * bend_inside);
  EXPECT_LE(max_bend(c.gallop[n - 1], c.gallop[0], c.gallop[1]), 1.5 * bend_inside);
}

TEST(CreatureGallop, FeetSwingLiftAndBearOnTheGround) {
  const content::Creature& c = creature();
  const std::size_t n = c.gallop.size();
  for (std::size_t f = 0; f < 4; ++f) {
    const std::size_t v = static_cast<std::size_t>(c.feet[f]);
    const Vec3& rest = c.poses.rest[v];
    double z_lo = 1e300, z_hi = -1e300, y_hi = -1e300, gallop_reach = 0, example_reach = 0;
    std::size_t on_ground = 0;
    for (const auto& frame : c.gallop) {
      z_lo = std::min(z_lo, frame[v].z());
      z_hi = std::max(z_hi, frame[v].z());
      y_hi = std::max(y_hi, frame[v].y());
      gallop_reach = std::max(gallop_reach, (frame[v] - rest).norm());
      on_ground += std::abs(frame[v].y()) < 0.01 * c.leg_length ? 1 : 0;
    }
    for (const auto& example : c.poses.examples) example_reach = std::max(example_reach, (example[v] - rest).norm());
    const char* name = content::kFootHandleNames[f];
    EXPECT_GT(z_hi - z_lo, 0.3 * c.leg_length) << name << " hardly swings";
    EXPECT_GT(y_hi, 0.1 * c.leg_length) << name << " never lifts";
    // Stance is 40% of the cycle (make_gallop_track's): on the ground for
    // about that, in the air for the rest.
    EXPECT_GE(on_ground, 3 * n / 10) << name;
    EXPECT_LE(on_ground, 7 * n / 10) << name;
    // The swing's amplitude is the example poses' (gallop_extend / gallop_gather).
    EXPECT_GT(gallop_reach, 0.5 * example_reach) << name;
    EXPECT_LT(gallop_reach, 1.5 * example_reach) << name;
  }
  // Nothing sinks into the ground.
  for (std::size_t f = 0; f < n; ++f) {
    double lowest = 1e300;
    for (const Vec3& p : c.gallop[f]) lowest = std::min(lowest, p.y());
    EXPECT_GT(lowest, -0.02 * c.leg_length) << "frame " << f;
  }
  // Rotary, not a bound: the two front feet (and the two hind ones) are never
  // in the same place at the same time.
  double front_apart = 0, hind_apart = 0;
  for (const auto& frame : c.gallop) {
    const auto at = [&](std::size_t f) { return frame[static_cast<std::size_t>(c.feet[f])]; };
    front_apart = std::max(front_apart, std::abs(at(0).z() - at(1).z()));
    hind_apart = std::max(hind_apart, std::abs(at(2).z() - at(3).z()));
  }
  EXPECT_GT(front_apart, 0.1 * c.leg_length);
  EXPECT_GT(hind_apart, 0.1 * c.leg_length);
}

TEST(CreatureGallop, BodyBobsAndPitchesInPlace) {
  const content::Creature& c = creature();
  // The torso patch's centroid rises and falls but does not travel.
  auto centroid = [&](const std::vector<Vec3>& pose) {
    Vec3 sum = Vec3::Zero();
    for (std::int32_t v : c.torso) sum += pose[static_cast<std::size_t>(v)];
    return Vec3(sum / static_cast<double>(c.torso.size()));
  };
  // The pitch: the height of the shoulders' top over the hips' top.
  std::size_t shoulder = 0, hip = 0;
  for (std::size_t v = 0; v < c.poses.rest.size(); ++v) {
    const Vec3& p = c.poses.rest[v];
    if (std::abs(p.x()) > 0.05) continue;
    if (std::abs(p.z() - 0.5) < 0.06 && p.y() > c.poses.rest[shoulder].y()) shoulder = v;
    if (std::abs(p.z() + 0.52) < 0.06 && p.y() > c.poses.rest[hip].y()) hip = v;
  }
  ASSERT_NE(shoulder, hip);
  double y_lo = 1e300, y_hi = -1e300, z_drift = 0, pitch_lo = 1e300, pitch_hi = -1e300;
  const Vec3 rest = centroid(c.poses.rest);
  for (const auto& frame : c.gallop) {
    const Vec3 p = centroid(frame);
    y_lo = std::min(y_lo, p.y());
    y_hi = std::max(y_hi, p.y());
    z_drift = std::max(z_drift, std::abs(p.z() - rest.z()));
    const double pitch = frame[shoulder].y() - frame[hip].y();
    pitch_lo = std::min(pitch_lo, pitch);
    pitch_hi = std::max(pitch_hi, pitch);
  }
  EXPECT_GT(y_hi - y_lo, 0.005 * c.leg_length) << "the body does not bob";
  EXPECT_LT(y_hi - y_lo, 0.2 * c.leg_length) << "the body bobs too much";
  EXPECT_LT(z_drift, 0.03 * c.body_length) << "the body travels";
  EXPECT_GT(pitch_hi - pitch_lo, 0.01 * c.leg_length) << "the body does not pitch";
}

TEST(CreatureGallop, EveryFrameIsACleanMesh) {
  const content::Creature& c = creature();
  for (std::size_t f = 0; f < c.gallop.size(); ++f) {
    EXPECT_GT(content::min_relative_triangle_area(c.gallop[f], c.poses.triangles), 0.05)
        << "frame " << f << ": a nearly degenerate triangle";
    EXPECT_EQ(content::count_self_intersections(c.gallop[f], c.poses.triangles), 0) << "frame " << f;
  }
}

TEST(CreatureGallop, IsDeterministic) {
  const content::Creature again = content::make_creature(coarse());
  ASSERT_EQ(again.gallop.size(), creature().gallop.size());
  for (std::size_t f = 0; f < again.gallop.size(); ++f)
    EXPECT_EQ(again.gallop[f], creature().gallop[f]) << "frame " << f;
}

}  // namespace
}  // namespace shellik

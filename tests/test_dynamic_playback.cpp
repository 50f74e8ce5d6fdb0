// The dynamic mode under playback (issue 25, item 4), on baked assets: a
// frame of N internal steps is N frames (so a track gives the same motion at
// any frame rate; on the build's painted creature), and a long step (1/15 s)
// never explodes, on the walking flag and on the creature. And the fidelity
// harness's dynamic rows. (The small walking flag is no subject for the
// first: it buckles a third of a second in, and which way it snaps depends
// on rounding, so two runs that agree to 1e-7 part there.)
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <memory>

#include "shellik/asset.h"
#include "shellik/baker/bake.h"
#include "shellik/baker/fidelity.h"
#include "shellik/content/creature.h"
#include "shellik/content/flag.h"
#include "shellik/content/track.h"
#include "shellik/frame_job.h"
#include "shellik/instance.h"
#include "test_files.h"

namespace shellik {
namespace {

content::Flag small_flag() {
  content::FlagParams p;
  p.columns = 13;
  p.rows = 9;
  p.warm_up = 0.5;
  p.duration = 1.0;
  p.examples = 6;
  return content::make_flag(p);
}

struct BakedFlag {
  content::Flag flag;
  std::vector<std::byte> bytes;
  Asset asset;
};

const BakedFlag& baked_flag() {
  static const BakedFlag* baked = [] {
    auto* b = new BakedFlag;
    b->flag = small_flag();
    baker::BakeDescription d;
    for (std::size_t c = 0; c < 4; ++c) {
      baker::HandleSpec h;
      h.name = content::kFlagCornerNames[c];
      h.vertices = {b->flag.corners[c]};
      d.handles.push_back(h);
    }
    EXPECT_TRUE(baker::bake(b->flag.poses, {}, d, &b->bytes).ok());
    EXPECT_TRUE(Asset::open(b->bytes, &b->asset).ok());
    return b;
  }();
  return *baked;
}

// The track's targets at time t; with `keys_hz` > 0, the track sampled at
// that rate and linear between (what a game running at that rate hands the
// solver across its internal steps).
std::vector<HandleTarget> targets_at(const Asset& asset, const content::Track& track, double t, double keys_hz = 0) {
  std::vector<HandleTarget> out;
  for (const content::HandleTrack& h : track.handles) {
    HandleTarget target;
    target.handle = asset.find_handle(h.handle);
    auto at = [&](double s) { return content::evaluate_point_track(h.keys, track.loop, track.interpolation, s); };
    if (keys_hz > 0) {
      const double k = std::floor(t * keys_hz + 1e-9), u = t * keys_hz - k;
      target.point = (1.0 - u) * at(k / keys_hz) + u * at((k + 1.0) / keys_hz);
    } else {
      target.point = at(t);
    }
    out.push_back(target);
  }
  return out;
}

struct Playback {
  double rate = 60, mass = 0, damping = 0, max_step = 0, seconds = 1, keys_hz = 0;
  std::int32_t sample_every = 1;  // frames between recorded poses
  // false: no restarts from the blend, no shadow. Either zeroes the velocity
  // on the frame it corrects (solver.h, Dynamics), and which frame that is
  // depends on the frame rate.
  bool corrections = true;
};

// Plays `p` on a fresh instance: a converged quasi-static first frame (the
// spawn), then one game frame (FrameJob, one iteration a step) per 1/rate s.
// Returns the render poses at every sample_every-th frame.
std::vector<std::vector<Float3>> play(const Asset& asset, std::uint32_t level, const content::Track& track,
                                      const Playback& p) {
  InstanceConfig config;
  config.level = level;
  std::unique_ptr<Instance> instance;
  EXPECT_TRUE(Instance::create(asset, config, &instance).ok());
  std::vector<std::vector<Float3>> poses;
  std::vector<Float3> positions(asset.render_vertex_count());
  const auto frames = static_cast<std::int32_t>(std::lround(p.seconds * p.rate));
  for (std::int32_t f = 0; f <= frames; ++f) {
    const std::vector<HandleTarget> targets = targets_at(asset, track, f / p.rate, p.keys_hz);
    FrameJob job;
    job.instance = instance.get();
    job.targets = targets;
    job.positions = positions;
    if (f == 0) {
      job.settings = SolveSettings{};
    } else {
      job.settings.dynamics.mass = p.mass;
      job.settings.dynamics.damping = p.damping;
      job.settings.dynamics.time_step = 1.0 / p.rate;
      job.settings.dynamics.max_step = p.max_step;
      if (!p.corrections) {
        job.settings.restart_from_blend = false;
        job.settings.shadow_interval = 0;
      }
    }
    EXPECT_TRUE(job.run().ok()) << "frame " << f;
    if (f % p.sample_every == 0) poses.push_back(positions);
  }
  return poses;
}

double distance(const Float3& a, const Float3& b) {
  return std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) + (a.z - b.z) * (a.z - b.z));
}
double largest_gap(const std::vector<std::vector<Float3>>& a, const std::vector<std::vector<Float3>>& b) {
  double gap = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i)
    for (std::size_t v = 0; v < a[i].size(); ++v) gap = std::max(gap, distance(a[i][v], b[i][v]));
  return gap;
}

// Every render position finite and within a diagonal of the rest pose's box.
void expect_bounded(const Asset& asset, const std::vector<std::vector<Float3>>& poses, const char* what) {
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (const Float4& r : asset.render_rest()) {
    lo = lo.cwiseMin(Vec3(r.x, r.y, r.z));
    hi = hi.cwiseMax(Vec3(r.x, r.y, r.z));
  }
  const double d = asset.bbox_diagonal();
  for (std::size_t i = 0; i < poses.size(); ++i)
    for (const Float3& q : poses[i]) {
      const Vec3 x(q.x, q.y, q.z);
      ASSERT_TRUE(x.allFinite()) << what << ", frame " << i;
      ASSERT_TRUE((x.array() >= (lo.array() - d)).all() && (x.array() <= (hi.array() + d)).all())
          << what << ", frame " << i << ": (" << x.transpose() << ") left the box by more than a diagonal";
    }
}

TEST(DynamicPlayback, AFifteenthOfASecondStepNeverExplodesOnTheFlag) {
  const BakedFlag& b = baked_flag();
  const content::Track track = content::make_flag_walk_track(b.flag);
  for (const double mass : {1e-3, 1.0, 1e3, 1e6})
    for (const double max_step : {0.0, 1.0 / 240.0}) {
      Playback p;
      p.rate = 15;
      p.mass = mass;
      p.max_step = max_step;
      p.seconds = 4;
      expect_bounded(b.asset, play(b.asset, 0, track, p), ("flag, mass " + std::to_string(mass)).c_str());
    }
}

#ifdef SHELLIK_CONTENT_DIR
// The build's creature (its ears and tail painted) and its gallop track.
struct BuiltCreature {
  testing::BuiltAsset built;
  const Asset& asset = built.asset;
  content::Track track;
  bool ok = false;
  std::string why;
};
const BuiltCreature& built_creature() {
  static const BuiltCreature* creature = [] {
    auto* c = new BuiltCreature;
    c->ok = testing::open_built_asset("creature.shk", &c->built, &c->why);
    if (c->ok) c->track = content::make_gallop_track(content::make_creature());
    return c;
  }();
  return *creature;
}

TEST(DynamicPlayback, AFrameOfInternalStepsIsThatManyFrames) {
  // The gallop with the feet on the track's 1/30 s samples, linear between,
  // played at 30, 60 and 120 Hz with 1/240 s internal steps and at 240 Hz:
  // every rate sees the same handle path at the same step times, so the
  // motion must be the same, to far below the secondary motion itself.
  // (bench_frame_rate: the same with the track sampled at each rate.)
  const BuiltCreature& c = built_creature();
  if (!c.ok) GTEST_SKIP() << c.why;
  const std::uint32_t level = c.asset.level_count() - 1;
  Playback p;
  p.mass = 3.0;
  p.damping = 3.0;
  p.max_step = 1.0 / 240.0;
  p.keys_hz = 30;
  p.rate = 240;
  p.sample_every = 8;
  const auto reference = play(c.asset, level, c.track, p);
  Playback still = p;
  still.mass = 0;
  const double swing = largest_gap(reference, play(c.asset, level, c.track, still));
  EXPECT_GT(swing, 1e-2 * c.asset.bbox_diagonal()) << "the mass must make a visible difference";
  for (const double rate : {30.0, 60.0, 120.0}) {
    Playback r = p;
    r.rate = rate;
    r.sample_every = static_cast<std::int32_t>(rate / 30.0);
    const auto run = play(c.asset, level, c.track, r);
    ASSERT_EQ(run.size(), reference.size());
    EXPECT_LT(largest_gap(run, reference), 1e-2 * swing) << rate << " Hz against 240 Hz";
  }
  // The control: one implicit step a frame loses its swing to implicit
  // Euler's damping at 30 Hz, which this test must see.
  Playback one_step = p;
  one_step.rate = 30;
  one_step.sample_every = 1;
  one_step.max_step = 0;
  EXPECT_GT(largest_gap(play(c.asset, level, c.track, one_step), reference), 0.1 * swing);
}

// A creature that runs (its root moving forward, the feet held where the
// root carries their rest positions) and then stops: in the dynamic mode its
// ears swing forward at the stop, as the world is the inertial frame; in the
// quasi-static mode the root's motion changes nothing, bit for bit.
std::vector<std::vector<Float3>> run_and_stop(const BuiltCreature& c, const content::Creature& creature, double mass,
                                              double speed) {
  InstanceConfig config;
  config.level = c.asset.level_count() - 1;
  std::unique_ptr<Instance> instance;
  EXPECT_TRUE(Instance::create(c.asset, config, &instance).ok());
  std::vector<Float3> positions(c.asset.render_vertex_count());
  std::vector<std::vector<Float3>> poses;
  for (int f = 0; f < 180; ++f) {  // 2 s at 60 Hz running forward (+z), then 1 s stopped
    const double z = speed * std::min(f, 120) / 60.0;
    Eigen::Isometry3d root = Eigen::Isometry3d::Identity();
    root.translation() = Vec3(0, 0, z);
    EXPECT_TRUE(instance->set_root_transform(root).ok());
    std::vector<HandleTarget> targets;
    for (std::size_t foot = 0; foot < 4; ++foot) {  // each foot handle is one vertex: its rest position
      HandleTarget t;
      t.handle = c.asset.find_handle(content::kFootHandleNames[foot]);
      t.point = root * creature.poses.rest[static_cast<std::size_t>(creature.feet[foot])];
      targets.push_back(t);
    }
    FrameJob job;
    job.instance = instance.get();
    job.targets = targets;
    job.positions = positions;
    job.settings.dynamics.mass = mass;
    job.settings.dynamics.damping = 3.0;
    job.settings.dynamics.time_step = 1.0 / 60.0;
    job.settings.dynamics.max_step = 1.0 / 240.0;
    EXPECT_TRUE(job.run().ok()) << "frame " << f;
    poses.push_back(positions);
  }
  return poses;
}

TEST(DynamicPlayback, ACreatureThatStopsSwingsItsEarsForward) {
  const BuiltCreature& c = built_creature();
  if (!c.ok) GTEST_SKIP() << c.why;
  const content::Creature creature = content::make_creature();
  const auto ear = static_cast<std::size_t>(creature.ear_tips[0]);
  const double diagonal = c.asset.bbox_diagonal();
  const auto running = run_and_stop(c, creature, 0.5, 0.5 * diagonal), standing = run_and_stop(c, creature, 0.5, 0.0);
  double swing = 0.0;  // the ear tip ahead (+z, model space) of the standing creature's, after the stop
  for (std::size_t f = 121; f < running.size(); ++f)
    swing = std::max(swing, static_cast<double>(running[f][ear].z - standing[f][ear].z));
  EXPECT_GT(swing, 5e-3 * diagonal) << "the stop did not throw the ears forward";
  // In steady running (the last frames before the stop) they have settled back.
  EXPECT_LT(std::abs(static_cast<double>(running[119][ear].z - standing[119][ear].z)), 0.5 * swing);
  const auto quasi_running = run_and_stop(c, creature, 0.0, 0.5 * diagonal);
  const auto quasi_standing = run_and_stop(c, creature, 0.0, 0.0);
  for (std::size_t f = 0; f < quasi_running.size(); ++f)
    EXPECT_EQ(0, std::memcmp(quasi_running[f].data(), quasi_standing[f].data(), quasi_running[f].size() * sizeof(Float3)))
        << "frame " << f;
}

TEST(DynamicPlayback, AFifteenthOfASecondStepNeverExplodesOnTheCreature) {
  // Galloping at 15 Hz with one implicit step a frame, light to very heavy.
  const BuiltCreature& c = built_creature();
  if (!c.ok) GTEST_SKIP() << c.why;
  for (const double mass : {3.0, 1e3, 1e6}) {
    Playback p;
    p.rate = 15;
    p.mass = mass;
    p.seconds = 4;
    expect_bounded(c.asset, play(c.asset, c.asset.level_count() - 1, c.track, p),
                   ("creature, mass " + std::to_string(mass)).c_str());
  }
}
#endif

baker::TruthClip flag_truth(const content::Flag& f) {
  baker::TruthClip clip;
  clip.name = "small flag";
  clip.fps = f.fps;
  clip.mesh.rest = f.poses.rest;
  clip.mesh.triangles = f.poses.triangles;
  clip.mesh.examples = f.frames;
  return clip;
}

TEST(DynamicPlayback, TheFidelityHarnessMeasuresTheDynamicMode) {
  const content::Flag& f = baked_flag().flag;
  const baker::TruthClip clip = flag_truth(f);
  baker::FidelitySetup setup;
  setup.example_frames = f.example_frames;
  setup.feet.assign(f.corners.begin(), f.corners.end());
  setup.loops = 1;
  setup.stress = false;
  setup.oracle = false;
  baker::FidelityReport plain;
  ASSERT_TRUE(baker::measure_fidelity(clip, setup, &plain).ok());
  for (const baker::FidelityRow& r : plain.rows) EXPECT_NE(r.start, "dynamic") << "no mass, no dynamic rows";

  setup.dynamics.mass = 1e-3;
  setup.dynamics.max_step = 1.0 / 240.0;
  baker::FidelityReport report;
  ASSERT_TRUE(baker::measure_fidelity(clip, setup, &report).ok());
  std::int32_t dynamic = 0;
  for (const baker::FidelityRow& r : report.rows) {
    if (r.start != "dynamic") continue;
    ++dynamic;
    EXPECT_TRUE(std::isfinite(r.held_out.mean) && r.held_out.mean > 0.0);
    EXPECT_EQ(r.mean_iterations, 8.0) << "eight internal steps of one iteration a 30 Hz frame";
    // The warm quasi-static row of the same level is another measurement.
    for (const baker::FidelityRow& w : report.rows) {
      if (w.start == "warm" && w.level == r.level) {
        EXPECT_NE(w.held_out.mean, r.held_out.mean);
      }
    }
  }
  EXPECT_EQ(dynamic, static_cast<std::int32_t>(report.rows.size() - plain.rows.size()));
  EXPECT_GE(dynamic, 1);

  baker::TruthClip no_rate = clip;
  no_rate.fps = 0;
  EXPECT_EQ(baker::measure_fidelity(no_rate, setup, &report).code(), ErrorCode::kInvalidArgument);
}

}  // namespace
}  // namespace shellik

// One Gauss–Newton iteration per frame on a coarse level, the game loop of
// DESIGN.md §4, with the feet circling: the scenario of bench
// CoarseIteration/lion250 on the baker's 250-vertex lion. Its feet are
// single vertices at sharp, low-valence tips (one has three edges of about
// half the mesh's median length), so a frame's step of 0.5% of the body
// length strains them by up to 20%. Without a warm start that follows the
// motion, one iteration per frame falls behind once per circle (end energies
// up to 15 where the converged solution is ~0.1), and with a lagged factor it
// can fold for good. SolveSettings::predict_motion (opt-in; it does not help
// the smooth bars, see solver.h) keeps it on track.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <numbers>
#include <vector>

#include "shellik/baker/decimate.h"
#include "shellik/baker/bake.h"
#include "shellik/baker/import.h"
#include "shellik/content/selection.h"
#include "shellik/shell_model.h"
#include "shellik/solver.h"
#include "test_meshes.h"

namespace shellik {
namespace {

struct CoarseLion {
  baker::DecimatedMesh coarse;
  ShellModel model;
  std::vector<std::int32_t> feet;  // coarse vertices: FL, FR, BL, BR
  double body_length = 0;
};

bool load_coarse_lion(CoarseLion* out) {
  const std::string path = testing::shared_data_file("poses/sumner_lion_poses.glb");
  if (path.empty()) return false;
  PoseSet fine;
  const Status st = baker::import_pose_set_gltf(path, &fine);
  EXPECT_TRUE(st.ok()) << st.message();
  if (!st.ok()) return false;
  baker::register_examples_to_rest(&fine);  // Sumner places poses arbitrarily
  const auto feet = content::lowest_vertex_per_quadrant(fine.rest, Vec3::UnitY(), Vec3::UnitZ());
  baker::DecimateOptions options;
  options.target_vertices = 250;
  options.locked = feet;
  EXPECT_TRUE(baker::decimate(fine, options, &out->coarse).ok());
  EXPECT_TRUE(ShellModel::build(out->coarse.poses, &out->model).ok());
  double z_min = 1e300, z_max = -1e300;
  for (const Vec3& p : out->coarse.poses.rest) {
    z_min = std::min(z_min, p.z());
    z_max = std::max(z_max, p.z());
  }
  out->body_length = z_max - z_min;
  for (std::int32_t f : feet) out->feet.push_back(out->coarse.coarse_of_fine[static_cast<std::size_t>(f)]);
  return true;
}

struct Tracking {
  double mean_start = 0, max_end = 0;
};

// Lean the front feet sideways (solved to convergence), then circle them,
// one iteration per frame, 64 frames per circle.
Tracking track(const CoarseLion& lion, bool predict, std::int32_t refactor_interval, int frames) {
  SolverConfig config;
  config.hard_handles = lion.feet;
  config.solve_alpha = true;
  std::unique_ptr<Solver> solver;
  EXPECT_TRUE(Solver::create(lion.model, config, &solver).ok());
  Tracking out;
  if (!solver) return out;
  const auto& rest = lion.coarse.poses.rest;
  const double scale = lion.body_length / 4.0;  // the bench bar's motion, scaled to the lion
  const Vec3 lean(0.6, 0.0, -0.1);
  std::vector<Vec3> targets(4);
  auto place = [&](const Vec3& offset) {
    for (std::size_t i = 0; i < 4; ++i)
      targets[i] = rest[static_cast<std::size_t>(lion.feet[i])] + (i < 2 ? Vec3(scale * offset) : Vec3(Vec3::Zero()));
  };
  SolveInput input;
  input.handle_targets = targets;
  place(lean);
  // The motion prediction on the shell energy alone: these targets lean far
  // from every example, where the placement anchor's energy would dominate
  // the figures below and the restart test would reset the prediction.
  SolveSettings warmup;
  warmup.substeps = 10;
  warmup.max_iterations = 50;
  warmup.placement_anchor = 0.0;
  warmup.restart_from_blend = false;
  EXPECT_TRUE(solver->solve(input, warmup).status.ok());
  SolveSettings frame = frame_settings(1);
  frame.placement_anchor = 0.0;
  frame.restart_from_blend = false;
  frame.predict_motion = predict;
  frame.refactor_interval = refactor_interval;
  for (int f = 1; f <= frames; ++f) {
    const double phi = 2.0 * std::numbers::pi * f / 64.0;
    place(lean + 0.2 * Vec3(std::cos(phi) - 1.0, std::sin(phi), 0.0));
    const SolveResult r = solver->solve(input, frame);
    EXPECT_TRUE(r.status.ok()) << r.status.message();
    EXPECT_TRUE(std::isfinite(r.energy));
    out.mean_start += r.initial_energy / frames;
    out.max_end = std::max(out.max_end, r.energy);
  }
  return out;
}

TEST(FrameTracking, MotionPredictionKeepsTheCoarseLionOnTrack) {
  CoarseLion lion;
  if (!load_coarse_lion(&lion)) GTEST_SKIP() << "shared data poses/sumner_lion_poses.glb not found";
  ASSERT_EQ(lion.feet.size(), 4u);
  constexpr int kFrames = 256;  // four circles
  const Tracking plain = track(lion, false, 1, kFrames);
  const Tracking predicted = track(lion, true, 1, kFrames);
  const Tracking lagged = track(lion, true, 8, kFrames);
  std::cout << "start energy per frame (mean) / worst end energy: without prediction " << plain.mean_start
            << " / " << plain.max_end << ", with " << predicted.mean_start << " / " << predicted.max_end
            << ", with and a lagged factor " << lagged.mean_start << " / " << lagged.max_end << "\n";
  // Measured over 1,500 frames: without 10.8 / 14.9; with 0.13 / 0.16; lagged 0.13 / 0.21.
  EXPECT_GT(plain.max_end, 5.0);  // the failure the prediction removes is really there
  EXPECT_LT(predicted.max_end, 1.0);
  EXPECT_LT(lagged.max_end, 1.0);
  EXPECT_LT(predicted.mean_start, 0.1 * plain.mean_start);
}

}  // namespace
}  // namespace shellik

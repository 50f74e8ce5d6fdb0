// Convergence at full resolution on the largest shared pose set: the elephant
// (42,321 vertices, 10 examples), example-driven from the four feet, the
// scenario of bench FullRes/elephant (BENCHMARKS.md). Two solver settings made
// this solve converge, and a wrong value of either breaks this test:
// - the damping floor (SolveSettings::min_damping). At 1e-10 of diag(JᵀJ) it
//   damped the mesh's smoothest modes, whose curvature is near 1e-11 of the
//   diagonal: the energy then fell by 0.4% per iteration and 100 iterations
//   did not converge. At 1e-15 the solve converges in 24;
// - the line-search expansion (SolveSettings::max_step_expansions), which
//   takes it from 24 iterations to 18;
// and a third takes it further: ν falling tenfold after a full step, not
// threefold (solver.cpp), 18 -> 14 (19 without the expansion).
// About 15 s per solve in a release build on a 2-core VM.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <vector>

#include "shellik/baker/bake.h"
#include "shellik/baker/import.h"
#include "shellik/content/selection.h"
#include "shellik/shell_model.h"
#include "shellik/solver.h"
#include "test_meshes.h"

namespace shellik {
namespace {

struct ElephantScenario {
  PoseSet poses;
  ShellModel model;
  std::vector<std::int32_t> feet;
  std::vector<Vec3> targets;
};

// False if the shared file is absent; a file that is there must load.
bool load_elephant(ElephantScenario* s) {
  const std::string path = testing::shared_data_file("poses/sumner_elephant_poses.glb");
  if (path.empty()) return false;
  const Status st = baker::import_pose_set_gltf(path, &s->poses);
  EXPECT_TRUE(st.ok()) << st.message();
  if (!st.ok()) return false;
  baker::register_examples_to_rest(&s->poses);  // Sumner places poses arbitrarily
  EXPECT_TRUE(ShellModel::build(s->poses, &s->model).ok());
  const auto& rest = s->poses.rest;
  const auto feet = content::lowest_vertex_per_quadrant(rest, Vec3::UnitY(), Vec3::UnitZ());
  double z_min = rest.front().z(), z_max = z_min;
  for (const Vec3& p : rest) {
    z_min = std::min(z_min, p.z());
    z_max = std::max(z_max, p.z());
  }
  // The front feet step forward and up by 10% and 5% of the body length.
  const Vec3 front_offset(0.0, 0.05 * (z_max - z_min), 0.10 * (z_max - z_min));
  for (std::size_t i = 0; i < feet.size(); ++i) {
    EXPECT_NE(feet[i], kNoVertex);
    s->feet.push_back(feet[i]);
    const Vec3 p = rest[static_cast<std::size_t>(feet[i])];
    s->targets.push_back(i < 2 ? Vec3(p + front_offset) : p);
  }
  return true;
}

struct Outcome {
  SolveResult result;
  std::vector<double> trace;
};

Outcome solve_from_fitted_blend(const ElephantScenario& s, const SolveSettings& settings) {
  SolverConfig config;
  config.hard_handles = s.feet;
  config.solve_alpha = true;
  std::unique_ptr<Solver> solver;
  Outcome out;
  EXPECT_TRUE(Solver::create(s.model, config, &solver).ok());
  if (!solver) return out;
  EXPECT_TRUE(solver->reset_to_fitted_blend(s.targets).ok());
  out.trace.assign(static_cast<std::size_t>(settings.max_iterations), 0.0);
  SolveInput input;
  input.handle_targets = s.targets;
  input.energy_trace = out.trace;
  out.result = solver->solve(input, settings);
  out.trace.resize(static_cast<std::size_t>(std::max(0, out.result.iterations)));
  return out;
}

TEST(LargeMeshConvergence, ElephantExampleDrivenSolveConvergesAndExpansionSavesIterations) {
  ElephantScenario s;
  if (!load_elephant(&s)) GTEST_SKIP() << "shared data poses/sumner_elephant_poses.glb not found";
  ASSERT_EQ(s.feet.size(), 4u);
  SolveSettings settings;
  settings.max_iterations = 40;
  // Gauss–Newton's convergence on the shell energy, as the iteration counts
  // recorded in BENCHMARKS.md (FullRes) were measured: the front feet move
  // away from every example, where the placement anchor would hold the
  // minimum's energy well above zero (issue 12).
  settings.placement_anchor = 0.0;
  settings.restart_from_blend = false;
  const Outcome with = solve_from_fitted_blend(s, settings);
  settings.max_step_expansions = 0;
  const Outcome without = solve_from_fitted_blend(s, settings);
  for (const Outcome* o : {&with, &without}) {
    const SolveResult& r = o->result;
    ASSERT_TRUE(r.status.ok()) << r.status.message();
    std::cout << (o == &with ? "with" : "without") << " expansion: " << r.iterations << " iterations, energy "
              << r.initial_energy << " -> " << r.energy << ", converged " << r.converged << "\n";
    EXPECT_TRUE(r.converged);
    EXPECT_TRUE(std::isfinite(r.energy));
    EXPECT_EQ(r.max_handle_error, 0.0);
    // The fitted blend starts at ~2,500; the minimum is ~3.52.
    EXPECT_LT(r.energy, 2e-3 * r.initial_energy);
    double previous = r.initial_energy;
    for (double e : o->trace) {
      EXPECT_LE(e, previous);
      previous = e;
    }
  }
  // Measured: 14 with, 19 without (AVX2 kernels; BENCHMARKS.md). With ν
  // falling threefold per step it was 18 with, 24 without.
  EXPECT_LE(with.result.iterations, 16);
  EXPECT_LT(with.result.iterations, without.result.iterations);
  // Both reach the same minimum.
  EXPECT_NEAR(with.result.energy, without.result.energy, 1e-4 * without.result.energy);
}

}  // namespace
}  // namespace shellik

// Nonlinear interpolation in the shell's shape space against a linear vertex
// blend, between the straight bar and the bar bent by 180 degrees.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "shellik/content/shapes.h"
#include "shell_checks.h"
#include "shellik/solver.h"

namespace shellik {
namespace {

TEST(Interpolation, NonlinearKeepsEdgeLengthsWhereALinearBlendDoesNot) {
  const PoseSet all = content::make_bar_pose_set();
  std::size_t bend = 0;
  while (all.names[bend] != "bend_180") ++bend;
  PoseSet poses;
  poses.rest = all.rest;
  poses.triangles = all.triangles;
  poses.examples = {all.examples[bend]};
  poses.names = {"bend_180"};
  ShellModel model;
  ASSERT_TRUE(ShellModel::build(poses, &model).ok());
  std::unique_ptr<Solver> solver;
  ASSERT_TRUE(Solver::create(model, {}, &solver).ok());
  const std::vector<double> half = {0.5};
  SolveInput input;
  input.alpha = half;
  SolveSettings settings;
  settings.substeps = 5;
  const SolveResult r = solver->solve(input, settings);
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  EXPECT_TRUE(r.converged);

  std::vector<Vec3> linear(poses.rest.size());
  for (std::size_t v = 0; v < linear.size(); ++v) linear[v] = 0.5 * (poses.rest[v] + poses.examples[0][v]);
  const double shell = testing::fraction_of_edges_at_interpolated_length(model, solver->positions(), half);
  const double blend = testing::fraction_of_edges_at_interpolated_length(model, linear, half);
  std::cout << "edges within 1% of the interpolated length at t = 0.5: shell solve "
            << 100 * shell << "%, linear vertex blend " << 100 * blend << "%\n";
  EXPECT_GE(shell, 0.99);
  EXPECT_LT(blend, 0.9);
}

}  // namespace
}  // namespace shellik

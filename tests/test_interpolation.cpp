// Nonlinear interpolation in the shell's shape space against a linear vertex
// blend, between the straight bar and the bar bent by 180 degrees.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "shellik/content/shapes.h"
#include "shellik/solver.h"

namespace shellik {
namespace {

// Fraction of edges whose length is within 1% of the ideal interpolated length.
double fraction_within_one_percent(const ShellModel& model, std::span<const Vec3> x, double t) {
  int good = 0;
  for (std::int32_t e = 0; e < model.edge_count(); ++e) {
    const EdgeStencil& s = model.topology().edges()[static_cast<std::size_t>(e)];
    const double ideal = model.rest_length()[static_cast<std::size_t>(e)] + t * model.length_delta(e)[0];
    const double l = (x[static_cast<std::size_t>(s.p2)] - x[static_cast<std::size_t>(s.p1)]).norm();
    if (std::abs(l - ideal) <= 0.01 * ideal) ++good;
  }
  return static_cast<double>(good) / model.edge_count();
}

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
  const double shell = fraction_within_one_percent(model, solver->positions(), 0.5);
  const double blend = fraction_within_one_percent(model, linear, 0.5);
  std::cout << "edges within 1% of the interpolated length at t = 0.5: shell solve "
            << 100 * shell << "%, linear vertex blend " << 100 * blend << "%\n";
  EXPECT_GE(shell, 0.99);
  EXPECT_LT(blend, 0.9);
}

}  // namespace
}  // namespace shellik

// The bar of the robustness tests: bottom ring frozen, top ring a hard handle.
#pragma once

#include <memory>
#include <vector>

#include "shellik/content/selection.h"
#include "shellik/content/shapes.h"
#include "shellik/solver.h"

namespace shellik::testing {

struct BarScenario {
  PoseSet bar;
  ShellModel model;
  std::vector<std::int32_t> bottom, top;
  std::unique_ptr<Solver> solver;

  // Builds the bar (with or without its example poses) and the solver.
  Status init(bool with_examples, bool solve_alpha,
              LinearSolver linear = LinearSolver::kBlockCholesky) {
    const content::BarParams params;
    bar = with_examples ? content::make_bar_pose_set(params) : content::make_bar(params);
    if (Status s = ShellModel::build(bar, &model); !s.ok()) return s;
    const double half_ring = 0.5 * params.length / (params.rings - 1);
    bottom = content::vertices_with_axis_coord_below(bar.rest, Vec3::UnitZ(), half_ring);
    top = content::vertices_with_axis_coord_above(bar.rest, Vec3::UnitZ(), params.length - half_ring);
    SolverConfig config;
    config.frozen = bottom;
    config.hard_handles = top;
    config.solve_alpha = solve_alpha;
    config.linear_solver = linear;
    return Solver::create(model, config, &solver);
  }

  std::vector<Vec3> top_of(const std::vector<Vec3>& pose) const {
    std::vector<Vec3> out;
    for (std::int32_t v : top) out.push_back(pose[static_cast<std::size_t>(v)]);
    return out;
  }
};

}  // namespace shellik::testing

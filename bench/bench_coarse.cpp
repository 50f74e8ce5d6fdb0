// CoarseIteration/<n>/<linear solver>: the cost of one real-time Gauss–Newton
// iteration on a coarse mesh of about n vertices with 9 examples and 4 hard
// handles, example-driven (the per-frame work of DESIGN.md §4). Goal: at most
// 0.3 ms per iteration at 250 vertices on one core.
//
// Scenario (scenarios.h, BENCHMARKS.md): a bar of length 4 with 9 examples,
// bottom ring frozen, 4 hard handles a quarter turn apart on the top ring.
// Before timing, the handles are moved (substeps = 10, up to 50 iterations) to
// the working point rest + kLean, so the bar leans and α is away from zero.
// Then every benchmark iteration is one frame: the handles advance by 1/64 of
// a circle of radius kCircleRadius about the working point (in the x–y plane,
// i.e. ~0.02 length units per frame) and the solver runs one warm-started
// iteration, SolveSettings{max_iterations = 1}. Nothing is reset between frames.
//
// Counters: the per-iteration phase split in ms (assembly, factorization,
// back-substitution, line search), gn_iterations (per frame: 1 unless the
// stopping test fired first), warmup_energy (at the working point, after the
// untimed warm-up), energy after the last frame, mean_frame_energy and
// max_frame_energy (over all frames of the run), converged_energy (untimed: a
// full solve at the last frame's targets, to show the lag of one iteration per
// frame), vertices.
//
// Memory/<n>/<linear solver>: Solver::memory_bytes() of the same solvers.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "scenarios.h"

namespace shellik::bench {
namespace {

const Vec3 kLean(0.6, 0.0, -0.1);
constexpr double kCircleRadius = 0.2;
constexpr int kFramesPerCircle = 64;

// predict: SolveSettings::predict_motion for the frames (the `predicted` rows).
void coarse_iteration(benchmark::State& state, const Scenario& scenario, LinearSolverKind kind,
                      bool predict = false) {
  std::unique_ptr<Solver> solver = make_solver(state, scenario, kind.solver);
  if (!solver) return;

  const std::vector<Vec3>& base = scenario.targets;  // the handles' rest positions
  std::vector<Vec3> targets(base.size());
  SolveInput input;
  input.handle_targets = targets;

  auto weight = [&](std::size_t i) {
    return scenario.motion_scale * (scenario.handle_motion.empty() ? 1.0 : scenario.handle_motion[i]);
  };
  // Untimed: bring the mesh to its working point.
  for (std::size_t i = 0; i < base.size(); ++i) targets[i] = base[i] + weight(i) * kLean;
  SolveSettings warmup;
  warmup.substeps = 10;
  warmup.max_iterations = 50;
  const SolveResult warm = solver->solve(input, warmup);
  if (!warm.status.ok()) {
    static std::string message;
    message = scenario.name + ": warm-up solve failed: " + warm.status.message();
    state.SkipWithError(message.c_str());
    return;
  }

  SolveSettings settings;
  settings.max_iterations = 1;
  settings.refactor_interval = kind.refactor_interval;
  settings.predict_motion = predict;
  SolveTimings sum;
  SolveResult result;
  double gn_iterations = 0, energy_sum = 0, energy_max = 0;
  int frame = 0;
  for (auto _ : state) {
    ++frame;
    const double phi = 2.0 * std::numbers::pi * frame / kFramesPerCircle;
    const Vec3 offset = kLean + kCircleRadius * Vec3(std::cos(phi) - 1.0, std::sin(phi), 0.0);
    for (std::size_t i = 0; i < base.size(); ++i) targets[i] = base[i] + weight(i) * offset;
    result = solver->solve(input, settings);
    if (skip_if_failed(state, scenario, result)) break;
    accumulate(&sum, result.timings);
    gn_iterations += result.iterations;
    energy_sum += result.energy;
    energy_max = std::max(energy_max, result.energy);
  }
  if (state.error_occurred()) return;

  state.counters["vertices"] = scenario.model.vertex_count();
  state.counters["factorizations"] = benchmark::Counter(sum.factorizations, benchmark::Counter::kAvgIterations);
  state.counters["cg_iterations"] = benchmark::Counter(sum.cg_iterations, benchmark::Counter::kAvgIterations);
  state.counters["gn_iterations"] = benchmark::Counter(gn_iterations, benchmark::Counter::kAvgIterations);
  state.counters["warmup_energy"] = warm.energy;  // at the working point, before the frames
  state.counters["energy"] = result.energy;         // after the last frame
  // How well the frames track, over all of this run's frames: a frame that
  // falls behind (or a fold) shows in the worst one.
  state.counters["mean_frame_energy"] = energy_sum / std::max(frame, 1);
  state.counters["max_frame_energy"] = energy_max;
  // Untimed: how far one iteration per frame lags behind the converged answer
  // at the last frame's targets.
  SolveSettings full;
  full.max_iterations = 100;
  state.counters["converged_energy"] = solver->solve(input, full).energy;
  set_phase_counters(state, sum);
}

void coarse_memory(benchmark::State& state, CoarseSize size, LinearSolver linear) {
  memory_benchmark(state, coarse_scenario(size), linear);
}

const bool registered = [] {
  for (const CoarseSize& size : coarse_sizes()) {
    for (const LinearSolverKind& kind : kLinearSolverKinds) {
      if (!Solver::has_linear_solver(kind.solver)) continue;
      const std::string suffix = std::to_string(size.nominal) + "/" + kind.name;
      benchmark::RegisterBenchmark(("CoarseIteration/" + suffix).c_str(),
                                   [size, kind](benchmark::State& st) { coarse_iteration(st, coarse_scenario(size), kind); })
          ->Unit(benchmark::kMillisecond);
      if (kind.refactor_interval == 1)
        benchmark::RegisterBenchmark(("Memory/" + suffix).c_str(), coarse_memory, size, kind.solver)
            ->Iterations(1);
    }
  }
  for (std::int32_t vertices : {150, 250, 500})
    for (const LinearSolverKind& kind : kLinearSolverKinds) {
      if (!Solver::has_linear_solver(kind.solver)) continue;
      benchmark::RegisterBenchmark(("CoarseIteration/lion" + std::to_string(vertices) + "/" + kind.name).c_str(),
                                   [vertices, kind](benchmark::State& st) {
                                     coarse_iteration(st, coarse_lion_scenario(vertices), kind);
                                   })
          ->Unit(benchmark::kMillisecond);
    }
  // The opt-in motion prediction on the fresh-factor path (docs/DECISIONS.md):
  // what it costs per frame and how well the frames track with it.
  const LinearSolverKind block = kLinearSolverKinds[0];
  for (const CoarseSize& size : coarse_sizes())
    if (size.nominal <= 500)
      benchmark::RegisterBenchmark(("CoarseIteration/" + std::to_string(size.nominal) + "/predicted").c_str(),
                                   [size, block](benchmark::State& st) {
                                     coarse_iteration(st, coarse_scenario(size), block, true);
                                   })
          ->Unit(benchmark::kMillisecond);
  for (std::int32_t vertices : {150, 250, 500})
    benchmark::RegisterBenchmark(("CoarseIteration/lion" + std::to_string(vertices) + "/predicted").c_str(),
                                 [vertices, block](benchmark::State& st) {
                                   coarse_iteration(st, coarse_lion_scenario(vertices), block, true);
                                 })
        ->Unit(benchmark::kMillisecond);
  return true;
}();

}  // namespace
}  // namespace shellik::bench

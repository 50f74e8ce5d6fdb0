// FullRes/<model>/<linear solver>: one full-resolution solve to convergence, as
// in the paper's timing table (helix 612 vertices 18 ms, lion 5k 377 ms,
// elephant 42k 3.1 s). Scenarios: scenarios.h and BENCHMARKS.md.
//
// Each benchmark iteration starts from rest (Solver::reset(): α = 0, rest
// positions; cheap next to a solve and timed with it) and runs one solve with
// SolveSettings{max_iterations = 100, substeps = 1, default tolerances}
// towards the scenario's fixed handle targets. The solver itself (pattern,
// symbolic analysis) is created once, outside the timed loop.
//
// Counters: gn_iterations (Gauss–Newton iterations per solve), converged
// (1 when the solve met its stopping test), initial_energy / energy (at the
// start / end of the solve), max_handle_error, alpha_max / alpha_sum (of the
// final α, example-driven scenarios), and the per-solve phase split of
// SolveResult::timings in ms.
//
// Memory/<model>/<linear solver>: Solver::memory_bytes() for the same solvers.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "scenarios.h"

namespace shellik::bench {
namespace {

using ScenarioGetter = const Scenario& (*)();

struct FullResCase {
  const char* name;
  ScenarioGetter scenario;
  std::int64_t iterations;  // fixed benchmark iterations; 0 = let the library choose
};

constexpr FullResCase kCases[] = {
    {"helix", &helix_scenario, 0},
    {"lion", &lion_scenario, 0},
    {"elephant", &elephant_scenario, 1},  // seconds per solve
};

SolveSettings full_res_settings() {
  SolveSettings settings;
  settings.max_iterations = 100;
  settings.substeps = 1;
  return settings;
}

void full_res_solve(benchmark::State& state, ScenarioGetter get, LinearSolverKind kind) {
  const Scenario& scenario = get();
  std::unique_ptr<Solver> solver = make_solver(state, scenario, kind.solver);
  if (!solver) return;
  SolveSettings settings = full_res_settings();
  settings.refactor_interval = kind.refactor_interval;
  SolveInput input;
  input.handle_targets = scenario.targets;

  SolveTimings sum;
  SolveResult result;
  double gn_iterations = 0;
  for (auto _ : state) {
    solver->reset();
    result = solver->solve(input, settings);
    if (skip_if_failed(state, scenario, result)) break;
    accumulate(&sum, result.timings);
    gn_iterations += result.iterations;
  }
  if (state.error_occurred()) return;

  const auto avg = benchmark::Counter::kAvgIterations;
  state.counters["vertices"] = scenario.model.vertex_count();
  state.counters["gn_iterations"] = benchmark::Counter(gn_iterations, avg);
  state.counters["converged"] = result.converged ? 1.0 : 0.0;
  state.counters["stalled"] = result.stalled ? 1.0 : 0.0;
  state.counters["factorizations"] = benchmark::Counter(sum.factorizations, avg);
  state.counters["cg_iterations"] = benchmark::Counter(sum.cg_iterations, avg);
  state.counters["initial_energy"] = result.initial_energy;
  state.counters["energy"] = result.energy;
  state.counters["max_handle_error"] = result.max_handle_error;
  if (scenario.solve_alpha) {
    double alpha_max = 0, alpha_sum = 0;
    for (double a : solver->alpha()) {
      alpha_max = std::max(alpha_max, std::abs(a));
      alpha_sum += a;
    }
    state.counters["alpha_max"] = alpha_max;
    state.counters["alpha_sum"] = alpha_sum;
  }
  set_phase_counters(state, sum);
}

void full_res_memory(benchmark::State& state, ScenarioGetter get, LinearSolver linear) {
  memory_benchmark(state, get(), linear);
}

const bool registered = [] {
  for (const FullResCase& c : kCases) {
    for (const LinearSolverKind& kind : kLinearSolverKinds) {
      const std::string suffix = std::string(c.name) + "/" + kind.name;
      auto* b = benchmark::RegisterBenchmark(("FullRes/" + suffix).c_str(), full_res_solve,
                                             c.scenario, kind);
      b->Unit(benchmark::kMillisecond);
      if (c.iterations > 0) b->Iterations(c.iterations);
      if (kind.refactor_interval == 1)  // a lagged solver holds the same memory
        benchmark::RegisterBenchmark(("Memory/" + suffix).c_str(), full_res_memory, c.scenario,
                                     kind.solver)
            ->Iterations(1);
    }
  }
  return true;
}();

}  // namespace
}  // namespace shellik::bench

// FullRes/<model>/<linear solver>: one full-resolution solve to convergence, as
// in the paper's timing table (helix 612 vertices 18 ms, lion 5k 377 ms,
// elephant 42k 3.1 s). Scenarios: scenarios.h and BENCHMARKS.md.
//
// Each benchmark iteration starts over and runs one solve with
// SolveSettings{max_iterations = 100, substeps = 1, default tolerances}
// towards the scenario's fixed handle targets. The start is the library's cold
// start, timed with the solve: rest for the helix (Solver::reset()), the
// linear blend fitted to the feet for the example-driven lion and elephant
// (Solver::reset_to_fitted_blend, what Instance does on its first frame).
// The solver itself (pattern, symbolic analysis) is created once, outside
// the timed loop.
//
// FullRes/<model>/hierarchical (needs the baker): the model baked with the
// levels {whole shell, 500, 150} (untimed), then per benchmark iteration: the
// 150-vertex instance from its cold start, Instance::start_from to the 500,
// solve, start_from to the whole shell and solve there with the settings
// above (block factorisation). The counters describe the full-resolution
// solve; the time is the whole chain.
// FullRes/<model>/instance: the same baked whole-shell level through an
// Instance from its cold start (fitted blend, rigidly aligned): the chain's
// like-for-like baseline. The _cholmod rows (SHELLIK_WITH_CHOLMOD builds):
// the same with LinearSolver::kCholmod at the whole-shell level.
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
#include <cstdlib>
#include <map>
#include <memory>
#include <span>
#include <string>

#include "scenarios.h"
#if SHELLIK_BENCH_HAVE_BAKER
#include "shellik/asset.h"
#include "shellik/baker/bake.h"
#include "shellik/instance.h"
#endif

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
  // Experiments: SHELLIK_ANCHOR overrides the placement anchor's η,
  // SHELLIK_SHADOW the shadow's interval (0: off).
  if (const char* eta = std::getenv("SHELLIK_ANCHOR")) settings.placement_anchor = std::atof(eta);
  if (const char* shadow = std::getenv("SHELLIK_SHADOW")) settings.shadow_interval = std::atoi(shadow);
  return settings;
}

void set_solve_counters(benchmark::State& state, const Scenario& scenario, const SolveResult& result,
                        const SolveTimings& sum, double gn_iterations, std::span<const double> alpha) {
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
    for (double a : alpha) {
      alpha_max = std::max(alpha_max, std::abs(a));
      alpha_sum += a;
    }
    state.counters["alpha_max"] = alpha_max;
    state.counters["alpha_sum"] = alpha_sum;
  }
  set_phase_counters(state, sum);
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
    if (scenario.solve_alpha) {
      if (Status s = solver->reset_to_fitted_blend(scenario.targets); !s.ok()) {
        state.SkipWithError(s.message());
        break;
      }
    } else {
      solver->reset();
    }
    result = solver->solve(input, settings);
    if (skip_if_failed(state, scenario, result)) break;
    accumulate(&sum, result.timings);
    gn_iterations += result.iterations;
  }
  if (state.error_occurred()) return;

  set_solve_counters(state, scenario, result, sum, gn_iterations, solver->alpha());
}

#if SHELLIK_BENCH_HAVE_BAKER
// The scenario's mesh baked with its hard handles (one handle per vertex, in
// scenario order) and the levels {whole shell, 500, 150}.
struct BakedScenario {
  std::vector<std::byte> bytes;
  Asset asset;
  std::vector<HandleTarget> targets;
  std::string error;
};

const BakedScenario& baked(const Scenario& scenario) {
  static std::map<const Scenario*, std::unique_ptr<BakedScenario>> cache;
  auto& slot = cache[&scenario];
  if (slot) return *slot;
  slot = std::make_unique<BakedScenario>();
  baker::BakeDescription d;
  d.levels = {1 << 20, 500, 150};  // a count above the mesh's keeps the whole shell as level 0
  for (std::size_t h = 0; h < scenario.hard_handles.size(); ++h) {
    baker::HandleSpec spec;
    spec.name = "handle" + std::to_string(h);
    spec.vertices = {scenario.hard_handles[h]};
    d.handles.push_back(spec);
    slot->targets.push_back({static_cast<std::int32_t>(h), HandleTarget::Kind::kPoint, scenario.targets[h]});
  }
  Status s = baker::bake(scenario.poses, {}, d, &slot->bytes, nullptr);
  if (s.ok()) s = Asset::open(slot->bytes, &slot->asset);
  if (!s.ok()) slot->error = scenario.name + ": " + s.message();
  return *slot;
}

// through_hierarchy: 150 -> 500 -> whole shell; else the whole-shell Instance
// alone from its cold start (the like-for-like baseline of the chain).
void baked_solve(benchmark::State& state, ScenarioGetter get, bool through_hierarchy, LinearSolver finest) {
  const Scenario& scenario = get();
  if (!scenario.ok()) {
    state.SkipWithError(scenario.error.c_str());
    return;
  }
  const BakedScenario& b = baked(scenario);
  if (!b.error.empty()) {
    state.SkipWithError(b.error.c_str());
    return;
  }
  std::vector<std::unique_ptr<Instance>> chain(b.asset.level_count());  // finest first
  for (std::uint32_t l = 0; l < b.asset.level_count(); ++l) {
    InstanceConfig config;
    config.level = l;
    config.solve_alpha = scenario.solve_alpha;
    if (l == 0) config.linear_solver = finest;
    if (Status s = Instance::create(b.asset, config, &chain[l]); !s.ok()) {
      state.SkipWithError(s.message());
      return;
    }
  }
  if (!through_hierarchy) chain.resize(1);
  Instance& coarsest = *chain.back();
  if (Status s = coarsest.set_targets(b.targets); !s.ok()) {
    state.SkipWithError(s.message());
    return;
  }
  const SolveSettings settings = full_res_settings();
  // SHELLIK_FINE_ANCHOR: the placement anchor's η at the whole-shell level
  // of the chain only (the coarse levels keep `settings`).
  SolveSettings finest_settings = settings;
  if (const char* eta = std::getenv("SHELLIK_FINE_ANCHOR"); eta && through_hierarchy)
    finest_settings.placement_anchor = std::atof(eta);
  SolveTimings sum;
  SolveResult result;
  double gn_iterations = 0;
  for (auto _ : state) {
    coarsest.reset();
    SolveResult r = coarsest.solve(settings);
    for (std::size_t l = chain.size() - 1; l-- > 0 && r.status.ok();) {
      if (Status s = chain[l]->start_from(*chain[l + 1]); !s.ok()) r.status = s;
      else r = chain[l]->solve(l == 0 ? finest_settings : settings);
    }
    if (skip_if_failed(state, scenario, r)) break;
    result = r;
    accumulate(&sum, result.timings);
    gn_iterations += result.iterations;
  }
  if (state.error_occurred()) return;
  set_solve_counters(state, scenario, result, sum, gn_iterations, chain.front()->alpha());
}
#endif

void full_res_memory(benchmark::State& state, ScenarioGetter get, LinearSolver linear) {
  memory_benchmark(state, get(), linear);
}

const bool registered = [] {
  for (const FullResCase& c : kCases) {
    for (const LinearSolverKind& kind : kLinearSolverKinds) {
      if (!Solver::has_linear_solver(kind.solver)) continue;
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
#if SHELLIK_BENCH_HAVE_BAKER
    if (std::string(c.name) != "helix") {  // the helix has no examples to bake
      for (const LinearSolver finest : {LinearSolver::kBlockCholesky, LinearSolver::kCholmod}) {
        if (!Solver::has_linear_solver(finest)) continue;
        for (const bool through : {true, false}) {
          const std::string name = std::string("FullRes/") + c.name + (through ? "/hierarchical" : "/instance") +
                                   (finest == LinearSolver::kCholmod ? "_cholmod" : "");
          auto* b = benchmark::RegisterBenchmark(name.c_str(), baked_solve, c.scenario, through, finest);
          b->Unit(benchmark::kMillisecond);
          if (c.iterations > 0) b->Iterations(c.iterations);
        }
      }
    }
#endif
  }
  return true;
}();

}  // namespace
}  // namespace shellik::bench

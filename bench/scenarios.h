// The fixed benchmark scenarios of bench_solver (documented in BENCHMARKS.md).
//
// Each scenario is a model, the solver configuration that goes with it (hard
// handles, frozen vertices, mode) and the handle targets to solve for. They
// are built once per process, lazily, so that a filtered run loads only the
// meshes it needs; a Scenario's address is stable for the process's life
// (a Solver keeps a reference to its model).
#pragma once

#include <benchmark/benchmark.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "shellik/pose_set.h"
#include "shellik/shell_model.h"
#include "shellik/solver.h"

namespace shellik::bench {

struct Scenario {
  std::string name;
  PoseSet poses;
  ShellModel model;
  std::vector<std::int32_t> hard_handles;  // in the order of `targets`
  std::vector<std::int32_t> frozen;
  bool solve_alpha = false;
  std::vector<Vec3> targets;  // one per hard handle (full-resolution scenarios)
  // Coarse per-frame motion: its size relative to the bar's, and which handles
  // follow it (empty: all of them).
  double motion_scale = 1.0;
  std::vector<double> handle_motion;
  std::string error;          // non-empty: the scenario could not be built (data missing, ...)

  bool ok() const { return error.empty(); }
  SolverConfig config(LinearSolver linear) const;
};

// Full-resolution scenarios (bench_full_res.cpp).
//   helix     make_helix() (612 vertices, no examples: deformation mode); ring 0
//             frozen, the last ring's 12 vertices hard handles translated
//             rigidly by (+0.2, 0, +0.3).
//   lion      sumner_lion_poses.glb (5,000 vertices, 9 examples), example-driven.
//   elephant  sumner_elephant_poses.glb (42,321 vertices, 10 examples), example-driven.
// For the lion and the elephant the hard handles are the four feet
// (content::lowest_vertex_per_quadrant, up = +y, forward = +z; order FL, FR,
// BL, BR); the front feet move by (0, +5%, +10%) of the rest pose's extent
// along z (the body length), the back feet stay where they are.
const Scenario& helix_scenario();
const Scenario& lion_scenario();
const Scenario& elephant_scenario();

// Coarse bars for the per-iteration cost (bench_coarse.cpp): a bar (length 4,
// radius 0.5) of segments x rings vertices, 9 examples (bends, twists,
// stretches), bottom ring frozen, 4 hard handles on the top ring (every
// quarter turn), example-driven. `nominal` is one of coarse_sizes().
struct CoarseSize {
  std::int32_t nominal, segments, rings;
};
const std::vector<CoarseSize>& coarse_sizes();
const Scenario& coarse_scenario(const CoarseSize& size);

// The baker's decimated lion (baker::decimate of sumner_lion_poses.glb to
// `vertices`, the four feet locked), 9 examples, example-driven, the four feet
// as hard handles; per frame the front feet move (motion_scale = the body
// length / the bar's length 4), the back feet stay.
const Scenario& coarse_lion_scenario(std::int32_t vertices);

// The linear solver paths, with the names used in benchmark names: a fresh
// block factorisation every iteration, the block factor lagged over 8
// iterations (conjugate gradients in between), the simplicial reference, the
// block factorisation with its portable kernels (no AVX2), and CHOLMOD's
// supernodal factorisation (SHELLIK_WITH_CHOLMOD builds).
struct LinearSolverKind {
  LinearSolver solver;
  const char* name;
  std::int32_t refactor_interval;  // SolveSettings::refactor_interval
};
inline constexpr LinearSolverKind kLinearSolverKinds[] = {
    {LinearSolver::kBlockCholesky, "block", 1},
    {LinearSolver::kBlockCholesky, "lagged", 8},
    {LinearSolver::kSimplicialLDLT, "simplicial", 1},
    {LinearSolver::kBlockCholeskyPortable, "portable", 1},
    {LinearSolver::kCholmod, "cholmod", 1},  // only registered where the build has it
};

// Creates a solver for the scenario, or calls state.SkipWithError and returns null.
std::unique_ptr<Solver> make_solver(benchmark::State& state, const Scenario& scenario,
                                    LinearSolver linear);

// If the solve failed, calls state.SkipWithError with the scenario's name and
// the solver's message and returns true.
bool skip_if_failed(benchmark::State& state, const Scenario& scenario, const SolveResult& result);

// Adds one solve's phase times to running sums.
void accumulate(SolveTimings* sum, const SolveTimings& t);

// Reports summed phase times as per-benchmark-iteration averages (ms), plus their total.
void set_phase_counters(benchmark::State& state, const SolveTimings& sum);

// Memory/...: creates a solver, runs one Gauss–Newton iteration (so that
// everything a solve touches is sized) and reports Solver::memory_bytes() as
// the counters bytes and bytes_per_vertex.
void memory_benchmark(benchmark::State& state, const Scenario& scenario, LinearSolver linear);

}  // namespace shellik::bench

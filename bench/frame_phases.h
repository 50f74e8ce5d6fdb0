// A frame's cost by phase (issue 32): the SolveTimings of many frames summed,
// and reported as Google Benchmark counters, milliseconds per frame. Shared by
// bench_frame and bench_crowd so that their tables have the same columns.
#pragma once

#include <benchmark/benchmark.h>

#include <algorithm>

#include "shellik/solver.h"

namespace shellik::bench {

struct FramePhases {
  SolveTimings sum;
  double frames = 0;
  double iterations = 0;  // warm + shadow

  void add(const SolveResult& r) {
    const SolveTimings& t = r.timings;
    sum.start_ms += t.start_ms;
    sum.assembly_ms += t.assembly_ms;
    sum.factorization_ms += t.factorization_ms;
    sum.back_substitution_ms += t.back_substitution_ms;
    sum.line_search_ms += t.line_search_ms;
    sum.shadow_ms += t.shadow_ms;
    sum.solve_ms += t.solve_ms;
    sum.frame_fit_ms += t.frame_fit_ms;
    sum.upsample_ms += t.upsample_ms;
    sum.factorizations += t.factorizations;
    iterations += r.iterations + r.shadow_iterations;
    frames += 1;
  }

  // Each phase once: the restart test, the iterations' four phases, the
  // shadow beyond its iterations, the rest of the solve (checks,
  // bookkeeping), the frame fit and the upsampling.
  void set_counters(benchmark::State& state) const {
    const double f = std::max(1.0, frames);
    const SolveTimings& s = sum;
    const double named = s.start_ms + s.assembly_ms + s.factorization_ms + s.back_substitution_ms +
                         s.line_search_ms + s.shadow_ms;
    state.counters["p_restart_ms"] = s.start_ms / f;
    state.counters["p_assembly_ms"] = s.assembly_ms / f;
    state.counters["p_factor_ms"] = s.factorization_ms / f;
    state.counters["p_solves_ms"] = s.back_substitution_ms / f;
    state.counters["p_linesearch_ms"] = s.line_search_ms / f;
    state.counters["p_shadow_ms"] = s.shadow_ms / f;
    state.counters["p_other_ms"] = std::max(0.0, s.solve_ms - named) / f;
    state.counters["p_frame_fit_ms"] = s.frame_fit_ms / f;
    state.counters["p_upsample_ms"] = s.upsample_ms / f;
    state.counters["p_total_ms"] = (s.solve_ms + s.frame_fit_ms + s.upsample_ms) / f;
    state.counters["factorizations"] = s.factorizations / f;
    state.counters["gn_iterations"] = iterations / f;
  }
};

}  // namespace shellik::bench

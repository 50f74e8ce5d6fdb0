// bench_fidelity: fidelity against ground truth on every in-house truth set
// (bench/truth_sets.h), one table per set and level: shellik, the oracle and
// the linear blend, mean and max vertex error in % of the diagonal, unaligned
// and rigidly aligned, cold and warm, first and second loop, feet only and
// feet + root. Not a timing benchmark: quality, with the solver's defaults.
//
//   bench_fidelity [SET ...]        (default: every set whose data is present)
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "truth_sets.h"

int main(int argc, char** argv) {
  using namespace shellik;
  std::vector<std::string> sets(argv + 1, argv + argc);
  if (sets.empty()) sets = truth_sets::names();
  int failures = 0;
  for (const std::string& name : sets) {
    if (!truth_sets::available(name, SHELLIK_SHARED_DATA_DIR)) {
      std::printf("%s: skipped (its data is not in %s)\n\n", name.c_str(), SHELLIK_SHARED_DATA_DIR);
      continue;
    }
    truth_sets::TruthSet set;
    baker::FidelityReport report;
    Status s = truth_sets::load(name, SHELLIK_SHARED_DATA_DIR, &set);
    // Experiments: SHELLIK_ANCHOR overrides the placement anchor's η,
    // SHELLIK_RIDGE the blend ridge, SHELLIK_CARRY=0 drops the carried start,
    // SHELLIK_WARM_ITERATIONS the warm rows' iterations per frame (default 1),
    // SHELLIK_RHO the α regulariser's weight; SHELLIK_SHADOW, SHELLIK_ADOPT,
    // SHELLIK_SHADOW_REST below.
    if (const char* eta = std::getenv("SHELLIK_ANCHOR")) {
      set.setup.cold_settings.placement_anchor = std::atof(eta);
      set.setup.warm_settings.placement_anchor = std::atof(eta);
    }
    if (const char* ridge = std::getenv("SHELLIK_RIDGE")) {
      set.setup.cold_settings.blend_ridge = std::atof(ridge);
      set.setup.warm_settings.blend_ridge = std::atof(ridge);
    }
    if (const char* carry = std::getenv("SHELLIK_CARRY")) {  // 0: no carried warm start
      set.setup.cold_settings.carry_warm_start = std::atoi(carry) != 0;
      set.setup.warm_settings.carry_warm_start = std::atoi(carry) != 0;
    }
    if (const char* rho = std::getenv("SHELLIK_RHO")) {  // the α regulariser's weight
      set.setup.cold_settings.alpha_regularization = std::atof(rho);
      set.setup.warm_settings.alpha_regularization = std::atof(rho);
    }
    // SHELLIK_SHADOW the shadow's interval (0: off), SHELLIK_ADOPT=0 keeps it measuring only.
    if (const char* shadow = std::getenv("SHELLIK_SHADOW")) {
      set.setup.cold_settings.shadow_interval = std::atoi(shadow);
      set.setup.warm_settings.shadow_interval = std::atoi(shadow);
    }
    if (const char* adopt = std::getenv("SHELLIK_ADOPT")) {
      set.setup.cold_settings.adopt_shadow = std::atoi(adopt) != 0;
      set.setup.warm_settings.adopt_shadow = std::atoi(adopt) != 0;
    }
    if (const char* rest = std::getenv("SHELLIK_SHADOW_REST")) {  // the shadow's rest after a join
      set.setup.cold_settings.shadow_rest = std::atoi(rest);
      set.setup.warm_settings.shadow_rest = std::atoi(rest);
    }
    // The dynamic rows: SHELLIK_MASS (0: none), SHELLIK_DAMPING, SHELLIK_MAX_STEP (seconds; 0: one step a frame).
    if (const char* mass = std::getenv("SHELLIK_MASS")) set.setup.dynamics.mass = std::atof(mass);
    if (const char* damping = std::getenv("SHELLIK_DAMPING")) set.setup.dynamics.damping = std::atof(damping);
    if (const char* step = std::getenv("SHELLIK_MAX_STEP")) set.setup.dynamics.max_step = std::atof(step);
    if (const char* iterations = std::getenv("SHELLIK_WARM_ITERATIONS"))
      set.setup.warm_settings.max_iterations = std::atoi(iterations);
    if (s.ok()) s = baker::measure_fidelity(set.clip, set.setup, &report);
    if (!s.ok()) {
      std::fprintf(stderr, "%s: %s\n", name.c_str(), s.message());
      ++failures;
      continue;
    }
    std::printf("%s\n", baker::fidelity_table(report).c_str());
    std::fflush(stdout);
  }
  return failures == 0 ? 0 : 1;
}

// bench_fidelity: fidelity against ground truth on every in-house truth set
// (bench/truth_sets.h), one table per set and level: shellik, the oracle and
// the linear blend, mean and max vertex error in % of the diagonal, unaligned
// and rigidly aligned, cold and warm, first and second loop, feet only and
// feet + root. Not a timing benchmark: quality, with the solver's defaults.
//
//   bench_fidelity [--regions R,R,...] [--json FILE] [SET ...]
//     SET      default: every set whose data is present
//     regions  bake each set once per region count (issue 31; default: 1
//              and the baker's default), the rows' `regions` column
//     json     every row as one JSON array (baker::fidelity_json); the rows
//              with the shipped defaults carry "default": true
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "shellik/baker/bake.h"
#include "truth_sets.h"

int main(int argc, char** argv) {
  using namespace shellik;
  std::vector<std::string> sets;
  std::vector<std::int32_t> region_counts;
  std::string json_file;
  const std::int32_t default_regions = baker::BakeDescription{}.regions;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    if ((arg == "--regions" || arg == "--json") && a + 1 >= argc) {
      std::fprintf(stderr, "bench_fidelity: %s needs a value\n", arg.c_str());
      return 2;
    }
    if (arg == "--regions") {
      std::stringstream list(argv[++a]);
      for (std::string item; std::getline(list, item, ',');) region_counts.push_back(std::atoi(item.c_str()));
    } else if (arg == "--json") {
      json_file = argv[++a];
    } else {
      sets.push_back(arg);
    }
  }
  if (region_counts.empty()) {
    region_counts.push_back(1);
    if (default_regions != 1) region_counts.push_back(default_regions);
  }
  if (sets.empty()) sets = truth_sets::names();
  std::vector<baker::FidelityReport> reports;
  std::vector<std::int32_t> requested;  // per report: the regions asked of the bake
  int failures = 0;
  for (const std::string& name : sets)
  for (const std::int32_t regions : region_counts) {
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
    // SHELLIK_SHADOW_ITERATIONS, SHELLIK_SHADOW_LIFETIME: the warm rows' shadow
    // iterations per frame and its lifetime (issue 32's experiments).
    if (const char* it = std::getenv("SHELLIK_SHADOW_ITERATIONS"))
      set.setup.warm_settings.shadow_iterations = std::atoi(it);
    if (const char* life = std::getenv("SHELLIK_SHADOW_LIFETIME"))
      set.setup.warm_settings.shadow_lifetime = std::atoi(life);
    if (const char* rest = std::getenv("SHELLIK_SHADOW_REST")) {  // the shadow's rest after a join
      set.setup.cold_settings.shadow_rest = std::atoi(rest);
      set.setup.warm_settings.shadow_rest = std::atoi(rest);
    }
    // The dynamic rows: SHELLIK_MASS (0: none), SHELLIK_DAMPING, SHELLIK_MAX_STEP (seconds; 0: one step a frame).
    if (const char* mass = std::getenv("SHELLIK_MASS")) set.setup.dynamics.mass = std::atof(mass);
    if (const char* damping = std::getenv("SHELLIK_DAMPING")) set.setup.dynamics.damping = std::atof(damping);
    if (const char* step = std::getenv("SHELLIK_MAX_STEP")) set.setup.dynamics.max_step = std::atof(step);
    // SHELLIK_LEVELS: the bake's levels, e.g. 1048576,150 (a count above the
    // mesh's keeps the whole shell: a full-resolution level 0).
    if (const char* levels = std::getenv("SHELLIK_LEVELS")) {
      std::stringstream list(levels);
      set.setup.levels.clear();
      for (std::string item; std::getline(list, item, ',');) set.setup.levels.push_back(std::atoi(item.c_str()));
    }
    if (const char* iterations = std::getenv("SHELLIK_WARM_ITERATIONS"))
      set.setup.warm_settings.max_iterations = std::atoi(iterations);
    // SHELLIK_WARM_TOLERANCE: the warm frames' energy tolerance (the frame
    // budget stops when an iteration lowers the energy by less, issue 32).
    if (const char* tolerance = std::getenv("SHELLIK_WARM_TOLERANCE"))
      set.setup.warm_settings.energy_tolerance = std::atof(tolerance);
    // Regions: SHELLIK_REGION_METHOD (motion, rest), SHELLIK_REGION_SMOOTH (ρ_s), SHELLIK_REGION_PRIOR (ρ_p).
    set.setup.regions = regions;
    if (const char* method = std::getenv("SHELLIK_REGION_METHOD")) set.setup.region_method = method;
    if (const char* rings = std::getenv("SHELLIK_REGION_RINGS")) set.setup.region_blend_rings = std::atoi(rings);
    if (const char* smooth = std::getenv("SHELLIK_REGION_SMOOTH")) {
      set.setup.cold_settings.region_smoothness = std::atof(smooth);
      set.setup.warm_settings.region_smoothness = std::atof(smooth);
    }
    if (const char* prior = std::getenv("SHELLIK_REGION_PRIOR")) {
      set.setup.cold_settings.region_prior = std::atof(prior);
      set.setup.warm_settings.region_prior = std::atof(prior);
    }
    if (s.ok()) s = baker::measure_fidelity(set.clip, set.setup, &report);
    if (!s.ok()) {
      std::fprintf(stderr, "%s: %s\n", name.c_str(), s.message());
      ++failures;
      continue;
    }
    std::printf("regions %d (%s)\n%s\n", regions, set.setup.region_method.c_str(),
                baker::fidelity_table(report).c_str());
    std::fflush(stdout);
    reports.push_back(std::move(report));
    requested.push_back(regions);
  }
  if (!json_file.empty()) {
    // The shipped defaults: the baker's region count, the library's settings
    // (no experiment variable set).
    const bool experiment = std::getenv("SHELLIK_REGION_SMOOTH") != nullptr ||
                            std::getenv("SHELLIK_REGION_PRIOR") != nullptr ||
                            std::getenv("SHELLIK_REGION_METHOD") != nullptr || std::getenv("SHELLIK_ANCHOR") != nullptr ||
                            std::getenv("SHELLIK_LEVELS") != nullptr;
    const std::string text =
        baker::fidelity_json(reports, [&](const baker::FidelityReport& report, const baker::FidelityRow& r) {
          const auto index = static_cast<std::size_t>(&report - reports.data());
          return !experiment && requested[index] == default_regions && r.method == "shellik";
        });
    std::ofstream out(json_file, std::ios::binary);
    out << text;
    if (!out) {
      std::fprintf(stderr, "bench_fidelity: cannot write %s\n", json_file.c_str());
      return 1;
    }
  }
  return failures == 0 ? 0 : 1;
}

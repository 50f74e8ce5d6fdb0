// bench_paper_tables: the seed talk's two timing tables (Fröhlich & Botsch
// 2011, shared/seed/: "Timings: Highres Optimization" and "Timings:
// Hierarchical Optimization") reproduced on this machine, the paper's
// numbers beside ours. A table CLI (medians of wall-clock times), not a
// Google Benchmark.
//
//   bench_paper_tables [--repeats N] [--large-repeats N] [MODEL ...]
//     MODEL    helix, lion, elephant (default: all whose data is present)
//     repeats  timed runs per row, the median reported (default 5; the
//              elephant: --large-repeats, default 1)
//
// Highres: one full-resolution solve to convergence (bench_solver's FullRes
// scenarios and settings: max_iterations 100, one substep, the library's
// tolerances and placement anchor), by each path:
//   blend/<solver>   the Solver from the library's cold start (the helix from
//                    rest; the lion and the elephant from the linear blend
//                    fitted to the feet), bench_solver's FullRes/<m>/<solver>;
//   hier./<solver>   the baked chain 150 → 500 → whole shell through
//                    Instance::start_from, the whole chain timed,
//                    bench_solver's FullRes/<m>/hierarchical[_cholmod];
//                    <solver> is the whole-shell level's (the coarse levels
//                    use the block Cholesky).
// Hierarchical: the paper solves a coarse level and transfers the
// deformation to the full mesh. Ours: a cold Instance solve to convergence
// at each coarse level of the same bake (500 and 150 vertices), then the
// CPU upsampler (kFast, positions and normals) onto the whole render mesh:
// the "Def. Trans." column.
// SHELLIK_FINE_ANCHOR: the placement anchor's η at the whole-shell level of
// the hier. rows (experiments; docs/DECISIONS.md).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "scenarios.h"
#include "shellik/asset.h"
#include "shellik/baker/bake.h"
#include "shellik/instance.h"

namespace {

using namespace shellik;
using namespace shellik::bench;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n == 0 ? 0.0 : n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

SolveSettings full_res_settings() {
  SolveSettings s;
  s.max_iterations = 100;
  s.substeps = 1;
  return s;
}

struct Row {
  std::string path;
  double ms = -1;       // median wall time of the whole row
  double extra_ms = -1; // the hierarchical table's deformation transfer
  std::int32_t iterations = 0, vertices = 0;
  bool converged = false;
  double energy = 0;
  std::string error;
};

const char* solver_name(LinearSolver l) { return l == LinearSolver::kCholmod ? "cholmod" : "block"; }

Row blend_row(const Scenario& sc, LinearSolver linear, int repeats) {
  Row row;
  row.path = std::string("blend/") + solver_name(linear);
  row.vertices = sc.model.vertex_count();
  std::unique_ptr<Solver> solver;
  if (Status s = Solver::create(sc.model, sc.config(linear), &solver); !s.ok()) {
    row.error = s.message();
    return row;
  }
  SolveInput input;
  input.handle_targets = sc.targets;
  std::vector<double> times;
  for (int r = 0; r < repeats; ++r) {
    const auto t = Clock::now();
    if (sc.solve_alpha) {
      if (Status s = solver->reset_to_fitted_blend(sc.targets); !s.ok()) {
        row.error = s.message();
        return row;
      }
    } else {
      solver->reset();
    }
    const SolveResult res = solver->solve(input, full_res_settings());
    times.push_back(ms_since(t));
    if (!res.status.ok()) {
      row.error = res.status.message();
      return row;
    }
    row.iterations = res.iterations;
    row.converged = res.converged;
    row.energy = res.energy;
  }
  row.ms = median(times);
  return row;
}

// The scenario baked with its feet as point handles and levels {whole, 500, 150}.
struct Baked {
  std::vector<std::byte> bytes;
  Asset asset;
  std::vector<HandleTarget> targets;
  std::string error;
};

std::unique_ptr<Baked> bake(const Scenario& sc) {
  auto b = std::make_unique<Baked>();
  baker::BakeDescription d;
  d.levels = {1 << 20, 500, 150};
  for (std::size_t h = 0; h < sc.hard_handles.size(); ++h) {
    baker::HandleSpec spec;
    spec.name = "handle" + std::to_string(h);
    spec.vertices = {sc.hard_handles[h]};
    d.handles.push_back(spec);
    b->targets.push_back({static_cast<std::int32_t>(h), HandleTarget::Kind::kPoint, sc.targets[h]});
  }
  Status s = baker::bake(sc.poses, {}, d, &b->bytes, nullptr);
  if (s.ok()) s = Asset::open(b->bytes, &b->asset);
  if (!s.ok()) b->error = s.message();
  return b;
}

Row hierarchical_chain_row(const Baked& b, LinearSolver finest, int repeats) {
  Row row;
  row.path = std::string("hier./") + solver_name(finest);
  std::vector<std::unique_ptr<Instance>> chain(b.asset.level_count());
  for (std::uint32_t l = 0; l < b.asset.level_count(); ++l) {
    InstanceConfig config;
    config.level = l;
    config.solve_alpha = true;
    if (l == 0) config.linear_solver = finest;
    if (Status s = Instance::create(b.asset, config, &chain[l]); !s.ok()) {
      row.error = s.message();
      return row;
    }
  }
  row.vertices = b.asset.level(0).model.vertex_count();
  if (Status s = chain.back()->set_targets(b.targets); !s.ok()) {
    row.error = s.message();
    return row;
  }
  const SolveSettings settings = full_res_settings();
  SolveSettings finest_settings = settings;
  if (const char* eta = std::getenv("SHELLIK_FINE_ANCHOR")) finest_settings.placement_anchor = std::atof(eta);
  std::vector<double> times;
  for (int r = 0; r < repeats; ++r) {
    const auto t = Clock::now();
    chain.back()->reset();
    SolveResult res = chain.back()->solve(settings);
    for (std::size_t l = chain.size() - 1; l-- > 0 && res.status.ok();) {
      if (Status s = chain[l]->start_from(*chain[l + 1]); !s.ok()) res.status = s;
      else res = chain[l]->solve(l == 0 ? finest_settings : settings);
    }
    times.push_back(ms_since(t));
    if (!res.status.ok()) {
      row.error = res.status.message();
      return row;
    }
    row.iterations = res.iterations;
    row.converged = res.converged;
    row.energy = res.energy;
  }
  row.ms = median(times);
  return row;
}

// A cold solve to convergence at coarse `level`, then the CPU upsampler onto
// the whole render mesh (positions and normals).
Row coarse_row(const Baked& b, std::uint32_t level, int repeats) {
  Row row;
  InstanceConfig config;
  config.level = level;
  config.solve_alpha = true;
  std::unique_ptr<Instance> inst;
  if (Status s = Instance::create(b.asset, config, &inst); !s.ok()) {
    row.error = s.message();
    return row;
  }
  row.vertices = b.asset.level(level).model.vertex_count();
  row.path = "coarse " + std::to_string(row.vertices);
  if (Status s = inst->set_targets(b.targets); !s.ok()) {
    row.error = s.message();
    return row;
  }
  std::vector<Float3> positions(b.asset.render_vertex_count()), normals(b.asset.render_vertex_count());
  std::vector<double> solve_times, upsample_times;
  for (int r = 0; r < repeats; ++r) {
    inst->reset();
    auto t = Clock::now();
    const SolveResult res = inst->solve(full_res_settings());
    solve_times.push_back(ms_since(t));
    if (!res.status.ok()) {
      row.error = res.status.message();
      return row;
    }
    t = Clock::now();
    if (Status s = inst->upsample(positions, normals); !s.ok()) {
      row.error = s.message();
      return row;
    }
    upsample_times.push_back(ms_since(t));
    row.iterations = res.iterations;
    row.converged = res.converged;
    row.energy = res.energy;
  }
  row.ms = median(solve_times);
  row.extra_ms = median(upsample_times);
  return row;
}

struct Paper {
  const char* model;
  const char* vertices;
  double highres_ms, coarse_ms, transfer_ms;  // −1: not in the table
};
constexpr Paper kPaper[] = {
    {"helix", "612", 18, 18, -1},
    {"lion", "5k", 377, 30, 23},
    {"elephant", "40k", 3100, 30, 271},
};

std::string fmt_ms(double ms) {
  char buf[32];
  if (ms < 0) return "—";
  if (ms >= 1000) std::snprintf(buf, sizeof buf, "%.2f s", ms / 1000);
  else if (ms >= 100) std::snprintf(buf, sizeof buf, "%.0f ms", ms);
  else if (ms >= 10) std::snprintf(buf, sizeof buf, "%.1f ms", ms);
  else std::snprintf(buf, sizeof buf, "%.2f ms", ms);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  int repeats = 5, large_repeats = 1;
  std::vector<std::string> models;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    if ((arg == "--repeats" || arg == "--large-repeats") && a + 1 < argc) {
      (arg == "--repeats" ? repeats : large_repeats) = std::max(1, std::atoi(argv[++a]));
    } else {
      models.push_back(arg);
    }
  }
  if (models.empty()) models = {"helix", "lion", "elephant"};
  const std::vector<LinearSolver> solvers = Solver::has_linear_solver(LinearSolver::kCholmod)
                                                ? std::vector<LinearSolver>{LinearSolver::kBlockCholesky,
                                                                            LinearSolver::kCholmod}
                                                : std::vector<LinearSolver>{LinearSolver::kBlockCholesky};
  std::printf("## Highres optimization (one full-resolution solve to convergence)\n\n");
  std::printf("| model | vertices | paper | path | ours | vs paper | GN iterations (finest) | converged | end energy |\n");
  std::printf("|---|---:|---:|---|---:|---:|---:|---|---:|\n");
  std::map<std::string, std::vector<Row>> coarse_rows;
  int failures = 0;
  for (const std::string& name : models) {
    const Paper* paper = nullptr;
    for (const Paper& p : kPaper)
      if (name == p.model) paper = &p;
    if (paper == nullptr) {
      std::fprintf(stderr, "bench_paper_tables: no model '%s' (helix, lion, elephant)\n", name.c_str());
      return 2;
    }
    const Scenario& sc = name == "helix" ? helix_scenario() : name == "lion" ? lion_scenario() : elephant_scenario();
    if (!sc.ok()) {
      std::printf("| %s | %s | %s | skipped: %s | | | | | |\n", name.c_str(), paper->vertices,
                  fmt_ms(paper->highres_ms).c_str(), sc.error.c_str());
      continue;
    }
    const int n = name == "elephant" ? large_repeats : repeats;
    std::vector<Row> rows;
    for (LinearSolver l : solvers) rows.push_back(blend_row(sc, l, n));
    std::unique_ptr<Baked> baked;
    if (sc.solve_alpha) {
      baked = bake(sc);
      if (!baked->error.empty()) {
        std::fprintf(stderr, "%s: bake failed: %s\n", name.c_str(), baked->error.c_str());
        ++failures;
      } else {
        for (LinearSolver l : solvers) rows.push_back(hierarchical_chain_row(*baked, l, n));
        for (std::uint32_t level = 1; level < baked->asset.level_count(); ++level)
          coarse_rows[name].push_back(coarse_row(*baked, level, repeats));
      }
    }
    for (const Row& r : rows) {
      if (!r.error.empty()) {
        std::printf("| %s | %d | %s | %s | failed: %s | | | | |\n", name.c_str(), r.vertices,
                    fmt_ms(paper->highres_ms).c_str(), r.path.c_str(), r.error.c_str());
        ++failures;
        continue;
      }
      std::printf("| %s | %d | %s | %s | %s | %.2f× %s | %d | %s | %.4g |\n", name.c_str(), r.vertices,
                  fmt_ms(paper->highres_ms).c_str(), r.path.c_str(), fmt_ms(r.ms).c_str(),
                  r.ms <= paper->highres_ms ? paper->highres_ms / r.ms : r.ms / paper->highres_ms,
                  r.ms <= paper->highres_ms ? "faster" : "slower", r.iterations, r.converged ? "yes" : "no", r.energy);
    }
    std::fflush(stdout);
  }
  std::printf("\n## Hierarchical optimization (a coarse solve to convergence + deformation transfer)\n\n");
  std::printf("| model | paper: GN + def. trans. | ours: level | GN | def. trans. (CPU, positions + normals) | total | vs paper | GN iterations |\n");
  std::printf("|---|---:|---|---:|---:|---:|---:|---:|\n");
  for (const Paper& p : kPaper) {
    const auto it = coarse_rows.find(p.model);
    if (it == coarse_rows.end()) continue;
    const double paper_total = p.coarse_ms + std::max(0.0, p.transfer_ms);
    for (const Row& r : it->second) {
      if (!r.error.empty()) {
        std::printf("| %s | | %s | failed: %s | | | | |\n", p.model, r.path.c_str(), r.error.c_str());
        ++failures;
        continue;
      }
      const double total = r.ms + r.extra_ms;
      std::printf("| %s | ~%s + %s = %s | %s | %s | %s | %s | %.1f× %s | %d |\n", p.model, fmt_ms(p.coarse_ms).c_str(),
                  fmt_ms(p.transfer_ms).c_str(), fmt_ms(paper_total).c_str(), r.path.c_str(), fmt_ms(r.ms).c_str(),
                  fmt_ms(r.extra_ms).c_str(), fmt_ms(total).c_str(),
                  total <= paper_total ? paper_total / total : total / paper_total,
                  total <= paper_total ? "faster" : "slower", r.iterations);
    }
  }
  std::printf("\nRepeats: %d (the elephant's full-resolution rows: %d), medians of wall-clock time.\n", repeats,
              large_repeats);
  return failures == 0 ? 0 : 1;
}

#include "scenarios.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <string>
#include <utility>

#include "shellik/content/deformers.h"
#include "shellik/content/selection.h"
#include "shellik/content/shapes.h"

#if SHELLIK_BENCH_HAVE_BAKER
#include "shellik/baker/decimate.h"
#include "shellik/baker/bake.h"
#include "shellik/baker/import.h"
#endif

namespace shellik::bench {
namespace {

std::unique_ptr<Scenario> failed(std::unique_ptr<Scenario> s, std::string why) {
  s->error = std::move(why);
  return s;
}

std::unique_ptr<Scenario> build_helix() {
  auto s = std::make_unique<Scenario>();
  s->name = "helix";
  const content::HelixParams params;
  s->poses = content::make_helix(params);  // no examples: deformation mode
  if (Status st = ShellModel::build(s->poses, &s->model); !st.ok())
    return failed(std::move(s), std::string("helix: ") + st.message());
  // Vertex index = ring * segments + j (shapes.h): ring 0 is frozen, the last
  // ring is the hard handle, moved rigidly.
  const std::int32_t segs = params.segments;
  const std::int32_t last = (params.rings - 1) * segs;
  const Vec3 offset(0.2, 0.0, 0.3);
  for (std::int32_t j = 0; j < segs; ++j) {
    s->frozen.push_back(j);
    s->hard_handles.push_back(last + j);
    s->targets.push_back(s->poses.rest[static_cast<std::size_t>(last + j)] + offset);
  }
  s->solve_alpha = false;
  return s;
}

std::unique_ptr<Scenario> build_creature(const char* name, const char* file) {
  auto s = std::make_unique<Scenario>();
  s->name = name;
  const std::string path = std::string(SHELLIK_SHARED_DATA_DIR) + "/poses/" + file;
#if SHELLIK_BENCH_HAVE_BAKER
  if (!std::filesystem::exists(path)) return failed(std::move(s), path + " not found");
  if (Status st = baker::import_pose_set_gltf(path, &s->poses); !st.ok())
    return failed(std::move(s), std::string(name) + ": " + st.message());
  baker::register_examples_to_rest(&s->poses);  // Sumner places poses arbitrarily
  if (Status st = ShellModel::build(s->poses, &s->model); !st.ok())
    return failed(std::move(s), std::string(name) + ": " + st.message());
#else
  return failed(std::move(s), path + " not loaded: shellik::baker (glTF import) not built");
#endif
  const std::vector<Vec3>& rest = s->poses.rest;
  const auto feet = content::lowest_vertex_per_quadrant(rest, Vec3::UnitY(), Vec3::UnitZ());
  double z_min = rest.front().z(), z_max = z_min;
  for (const Vec3& p : rest) {
    z_min = std::min(z_min, p.z());
    z_max = std::max(z_max, p.z());
  }
  const double body_length = z_max - z_min;
  const Vec3 front_offset(0.0, 0.05 * body_length, 0.10 * body_length);
  for (std::size_t i = 0; i < feet.size(); ++i) {
    if (feet[i] == kNoVertex) return failed(std::move(s), std::string(name) + ": a foot is missing");
    s->hard_handles.push_back(feet[i]);
    const Vec3 p = rest[static_cast<std::size_t>(feet[i])];
    s->targets.push_back(i < 2 ? Vec3(p + front_offset) : p);  // FL, FR move; BL, BR stay
  }
  s->solve_alpha = true;
  return s;
}

// Nine example poses of a bar along +z of the given length.
std::vector<std::vector<Vec3>> bar_examples(const std::vector<Vec3>& rest, double len) {
  const double deg = std::numbers::pi / 180.0;
  const Vec3 o = Vec3::Zero();
  const Vec3 z = Vec3::UnitZ();
  std::vector<std::vector<Vec3>> ex;
  ex.push_back(content::bend(rest, o, z, Vec3::UnitX(), 90 * deg, 0.25 * len, 0.75 * len));
  ex.push_back(content::bend(rest, o, z, -Vec3::UnitX(), 60 * deg, 0.0, len));
  ex.push_back(content::bend(rest, o, z, Vec3::UnitY(), 90 * deg, 0.25 * len, 0.75 * len));
  ex.push_back(content::bend(rest, o, z, -Vec3::UnitY(), 45 * deg, 0.0, 0.5 * len));
  ex.push_back(content::bend(rest, o, z, Vec3(1, 1, 0), 120 * deg, 0.25 * len, 0.75 * len));
  ex.push_back(content::twist(rest, o, z, 90 * deg, 0.0, len));
  ex.push_back(content::twist(rest, o, z, -60 * deg, 0.0, len));
  ex.push_back(content::stretch(rest, o, z, 1.3, 0.25 * len, 0.75 * len));
  ex.push_back(content::stretch(rest, o, z, 0.8, 0.25 * len, 0.75 * len));
  return ex;
}

std::unique_ptr<Scenario> build_coarse(const CoarseSize& size) {
  auto s = std::make_unique<Scenario>();
  s->name = "bar" + std::to_string(size.segments) + "x" + std::to_string(size.rings);
  content::BarParams params;
  params.segments = size.segments;
  params.rings = size.rings;
  s->poses = content::make_bar(params);
  s->poses.examples = bar_examples(s->poses.rest, params.length);
  s->poses.names.assign(s->poses.examples.size(), std::string());
  if (Status st = ShellModel::build(s->poses, &s->model); !st.ok())
    return failed(std::move(s), s->name + ": " + st.message());
  const std::int32_t segs = params.segments;
  const std::int32_t last = (params.rings - 1) * segs;
  for (std::int32_t j = 0; j < segs; ++j) s->frozen.push_back(j);
  for (std::int32_t q = 0; q < 4; ++q) s->hard_handles.push_back(last + q * segs / 4);
  for (std::int32_t v : s->hard_handles) s->targets.push_back(s->poses.rest[static_cast<std::size_t>(v)]);
  s->solve_alpha = true;
  return s;
}

std::unique_ptr<Scenario> build_coarse_lion(std::int32_t vertices) {
  auto s = std::make_unique<Scenario>();
  s->name = "lion" + std::to_string(vertices);
  const std::string path = std::string(SHELLIK_SHARED_DATA_DIR) + "/poses/sumner_lion_poses.glb";
#if SHELLIK_BENCH_HAVE_BAKER
  if (!std::filesystem::exists(path)) return failed(std::move(s), path + " not found");
  PoseSet fine;
  if (Status st = baker::import_pose_set_gltf(path, &fine); !st.ok())
    return failed(std::move(s), s->name + ": " + st.message());
  baker::register_examples_to_rest(&fine);  // Sumner places poses arbitrarily
  const auto feet = content::lowest_vertex_per_quadrant(fine.rest, Vec3::UnitY(), Vec3::UnitZ());
  baker::DecimateOptions options;
  options.target_vertices = vertices;
  options.locked = feet;
  baker::DecimatedMesh coarse;
  if (Status st = baker::decimate(fine, options, &coarse); !st.ok())
    return failed(std::move(s), s->name + ": " + st.message());
  s->poses = coarse.poses;
  if (Status st = ShellModel::build(s->poses, &s->model); !st.ok())
    return failed(std::move(s), s->name + ": " + st.message());
  double z_min = 1e300, z_max = -1e300;
  for (const Vec3& p : s->poses.rest) {
    z_min = std::min(z_min, p.z());
    z_max = std::max(z_max, p.z());
  }
  s->motion_scale = (z_max - z_min) / 4.0;
  for (std::size_t i = 0; i < feet.size(); ++i) {
    const std::int32_t c = coarse.coarse_of_fine[static_cast<std::size_t>(feet[i])];
    s->hard_handles.push_back(c);
    s->targets.push_back(s->poses.rest[static_cast<std::size_t>(c)]);
    s->handle_motion.push_back(i < 2 ? 1.0 : 0.0);  // FL, FR move; BL, BR stay
  }
  s->solve_alpha = true;
  return s;
#else
  return failed(std::move(s), path + " not loaded: shellik::baker (glTF import) not built");
#endif
}

}  // namespace

const Scenario& coarse_lion_scenario(std::int32_t vertices) {
  static std::map<std::int32_t, std::unique_ptr<Scenario>> cache;
  auto& slot = cache[vertices];
  if (!slot) slot = build_coarse_lion(vertices);
  return *slot;
}

SolverConfig Scenario::config(LinearSolver linear) const {
  SolverConfig c;
  c.hard_handles = hard_handles;
  c.frozen = frozen;
  c.solve_alpha = solve_alpha;
  c.linear_solver = linear;
  return c;
}

const Scenario& helix_scenario() {
  static const std::unique_ptr<Scenario> s = build_helix();
  return *s;
}

const Scenario& lion_scenario() {
  static const std::unique_ptr<Scenario> s = build_creature("lion", "sumner_lion_poses.glb");
  return *s;
}

const Scenario& elephant_scenario() {
  static const std::unique_ptr<Scenario> s = build_creature("elephant", "sumner_elephant_poses.glb");
  return *s;
}

const std::vector<CoarseSize>& coarse_sizes() {
  // segments divisible by 4, so the four handles sit exactly a quarter turn apart.
  static const std::vector<CoarseSize> sizes = {
      {150, 12, 13},   // 156 vertices
      {250, 12, 21},   // 252
      {500, 12, 42},   // 504
      {1000, 16, 63},  // 1008
  };
  return sizes;
}

const Scenario& coarse_scenario(const CoarseSize& size) {
  static std::map<std::int32_t, std::unique_ptr<Scenario>> cache;
  std::unique_ptr<Scenario>& s = cache[size.nominal];
  if (!s) s = build_coarse(size);
  return *s;
}

std::unique_ptr<Solver> make_solver(benchmark::State& state, const Scenario& scenario,
                                    LinearSolver linear) {
  if (!scenario.ok()) {
    state.SkipWithError(scenario.error.c_str());
    return nullptr;
  }
  std::unique_ptr<Solver> solver;
  if (Status st = Solver::create(scenario.model, scenario.config(linear), &solver); !st.ok()) {
    static std::string message;  // SkipWithError keeps the pointer in benchmark 1.7
    message = scenario.name + ": Solver::create failed: " + st.message();
    state.SkipWithError(message.c_str());
    return nullptr;
  }
  return solver;
}

bool skip_if_failed(benchmark::State& state, const Scenario& scenario, const SolveResult& result) {
  if (result.status.ok()) return false;
  // SkipWithError keeps the pointer: the message must outlive the call.
  static std::string message;
  message = scenario.name + ": solve failed: " + result.status.message();
  state.SkipWithError(message.c_str());
  return true;
}

void accumulate(SolveTimings* sum, const SolveTimings& t) {
  sum->assembly_ms += t.assembly_ms;
  sum->factorization_ms += t.factorization_ms;
  sum->back_substitution_ms += t.back_substitution_ms;
  sum->line_search_ms += t.line_search_ms;
  sum->start_ms += t.start_ms;
  sum->shadow_ms += t.shadow_ms;
  sum->solve_ms += t.solve_ms;
  sum->factorizations += t.factorizations;
  sum->cg_iterations += t.cg_iterations;
}

void set_phase_counters(benchmark::State& state, const SolveTimings& sum) {
  const auto avg = benchmark::Counter::kAvgIterations;
  state.counters["assembly_ms"] = benchmark::Counter(sum.assembly_ms, avg);
  state.counters["factor_ms"] = benchmark::Counter(sum.factorization_ms, avg);
  state.counters["backsub_ms"] = benchmark::Counter(sum.back_substitution_ms, avg);
  state.counters["linesearch_ms"] = benchmark::Counter(sum.line_search_ms, avg);
  state.counters["phases_ms"] = benchmark::Counter(
      sum.assembly_ms + sum.factorization_ms + sum.back_substitution_ms + sum.line_search_ms, avg);
}

void memory_benchmark(benchmark::State& state, const Scenario& scenario, LinearSolver linear) {
  std::unique_ptr<Solver> solver = make_solver(state, scenario, linear);
  if (!solver) return;
  SolveSettings settings;
  settings.max_iterations = 1;
  SolveInput input;
  input.handle_targets = scenario.targets;
  (void)solver->solve(input, settings);
  std::size_t bytes = 0;
  for (auto _ : state) {
    bytes = solver->memory_bytes();
    benchmark::DoNotOptimize(bytes);
  }
  state.counters["vertices"] = scenario.model.vertex_count();
  state.counters["bytes"] = static_cast<double>(bytes);
  state.counters["bytes_per_vertex"] =
      static_cast<double>(bytes) / static_cast<double>(scenario.model.vertex_count());
}

}  // namespace shellik::bench

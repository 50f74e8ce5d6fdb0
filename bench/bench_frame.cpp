// bench_frame: one character's frame through the baked pipeline (BENCHMARKS.md).
//   Frame/solve/<level>     Instance::solve: coarse Gauss–Newton (warm started,
//                           example-driven, 9 examples, 4 foot handles) + frame fit
//   Frame/solve_no_restart/<level>  the same without the restart test
//   Frame/solve_no_shadow/<level>   the same without the shadow (issue 22)
//   Frame/solve_dynamic/<level>     the same in the dynamic mode (issue 25: mass 1, 60 Hz)
//   Frame/frames/<level>    the frame fit alone (FrameFitJob, warm)
//   Frame/upsample/<level>  Instance::upsample (the fast CPU upsampler since issue 15)
//                           to the 5k render mesh
//   Frame/total/<level>     FrameJob: targets + solve + frames + upsampling
// <level> is lion500 or lion150: the Sumner lion (5,000 render vertices) baked
// with levels 500 and 150. The feet circle around their rest positions (radius
// 2% of the diagonal, one turn per 120 frames), so each frame is a small step
// from the last, as in a game: one Gauss–Newton iteration per frame
// (frame_settings(), FrameJob's default). One thread.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "shellik/asset.h"
#include "shellik/baker/asset_writer.h"
#include "shellik/baker/bake.h"
#include "shellik/baker/import.h"
#include "shellik/content/selection.h"
#include "shellik/frame_job.h"
#include "shellik/frames.h"
#include "shellik/instance.h"
#include "frame_phases.h"

#ifndef SHELLIK_SHARED_DATA_DIR
#define SHELLIK_SHARED_DATA_DIR ""
#endif

namespace shellik::bench {
namespace {

const char* kFeet[4] = {"foot_fl", "foot_fr", "foot_bl", "foot_br"};

struct Lion {
  std::string error;
  std::vector<std::byte> bytes;
  Asset asset;
  std::vector<Vec3> feet_rest;
};

const Lion& lion() {
  static std::unique_ptr<Lion> l;
  if (l) return *l;
  l = std::make_unique<Lion>();
  PoseSet poses;
  const std::string path = std::string(SHELLIK_SHARED_DATA_DIR) + "/poses/sumner_lion_poses.glb";
  if (Status s = baker::import_pose_set_gltf(path, &poses); !s.ok()) {
    l->error = s.message();
    return *l;
  }
  const auto feet = content::lowest_vertex_per_quadrant(poses.rest, Vec3::UnitY(), Vec3::UnitZ());
  baker::BakeDescription d;
  d.levels = {500, 150};
  // SHELLIK_REGIONS: the bake's region count (issue 31; default: the baker's).
  if (const char* regions = std::getenv("SHELLIK_REGIONS")) d.regions = std::atoi(regions);
  for (int f = 0; f < 4; ++f) {
    d.handles.push_back({kFeet[f], {feet[static_cast<std::size_t>(f)]}, "", 1, "", false});
    l->feet_rest.push_back(poses.rest[static_cast<std::size_t>(feet[static_cast<std::size_t>(f)])]);
  }
  if (Status s = baker::bake(poses, {}, d, &l->bytes); !s.ok()) l->error = s.message();
  else if (Status o = Asset::open(l->bytes, &l->asset); !o.ok()) l->error = o.message();
  // SHELLIK_BENCH_ASSET_OUT: write the baked lion there, for the same frames
  // through the Python module (bench/python/bench_frame_job.py).
  if (const char* out = std::getenv("SHELLIK_BENCH_ASSET_OUT"); out && l->error.empty())
    if (Status w = baker::write_file_atomically(out, l->bytes); !w.ok()) l->error = w.message();
  return *l;
}

// SHELLIK_FRAME_ITERATIONS, SHELLIK_FRAME_TOLERANCE: the frame budget's
// iteration cap and energy tolerance, SHELLIK_SHADOW_ITERATIONS the shadow's
// iterations a frame (issue 32; default: FrameJob's).
void apply_budget_overrides(SolveSettings* s) {
  if (const char* cap = std::getenv("SHELLIK_FRAME_ITERATIONS")) s->max_iterations = std::atoi(cap);
  if (const char* tol = std::getenv("SHELLIK_FRAME_TOLERANCE")) s->energy_tolerance = std::atof(tol);
  if (const char* shadow = std::getenv("SHELLIK_SHADOW_ITERATIONS")) s->shadow_iterations = std::atoi(shadow);
}

struct Player {
  std::unique_ptr<Instance> instance;
  std::vector<HandleTarget> targets;
  std::vector<Float3> positions, normals;
  int frame = 0;
  SolveSettings settings = frame_settings();  // the game budget: one iteration (FrameJob's default)

  explicit Player(std::uint32_t level, bool restart_from_blend = true, bool shadow = true, bool dynamic = false) {
    settings.restart_from_blend = restart_from_blend;
    if (dynamic) {  // the dynamic mode at 60 Hz (issue 25): the whole lion has inertia
      settings.dynamics.mass = 1.0;
      settings.dynamics.time_step = 1.0 / 60.0;
      settings.dynamics.damping = 2.0;
    }
    // SHELLIK_SHADOW_INTERVAL: the shadow's interval for the rows with it (default 1).
    if (const char* interval = std::getenv("SHELLIK_SHADOW_INTERVAL")) settings.shadow_interval = std::atoi(interval);
    if (!shadow) settings.shadow_interval = 0;
    apply_budget_overrides(&settings);
    const Lion& L = lion();
    InstanceConfig config;
    config.level = level;
    (void)Instance::create(L.asset, config, &instance);
    for (int f = 0; f < 4; ++f) targets.push_back({L.asset.find_handle(kFeet[f]), HandleTarget::Kind::kPoint, Vec3::Zero()});
    positions.resize(L.asset.render_vertex_count());
    normals.resize(L.asset.render_vertex_count());
    for (int i = 0; i < 10; ++i) step();  // past the cold start
  }
  void move() {
    const Lion& L = lion();
    const double r = 0.02 * L.asset.bbox_diagonal(), a = 2 * std::numbers::pi * (frame++) / 120.0;
    for (int f = 0; f < 4; ++f) {
      const double phase = a + f * std::numbers::pi / 2;
      targets[static_cast<std::size_t>(f)].point =
          L.feet_rest[static_cast<std::size_t>(f)] + Vec3(0, r * (1 + std::sin(phase)), r * std::cos(phase));
    }
    (void)instance->set_targets(targets);
  }
  SolveResult step() {
    move();
    return instance->solve(settings);
  }
};

bool check(benchmark::State& state) {
  if (!lion().error.empty()) {
    state.SkipWithError(("lion not baked: " + lion().error).c_str());
    return false;
  }
  return true;
}

void solve_frames(benchmark::State& state, bool restart_from_blend, bool shadow = true, bool dynamic = false) {
  if (!check(state)) return;
  Player p(static_cast<std::uint32_t>(state.range(0)), restart_from_blend, shadow, dynamic);
  double restarts = 0, takes = 0;
  FramePhases phases;
  for (auto _ : state) {
    const SolveResult r = p.step();
    phases.add(r);
    restarts += r.restarted ? 1 : 0;
    takes += r.took_shadow ? 1 : 0;
  }
  phases.set_counters(state);  // per frame, by phase; gn_iterations: warm + shadow
  state.counters["restarted"] = restarts / static_cast<double>(state.iterations());  // share of frames
  state.counters["took_shadow"] = takes / static_cast<double>(state.iterations());   // share of frames
}

void BM_Solve(benchmark::State& state) { solve_frames(state, true); }
// Without the shadow (SolveSettings::shadow_interval = 0): what it costs.
void BM_SolveWithoutShadow(benchmark::State& state) { solve_frames(state, true, false); }
// The dynamic mode (SolveSettings::dynamics, mass 1, 60 Hz): what the mass term costs.
void BM_SolveDynamic(benchmark::State& state) { solve_frames(state, true, true, true); }
// The same frames without the per-frame restart test (SolveSettings::
// restart_from_blend): what the test costs, as a ratio in one run.
void BM_SolveWithoutRestart(benchmark::State& state) { solve_frames(state, false); }

void BM_Frames(benchmark::State& state) {
  if (!check(state)) return;
  Player p(static_cast<std::uint32_t>(state.range(0)));
  const AssetLevel& level = lion().asset.level(p.instance->level());
  std::vector<CoarseFrame> frames(p.instance->frames().begin(), p.instance->frames().end());
  FrameFitJob fit;
  fit.rest = level.model.rest_positions();
  fit.ring_offsets = level.ring_offsets;
  fit.ring_vertices = level.ring_vertices;
  fit.deformed = p.instance->coarse_positions();
  fit.frames = frames;
  for (auto _ : state) benchmark::DoNotOptimize(fit.run());
}

void BM_Upsample(benchmark::State& state) {
  if (!check(state)) return;
  Player p(static_cast<std::uint32_t>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(p.instance->upsample(p.positions, p.normals));
}

void BM_Total(benchmark::State& state) {
  if (!check(state)) return;
  Player p(static_cast<std::uint32_t>(state.range(0)));
  FrameJob job;
  job.instance = p.instance.get();
  job.positions = p.positions;
  job.normals = p.normals;
  apply_budget_overrides(&job.settings);
  FramePhases phases;
  for (auto _ : state) {
    p.move();
    job.targets = p.targets;
    benchmark::DoNotOptimize(job.run());
    phases.add(job.result);
  }
  phases.set_counters(state);  // the whole frame by phase, the upsampling included
}

// The machine's memory bandwidth, to compare the upsampler with: a 256 MB
// copy (read + write), reported as bytes moved per second.
void BM_Bandwidth(benchmark::State& state) {
  const std::size_t n = 256u << 20;
  std::vector<char> a(n, 1), b(n, 0);
  for (auto _ : state) {
    std::memcpy(b.data(), a.data(), n);
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(2 * n) * state.iterations());
}

void levels(benchmark::internal::Benchmark* b) {
  b->ArgName("level")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
}

}  // namespace

BENCHMARK(BM_Solve)->Name("Frame/solve")->Apply(levels);
BENCHMARK(BM_SolveWithoutRestart)->Name("Frame/solve_no_restart")->Apply(levels);
BENCHMARK(BM_SolveWithoutShadow)->Name("Frame/solve_no_shadow")->Apply(levels);
BENCHMARK(BM_SolveDynamic)->Name("Frame/solve_dynamic")->Apply(levels);
BENCHMARK(BM_Frames)->Name("Frame/frames")->Apply(levels);
BENCHMARK(BM_Upsample)->Name("Frame/upsample")->Apply(levels);
BENCHMARK(BM_Total)->Name("Frame/total")->Apply(levels);
BENCHMARK(BM_Bandwidth)->Name("Memory/copy_256MB")->Unit(benchmark::kMillisecond);

}  // namespace shellik::bench

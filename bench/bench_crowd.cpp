// bench_crowd: a crowd on one asset (issue 15 item 4, BENCHMARKS.md). N
// characters, each its own Instance with its own phase of the foot track,
// play one game frame per benchmark iteration on the engine's threads (two
// here: the caller and one worker of CrowdJobs, crowd_jobs.h):
//
//   Crowd/<asset>/solve/<N>      per character: the track, then the runtime's
//                                CrowdJob (crowd_job.h), one member a range on
//                                the engine's threads (targets, solve, frames);
//                                the upsampling is elsewhere
//   Crowd/<asset>/solve_half_rate/<N>  the same with every member at
//                                update_interval 2, phases alternating: half
//                                the crowd solves each frame, the rest is
//                                carried (the far characters' policy)
//   Crowd/<asset>/solve_shadow_rest/<N>  the same with SolveSettings::
//                                shadow_rest = 16: after each join the shadow
//                                rests 16 frames unless a cut or a rising
//                                energy wakes it (the crowd's shadow policy)
//   Crowd/<asset>/cpu_fast/<N>   ... and the fast CPU upsampler (positions and
//                                normals of the whole render mesh)
//   Crowd/<asset>/solve_reuse<k>/<N>  solve with SolveSettings::refactor_interval
//                                = k: one factor shared by k frames (the lagged
//                                path); compare its mean_energy with solve's
//   Crowd/<asset>/gpu_batch/<N>  ... the solve jobs, then each character's
//                                GpuInstance::update and one batched record +
//                                submit of all N (runtime/gpu). Only the CPU
//                                side is timed (manual time): the GPU's work,
//                                waited for after the clock stops, is not
//
// <asset>: creature (the build's creature.shk at its coarsest level, the
// default a game runs, and creature.track.json, the gallop; every character
// at its own phase of it) and lion (the Sumner lion from the shared data,
// baked here with levels 500 and 150, played at 150 with its feet circling as
// bench_frame's, each at its own phase; skipped without the data).
//
// Counters: characters_per_frame = how many characters fit in a 16.7 ms
// frame at the measured cost (N × 16.7 ms / frame time), ms_per_character,
// characters_per_frame_cpu (two threads' 16.7 ms over one character's thread
// CPU time: steadier than the wall clock on a shared machine),
// and the quality of the frames (mean energy after the frame's solve, mean
// Gauss–Newton iterations, share of restarted frames), so that a faster row
// can be checked for not being a worse one.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <ctime>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "crowd_jobs.h"
#include "frame_phases.h"
#include "shellik/asset.h"
#include "shellik/baker/bake.h"
#include "shellik/baker/import.h"
#include "shellik/content/selection.h"
#include "shellik/content/track.h"
#include "shellik/crowd_job.h"
#include "shellik/frame_job.h"
#include "shellik/instance.h"

#if SHELLIK_BENCH_HAVE_GPU
#include "bench_gpu_context.h"
#endif

#ifndef SHELLIK_SHARED_DATA_DIR
#define SHELLIK_SHARED_DATA_DIR ""
#endif

namespace shellik::bench {
namespace {

constexpr double kFrameMs = 16.7;
constexpr double kDt = 1.0 / 60.0;
constexpr int kThreads = 2;

// A character's feet at time t: one point per target handle.
struct Motion {
  std::vector<std::int32_t> handles;
  // Creature: the track's keys per handle. Lion: the feet's rest positions.
  std::vector<std::vector<content::TrackKey>> keys;
  bool loop = true;
  content::TrackInterpolation interpolation = content::TrackInterpolation::kCatmullRom;
  double period = 1.0;
  std::vector<Vec3> circle_centre;
  double circle_radius = 0;

  void evaluate(double t, std::vector<HandleTarget>* targets) const {
    targets->resize(handles.size());
    for (std::size_t h = 0; h < handles.size(); ++h) {
      HandleTarget& target = (*targets)[h];
      target.handle = handles[h];
      target.kind = HandleTarget::Kind::kPoint;
      if (!keys.empty()) {
        target.point = content::evaluate_point_track(keys[h], loop, interpolation, t);
      } else {  // bench_frame's circles, one turn per 120 frames, each foot a quarter turn on
        const double a = 2 * std::numbers::pi * t / period + static_cast<double>(h) * std::numbers::pi / 2;
        target.point = circle_centre[h] + Vec3(0, circle_radius * (1 + std::sin(a)), circle_radius * std::cos(a));
      }
    }
  }
};

struct Content {
  std::string error;
  std::vector<std::byte> bytes;
  Asset asset;
  std::uint32_t level = 0;
  Motion motion;
};

std::vector<std::byte> read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  const std::vector<char> text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::byte> bytes(text.size());
  if (!text.empty()) std::memcpy(bytes.data(), text.data(), text.size());
  return bytes;
}

// creature.shk and its gallop track, as the build bakes them (content/).
const Content& creature() {
  static std::unique_ptr<Content> c;
  if (c) return *c;
  c = std::make_unique<Content>();
#ifdef SHELLIK_CONTENT_DIR
  const std::filesystem::path dir(SHELLIK_CONTENT_DIR);
#else
  const std::filesystem::path dir;
#endif
  if (!std::filesystem::exists(dir / "creature.shk") || !std::filesystem::exists(dir / "creature.track.json")) {
    c->error = (dir / "creature.shk").string() + " not built (the shellik_content_assets target makes it)";
    return *c;
  }
  c->bytes = read_file(dir / "creature.shk");
  if (Status s = Asset::open(c->bytes, &c->asset); !s.ok()) {
    c->error = s.message();
    return *c;
  }
  c->level = c->asset.level_count() - 1;
  try {
    std::ifstream in(dir / "creature.track.json");
    const nlohmann::json track = nlohmann::json::parse(in);
    Motion& m = c->motion;
    m.loop = track.value("loop", true);
    m.interpolation = track.value("interpolation", std::string("catmull_rom")) == "linear"
                          ? content::TrackInterpolation::kLinear
                          : content::TrackInterpolation::kCatmullRom;
    for (const auto& [name, keys] : track.at("handles").items()) {
      const std::int32_t h = c->asset.find_handle(name);
      if (h < 0) throw std::runtime_error("the track's handle " + name + " is not in the asset");
      std::vector<content::TrackKey> k;
      for (const auto& key : keys) {
        content::TrackKey tk;
        tk.t = key.at("t").get<double>();
        const auto& p = key.at("p");
        tk.p = Vec3(p.at(0).get<double>(), p.at(1).get<double>(), p.at(2).get<double>());
        k.push_back(tk);
      }
      if (k.size() < 2) throw std::runtime_error("handle " + name + " has fewer than two keys");
      m.period = k.back().t - k.front().t;
      m.handles.push_back(h);
      m.keys.push_back(std::move(k));
    }
  } catch (const std::exception& e) {
    c->error = std::string("creature.track.json: ") + e.what();
  }
  return *c;
}

// The lion, baked as bench_frame bakes it.
const Content& lion() {
  static std::unique_ptr<Content> c;
  if (c) return *c;
  c = std::make_unique<Content>();
  PoseSet poses;
  const std::string path = std::string(SHELLIK_SHARED_DATA_DIR) + "/poses/sumner_lion_poses.glb";
  if (Status s = baker::import_pose_set_gltf(path, &poses); !s.ok()) {
    c->error = s.message();
    return *c;
  }
  const char* names[4] = {"foot_fl", "foot_fr", "foot_bl", "foot_br"};
  const auto feet = content::lowest_vertex_per_quadrant(poses.rest, Vec3::UnitY(), Vec3::UnitZ());
  baker::BakeDescription d;
  d.levels = {500, 150};
  // SHELLIK_REGIONS: the bake's region count (issue 31; default: the baker's).
  if (const char* regions = std::getenv("SHELLIK_REGIONS")) d.regions = std::atoi(regions);
  for (int f = 0; f < 4; ++f) {
    d.handles.push_back({names[f], {feet[static_cast<std::size_t>(f)]}, "", 1, "", false});
    c->motion.circle_centre.push_back(poses.rest[static_cast<std::size_t>(feet[static_cast<std::size_t>(f)])]);
  }
  if (Status s = baker::bake(poses, {}, d, &c->bytes); !s.ok()) {
    c->error = s.message();
    return *c;
  }
  if (Status s = Asset::open(c->bytes, &c->asset); !s.ok()) {
    c->error = s.message();
    return *c;
  }
  c->level = 1;
  for (int f = 0; f < 4; ++f) c->motion.handles.push_back(c->asset.find_handle(names[f]));
  c->motion.period = 120 * kDt;
  c->motion.circle_radius = 0.02 * c->asset.bbox_diagonal();
  return *c;
}

// The crowd rows' shadow rest (solve_shadow_rest; docs/ENGINE_INTEGRATION.md).
constexpr std::int32_t kCrowdShadowRest = 16;

enum class Variant { kSolve, kCpuFast, kGpuBatch, kSolveHalfRate, kSolveShadowRest };

struct Character {
  std::unique_ptr<Instance> instance;
  SolveSettings settings = frame_settings();  // FrameJob's default: one iteration
  std::vector<HandleTarget> targets;
  std::vector<Float3> positions, normals;
  double phase = 0;  // seconds into the motion
  double cpu_ms = 0;  // this frame's thread CPU time
  SolveResult result;
  Status status;
};

// This thread's CPU time, in ms.
double thread_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

// One character's frame at time t for the GPU rows: targets, solve, frames
// (the CPU rows run the runtime's CrowdJob, Crowd::step).
void play(const Content& c, Character& ch, double t) {
  const double start = thread_cpu_ms();
  c.motion.evaluate(t + ch.phase, &ch.targets);
  FrameJob job;
  job.instance = ch.instance.get();
  job.targets = ch.targets;
  job.settings = ch.settings;
  ch.status = job.run();
  ch.result = job.result;
  ch.cpu_ms = thread_cpu_ms() - start;
}

struct Crowd {
  std::vector<Character> characters;
  std::vector<CrowdMember> members;  // the CPU rows' CrowdJob, one per character
  std::uint64_t frame = 0;
  double time = 0;
  double energy = 0, iterations = 0, restarted = 0, frames = 0;
  FramePhases phases;  // the profile, summed over characters and frames (SolveResult::timings)
  double cpu_ms = 0;  // thread CPU time of the characters' jobs
  std::string error;

  void count(const Character& ch) {
    const SolveResult& r = ch.result;
    cpu_ms += ch.cpu_ms;
    energy += r.energy;
    iterations += r.iterations;
    restarted += r.restarted ? 1 : 0;
    frames += 1;
    phases.add(r);
  }

  Crowd(const Content& c, std::size_t n, Variant variant, CrowdJobs& jobs, std::int32_t refactor_interval) {
    characters.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      Character& ch = characters[i];
      ch.settings.refactor_interval = refactor_interval;
      // SHELLIK_SHADOW_INTERVAL: the shadow's interval for an experiment
      // (0: off; the default, 1, runs it beside every frame's solve).
      if (const char* shadow = std::getenv("SHELLIK_SHADOW_INTERVAL")) ch.settings.shadow_interval = std::atoi(shadow);
      if (variant == Variant::kSolveShadowRest) ch.settings.shadow_rest = kCrowdShadowRest;
      InstanceConfig config;
      config.level = c.level;
      if (Status s = Instance::create(c.asset, config, &ch.instance); !s.ok()) {
        error = s.message();
        return;
      }
      // Phases spread over the cycle by the golden ratio: no two alike, no
      // two characters in step, whatever N.
      ch.phase = std::fmod(static_cast<double>(i) * 0.6180339887498949, 1.0) * c.motion.period;
      if (variant == Variant::kCpuFast) {
        ch.positions.resize(c.asset.render_vertex_count());
        ch.normals.resize(c.asset.render_vertex_count());
      }
      c.motion.evaluate(ch.phase, &ch.targets);  // sized once: the members' spans stay valid
    }
    members.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      CrowdMember& m = members[i];
      m.instance = characters[i].instance.get();
      m.targets = characters[i].targets;
      m.positions = characters[i].positions;
      m.normals = characters[i].normals;
      if (variant == Variant::kSolveHalfRate) {
        m.update_interval = 2;
        m.phase = static_cast<std::uint32_t>(i % 2);
      }
    }
    for (int f = 0; f < 10 && error.empty(); ++f) step(c, jobs, /*counted=*/false);  // past the cold start
  }

  // One game frame of the CPU rows: a CrowdJob, one member a range, the
  // ranges claimed by the job system's threads; each range evaluates its
  // member's track first (the engine's animation work) and is timed on its
  // thread's CPU clock.
  void step(const Content& c, CrowdJobs& jobs, bool counted = true) {
    CrowdJob job;
    job.members = members;
    job.settings = characters.front().settings;
    job.frame = frame;
    if (Status s = job.validate(); !s.ok()) {
      error = s.message();
      return;
    }
    jobs.parallel_for(job.range_count(), [&](std::size_t r) {
      Character& ch = characters[r];
      const double start = thread_cpu_ms();
      c.motion.evaluate(time + ch.phase, &ch.targets);
      ch.status = job.run_range(static_cast<std::uint32_t>(r));
      ch.result = members[r].result;
      ch.cpu_ms = thread_cpu_ms() - start;
    });
    time += kDt;
    ++frame;
    for (std::size_t i = 0; i < characters.size(); ++i) {
      const Character& ch = characters[i];
      if (!ch.status.ok()) {
        error = ch.status.message();
        return;
      }
      if (!counted) continue;
      if (members[i].solved) {
        count(ch);
      } else {
        // A carried member's frame is a character frame too: its cost (the
        // track only) counts, its last solve's energy is not counted again.
        cpu_ms += ch.cpu_ms;
        carried_frames += 1;
      }
    }
  }
  double carried_frames = 0;
};

void set_counters(benchmark::State& state, const Crowd& crowd, double frame_ms) {
  const auto n = static_cast<double>(crowd.characters.size());
  state.counters["characters"] = n;
  state.counters["threads"] = kThreads;
  state.counters["ms_per_character"] = frame_ms / n;
  state.counters["characters_per_frame"] = n * kFrameMs / frame_ms;
  // The same from the CPU time the characters' jobs took on their threads:
  // both threads' 16.7 ms over one character's CPU time. Less sensitive than
  // the wall clock to other processes on a shared machine; it leaves out the
  // job system's and the batch record's own time.
  // Carried frames (solve_half_rate) are character frames too.
  const double cpu_per_character = crowd.cpu_ms / std::max(1.0, crowd.frames + crowd.carried_frames);
  state.counters["solved_share"] = crowd.frames / std::max(1.0, crowd.frames + crowd.carried_frames);
  state.counters["cpu_ms_per_character"] = cpu_per_character;
  state.counters["characters_per_frame_cpu"] = kThreads * kFrameMs / std::max(1e-9, cpu_per_character);
  state.counters["mean_energy"] = crowd.energy / std::max(1.0, crowd.frames);
  state.counters["restarted"] = crowd.restarted / std::max(1.0, crowd.frames);
  // Per solved character frame, in ms of one thread (wall clock inside the
  // job): where the frame's time goes, by phase (frame_phases.h);
  // gn_iterations: warm + shadow.
  crowd.phases.set_counters(state);
  state.counters["warm_iterations"] = crowd.iterations / std::max(1.0, crowd.frames);
}

void cpu_crowd(benchmark::State& state, const Content* (*content)(), Variant variant, long n, int refactor) {
  const Content& c = *content();
  if (!c.error.empty()) {
    state.SkipWithError(c.error.c_str());
    return;
  }
  CrowdJobs jobs(kThreads);
  Crowd crowd(c, static_cast<std::size_t>(n), variant, jobs, refactor);
  if (!crowd.error.empty()) {
    state.SkipWithError(crowd.error.c_str());
    return;
  }
  double total_ms = 0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    crowd.step(c, jobs);
    total_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    if (!crowd.error.empty()) {
      state.SkipWithError(crowd.error.c_str());
      return;
    }
  }
  set_counters(state, crowd, total_ms / static_cast<double>(state.iterations()));
  state.SetLabel(variant == Variant::kCpuFast ? best_upsample_kernel_name() : "");
}

#if SHELLIK_BENCH_HAVE_GPU
void gpu_crowd(benchmark::State& state, const Content* (*content)(), long n, int refactor) {
  const Content& c = *content();
  if (!c.error.empty()) {
    state.SkipWithError(c.error.c_str());
    return;
  }
  Gpu& g = gpu_context();
  if (!g.error.empty()) {
    state.SkipWithError(("no Vulkan device: " + g.error).c_str());
    return;
  }
  std::unique_ptr<gpu::GpuBinding> binding;
  if (Status s = g.pass->create_binding(c.asset.level(c.level).upsample, {}, &binding);
      !s.ok() || binding->upload_pending()) {
    state.SkipWithError(s.ok() ? "the binding needs a staging upload (not benchmarked)" : s.message());
    return;
  }
  CrowdJobs jobs(kThreads);
  Crowd crowd(c, static_cast<std::size_t>(n), Variant::kGpuBatch, jobs, refactor);
  if (!crowd.error.empty()) {
    state.SkipWithError(crowd.error.c_str());
    return;
  }
  std::vector<std::unique_ptr<gpu::GpuInstance>> owned(crowd.characters.size());
  std::vector<gpu::GpuInstance*> list;
  for (auto& inst : owned) {
    if (Status s = g.pass->create_instance(*binding, {}, &inst); !s.ok()) {
      state.SkipWithError(s.message());
      return;
    }
    list.push_back(inst.get());
  }
  const VkDevice dev = g.device.device();
  VkCommandBufferBeginInfo bi{};
  bi.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO;
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  VkSubmitInfo si{};
  si.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO;
  si.commandBufferCount = 1;
  si.pCommandBuffers = &g.cmd;
  double total_ms = 0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    // The solves on the threads, each character's upload with its solve
    // (update() writes only that instance's mapped buffers).
    jobs.parallel_for(crowd.characters.size(), [&](std::size_t i) {
      Character& ch = crowd.characters[i];
      play(c, ch, crowd.time);
      if (!ch.status.ok()) return;
      const double upload_start = thread_cpu_ms();
      ch.status = list[i]->update(0, ch.instance->frames(), ch.instance->alpha_float(), ch.instance->coarse_alpha_float());
      ch.cpu_ms += thread_cpu_ms() - upload_start;
    });
    crowd.time += kDt;
    for (const Character& ch : crowd.characters) {
      if (!ch.status.ok()) crowd.error = ch.status.message();
      crowd.count(ch);
    }
    vkResetCommandBuffer(g.cmd, 0);
    vkBeginCommandBuffer(g.cmd, &bi);
    const Status s = g.pass->record(g.cmd, 0, list);
    vkEndCommandBuffer(g.cmd);
    const bool submitted = s.ok() && vkQueueSubmit(g.device.queue(), 1, &si, g.fence) == VK_SUCCESS;
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    total_ms += ms;
    state.SetIterationTime(ms / 1e3);
    if (!crowd.error.empty() || !s.ok() || !submitted) {
      state.SkipWithError(!crowd.error.empty() ? crowd.error.c_str() : !s.ok() ? s.message() : "vkQueueSubmit failed");
      break;
    }
    // The GPU's share, off the clock (on lavapipe it is CPU threads too).
    if (vkWaitForFences(dev, 1, &g.fence, VK_TRUE, UINT64_MAX) != VK_SUCCESS) {
      state.SkipWithError("vkWaitForFences failed");
      break;
    }
    vkResetFences(dev, 1, &g.fence);
  }
  vkDeviceWaitIdle(dev);
  set_counters(state, crowd, total_ms / static_cast<double>(std::max<benchmark::IterationCount>(1, state.iterations())));
  state.SetLabel(g.device.device_name());
}
#endif

const Content* creature_content() { return &creature(); }
const Content* lion_content() { return &lion(); }

}  // namespace
}  // namespace shellik::bench

int main(int argc, char** argv) {
  using namespace shellik::bench;
  struct Source {
    const char* name;
    const Content* (*content)();
  };
  const Source sources[] = {{"creature", creature_content}, {"lion", lion_content}};
  const long sizes[] = {64, 128, 256};
  // refactor: SolveSettings::refactor_interval (1: a fresh factor every
  // frame; k: one factor shared by k frames, the others conjugate gradients
  // preconditioned by it). The rows named _reuse<k> carry it.
  for (const Source& source : sources)
    for (const int refactor : {1, 4, 8})
      for (const long n : sizes) {
        const std::string reuse = refactor == 1 ? "" : "_reuse" + std::to_string(refactor);
        const std::string prefix = "Crowd/" + std::string(source.name) + "/";
        const std::string suffix = reuse + "/" + std::to_string(n);
        benchmark::RegisterBenchmark((prefix + "solve" + suffix).c_str(), cpu_crowd, source.content, Variant::kSolve,
                                     n, refactor)
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime();
        if (refactor != 1) continue;  // the reuse rows measure the solve alone
        benchmark::RegisterBenchmark((prefix + "solve_half_rate" + suffix).c_str(), cpu_crowd, source.content,
                                     Variant::kSolveHalfRate, n, refactor)
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime();
        benchmark::RegisterBenchmark((prefix + "solve_shadow_rest" + suffix).c_str(), cpu_crowd, source.content,
                                     Variant::kSolveShadowRest, n, refactor)
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime();
        benchmark::RegisterBenchmark((prefix + "cpu_fast" + suffix).c_str(), cpu_crowd, source.content,
                                     Variant::kCpuFast, n, refactor)
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime();
#if SHELLIK_BENCH_HAVE_GPU
        benchmark::RegisterBenchmark((prefix + "gpu_batch" + suffix).c_str(), gpu_crowd, source.content, n, refactor)
            ->Unit(benchmark::kMillisecond)
            ->UseManualTime();
#endif
      }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

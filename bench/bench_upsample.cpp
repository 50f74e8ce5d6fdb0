// bench_upsample: the upsampler on three real meshes (BENCHMARKS.md).
//   Upsample/cpu/<size>          the CPU reference UpsampleJob (positions and normals), one thread
//   Upsample/cpu_fast/<size>     the fast CPU path (shellik/fast_upsample.h): phase 1 and
//                                every render vertex in one range, one thread
//   Upsample/gpu/<size>          the Vulkan pass, one instance: update() + record() + submit + wait
//   Upsample/gpu_batch16/<size>  16 instances of the same binding in one command buffer
//                                (time per batch)
//   Baseline/lbs/<size>          a plain linear-blend-skinning loop, K = 8, positions only
//   Baseline/lbs_detail_normals/<size>  the same plus the 8 examples' detail and a
//                                rotated rest normal (bench/lbs_baseline.h)
//   Baseline/lbs_gpu/<size>      a plain skinning compute shader, K = 8, positions only,
//                                run as the pass is (bench/lbs_gpu_baseline.h)
//   Baseline/lbs_gpu_batch16/<size>  the same for 16 characters in one command buffer
// Upsample/cpu and cpu_fast rows also report x_lbs and x_lbs_detail_normals: their time over
// the yardstick's, from 15 interleaved calls of each after the timed loop
// (medians), so the ratio is measured in one run on the same machine state.
// The GPU rows use wall-clock time (the CPU mostly waits on the fence), and
// report x_lbs_gpu: their time over Baseline/lbs_gpu's with as many
// characters, measured the same interleaved way.
// Sizes: 5k (sumner_lion_poses.glb, 5,000 vertices), 42k (sumner_elephant_poses.glb,
// 42,321) and 134k (static/cyberware_igea_tris.glb, 134,345), each with a synthetic
// binding (tests/gpu/synthetic_binding.h): 500 coarse vertices, 8 influences,
// 8 examples of detail, 100 duplicated render vertices, and the render
// vertices shuffled: every row misses the cache, a worst case no real mesh
// has. real_5k, real_42k and real_134k are the same meshes baked here (one
// 500-vertex level: the asset's own binding and detail, the render vertices
// in the file's order; the igea, static, with one bent example), posed at
// their first example: what a game's upsampling meets, beside the same
// yardsticks, which then read the binding in that same order. The GPU is whatever
// the Vulkan loader finds first (lavapipe in this project's VM: set
// VK_DRIVER_FILES); the benchmark names the device in its context.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "shellik/asset.h"
#include "shellik/baker/bake.h"
#include "shellik/baker/import.h"
#include "shellik/instance.h"
#include "lbs_baseline.h"
#include "shellik/fast_upsample.h"
#include "shellik/upsample.h"
#include "synthetic_binding.h"

#if SHELLIK_BENCH_HAVE_GPU
#include "lbs_gpu_baseline.h"
#include "bench_gpu_context.h"
#endif

#ifndef SHELLIK_SHARED_DATA_DIR
#define SHELLIK_SHARED_DATA_DIR ""
#endif

namespace shellik::bench {
namespace {

struct Mesh {
  const char* size;
  const char* file;
  bool real = false;  // baked here: the asset's own binding, render vertices in the file's order
};
constexpr Mesh kMeshes[] = {{"5k", "poses/sumner_lion_poses.glb"},
                            {"42k", "poses/sumner_elephant_poses.glb"},
                            {"134k", "static/cyberware_igea_tris.glb"},
                            {"real_5k", "poses/sumner_lion_poses.glb", true},
                            {"real_42k", "poses/sumner_elephant_poses.glb", true},
                            {"real_134k", "static/cyberware_igea_tris.glb", true}};

struct Workload {
  std::string error;
  testing::SyntheticBinding binding;  // the synthetic rows'
  // The real rows': the baked asset (its bytes must outlive it).
  std::vector<std::byte> bytes;
  Asset asset;
  UpsampleData data;
  std::vector<CoarseFrame> frames;
  std::vector<float> alpha;
  double diagonal = 0;
};

// A static mesh (the igea head) gets one example to bake: the rest bent
// smoothly about its box's middle, so that the detail is not all zero.
void add_bent_example(PoseSet* poses) {
  Vec3 lo = poses->rest[0], hi = poses->rest[0];
  for (const Vec3& p : poses->rest) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double height = std::max(1e-9, hi.y() - lo.y());
  std::vector<Vec3> bent = poses->rest;
  for (Vec3& p : bent) {
    const double u = (p.y() - lo.y()) / height;  // 0 at the bottom, 1 at the top
    const double a = 0.4 * u * u;
    const double z = p.z(), y = p.y() - lo.y();
    p.y() = lo.y() + std::cos(a) * y - std::sin(a) * z;
    p.z() = std::sin(a) * y + std::cos(a) * z;
  }
  poses->examples.push_back(std::move(bent));
  poses->names.push_back("bent");
}

// The real rows' workload: the mesh baked with one 500-vertex level (the
// synthetic binding's coarse count) and the render vertices in the file's own
// order, posed at its first example (Instance::pose_example: its frames and
// α), as a game frame would leave them.
void bake_real(const std::string& path, Workload* w) {
  PoseSet poses;
  if (Status s = baker::import_pose_set_gltf(path, &poses); !s.ok()) {
    w->error = path + ": " + s.message() + " (SHELLIK_SHARED_DATA_DIR=" SHELLIK_SHARED_DATA_DIR ")";
    return;
  }
  if (poses.examples.empty()) add_bent_example(&poses);
  baker::BakeDescription description;
  description.levels = {500};
  if (Status s = baker::bake(poses, {}, description, &w->bytes); !s.ok()) {
    w->error = path + ": bake: " + s.message();
    return;
  }
  std::unique_ptr<Instance> instance;
  Status s = Asset::open(w->bytes, &w->asset);
  if (s.ok()) s = Instance::create(w->asset, {}, &instance);
  if (s.ok()) s = instance->pose_example(0);
  if (!s.ok()) {
    w->error = path + ": " + s.message();
    return;
  }
  w->data = w->asset.level(0).upsample;
  w->frames.assign(instance->frames().begin(), instance->frames().end());
  w->alpha.assign(instance->alpha_float().begin(), instance->alpha_float().end());
  w->diagonal = w->asset.bbox_diagonal();
}

// Built once per process, on first use, so a filtered run loads only what it needs.
const Workload& workload(const Mesh& mesh) {
  static std::map<std::string, std::unique_ptr<Workload>> cache;
  std::unique_ptr<Workload>& w = cache[mesh.size];
  if (w) return *w;
  w = std::make_unique<Workload>();
  const std::string path = std::string(SHELLIK_SHARED_DATA_DIR) + "/" + mesh.file;
  if (mesh.real) {
    bake_real(path, w.get());
    return *w;
  }
  PoseSet poses;
  if (Status s = baker::import_pose_set_gltf(path, &poses); !s.ok()) {
    w->error = std::string(mesh.file) + ": " + s.message() + " (SHELLIK_SHARED_DATA_DIR=" SHELLIK_SHARED_DATA_DIR ")";
    return *w;
  }
  testing::SyntheticBindingOptions options;
  options.coarse_count = 500;
  options.example_count = 8;
  options.duplicated_render_vertices = 100;
  w->binding = testing::make_synthetic_binding(poses.rest, poses.triangles, options);
  w->data = w->binding.data();
  w->frames = testing::random_frames(w->binding, 7);
  w->alpha = testing::random_alpha(w->binding, 7);
  w->diagonal = w->binding.diagonal;
  return *w;
}

void set_counters(benchmark::State& state, const Workload& w) {
  state.counters["render_vertices"] = w.data.render_vertex_count;
  state.counters["coarse"] = w.data.coarse_vertex_count;
  // Subnormal influence weights make every multiply by them slow on x86.
  double subnormal = 0;
  for (const Influences& in : w.data.influences)
    for (float weight : in.weight) subnormal += std::fpclassify(weight) == FP_SUBNORMAL ? 1 : 0;
  state.counters["subnormal_weights"] = subnormal;
}

// The median of `count` (odd) timed calls.
double median_seconds(const std::function<void()>& call, std::vector<double>* samples, int count = 15) {
  samples->clear();
  for (int i = 0; i < count; ++i) {
    const auto start = std::chrono::steady_clock::now();
    call();
    samples->push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  const auto middle = samples->begin() + count / 2;
  std::nth_element(samples->begin(), middle, samples->end());
  return *middle;
}

void baseline(benchmark::State& state, const Mesh* mesh, bool detail_normals) {
  const Workload& w = workload(*mesh);
  if (!w.error.empty()) {
    state.SkipWithError(w.error.c_str());
    return;
  }
  const LbsBaseline lbs(w.data);
  std::vector<Float3> positions(w.data.render_vertex_count), normals(w.data.render_vertex_count);
  for (auto _ : state) {
    if (detail_normals)
      lbs.run_detail_normals(w.data, w.frames, w.alpha, positions, normals);
    else
      lbs.run(w.data, w.frames, positions);
    benchmark::DoNotOptimize(positions.data());
    benchmark::DoNotOptimize(normals.data());
    benchmark::ClobberMemory();
  }
  set_counters(state, w);
}

// The ratios to the yardsticks, interleaved so that both see the same machine.
void report_ratios(benchmark::State& state, const Workload& w, const std::function<void()>& call) {
  const LbsBaseline lbs(w.data);
  std::vector<Float3> base_positions(w.data.render_vertex_count), base_normals(w.data.render_vertex_count);
  std::vector<double> samples;
  double shellik = 0, plain = 0, full = 0;
  for (int round = 0; round < 3; ++round) {
    shellik += median_seconds(call, &samples);
    plain += median_seconds([&] { lbs.run(w.data, w.frames, base_positions); }, &samples);
    full += median_seconds([&] { lbs.run_detail_normals(w.data, w.frames, w.alpha, base_positions, base_normals); },
                           &samples);
  }
  benchmark::DoNotOptimize(base_positions.data());
  state.counters["x_lbs"] = shellik / plain;
  state.counters["x_lbs_detail_normals"] = shellik / full;
}

void cpu_upsample(benchmark::State& state, const Mesh* mesh) {
  const Workload& w = workload(*mesh);
  if (!w.error.empty()) {
    state.SkipWithError(w.error.c_str());
    return;
  }
  std::vector<Float3> scratch(w.data.shell_vertex_count), positions(w.data.render_vertex_count),
      normals(w.data.render_vertex_count);
  UpsampleJob job;
  job.data = &w.data;
  job.frames = w.frames;
  job.alpha = w.alpha;
  job.shell_scratch = scratch;
  job.positions = positions;
  job.normals = normals;
  for (auto _ : state) {
    const Status s = job.run();
    if (!s.ok()) {
      state.SkipWithError(s.message());
      break;
    }
    benchmark::DoNotOptimize(positions.data());
    benchmark::ClobberMemory();
  }
  set_counters(state, w);
  report_ratios(state, w, [&] { (void)job.run(); });
}

// The fast path (shellik/fast_upsample.h), one thread: phase 1, then
// positions and normals, each over every render vertex in one range.
void cpu_fast_upsample(benchmark::State& state, const Mesh* mesh) {
  const Workload& w = workload(*mesh);
  if (!w.error.empty()) {
    state.SkipWithError(w.error.c_str());
    return;
  }
  UpsampleLayout layout;
  UpsampleFrame frame;
  if (Status s = UpsampleLayout::create(w.data, &layout); !s.ok() || !(s = frame.create(layout)).ok()) {
    state.SkipWithError(s.message());
    return;
  }
  std::vector<Float3> positions(w.data.render_vertex_count), normals(w.data.render_vertex_count);
  const UpsampleFrameJob prepare{&layout, w.frames, &frame};
  UpsamplePositionsJob position_job;
  position_job.layout = &layout;
  position_job.frame = &frame;
  position_job.alpha = w.alpha;
  position_job.end = w.data.render_vertex_count;
  position_job.positions = positions;
  const UpsampleNormalsJob normal_job{&layout, &frame, 0, w.data.render_vertex_count, normals};
  const auto run = [&] {
    Status s = prepare.run();
    if (s.ok()) s = position_job.run();
    if (s.ok()) s = normal_job.run();
    return s;
  };
  for (auto _ : state) {
    const Status s = run();
    if (!s.ok()) {
      state.SkipWithError(s.message());
      break;
    }
    benchmark::DoNotOptimize(positions.data());
    benchmark::ClobberMemory();
  }
  set_counters(state, w);
  state.counters["signs_aligned"] = frame.signs_aligned() ? 1 : 0;
  state.counters["layout_MB"] = static_cast<double>(layout.memory_bytes()) / 1e6;
  state.SetLabel(best_upsample_kernel_name());
  report_ratios(state, w, [&] { (void)run(); });
}

#if SHELLIK_BENCH_HAVE_GPU
// The yardstick for `characters` characters of `w`, checked once against the
// CPU loop (a wrong yardstick would make every ratio meaningless).
std::string make_lbs_gpu(Gpu& g, const Workload& w, std::uint32_t characters, LbsGpuBaseline* out) {
  if (std::string e = out->create(&g.device, w.data, characters); !e.empty()) return e;
  if (std::string e = out->run(w.frames); !e.empty()) return e;
  std::vector<Float4> gpu;
  if (std::string e = out->read_positions(characters - 1, &gpu); !e.empty()) return e;
  std::vector<Float3> cpu(w.data.render_vertex_count);
  LbsBaseline(w.data).run(w.data, w.frames, cpu);
  double worst = 0;
  for (std::size_t r = 0; r < cpu.size(); ++r)
    worst = std::max({worst, std::fabs(double{cpu[r].x} - gpu[r].x), std::fabs(double{cpu[r].y} - gpu[r].y),
                      std::fabs(double{cpu[r].z} - gpu[r].z)});
  if (!(worst <= 1e-5 * w.diagonal)) return "the GPU yardstick disagrees with the CPU loop";
  return "";
}

void lbs_gpu_baseline(benchmark::State& state, const Mesh* mesh, int characters) {
  Gpu& g = gpu_context();
  if (!g.error.empty()) {
    state.SkipWithError(("no Vulkan device: " + g.error).c_str());
    return;
  }
  const Workload& w = workload(*mesh);
  if (!w.error.empty()) {
    state.SkipWithError(w.error.c_str());
    return;
  }
  LbsGpuBaseline lbs;
  if (std::string e = make_lbs_gpu(g, w, static_cast<std::uint32_t>(characters), &lbs); !e.empty()) {
    state.SkipWithError(e.c_str());
    return;
  }
  for (auto _ : state) {
    if (std::string e = lbs.run(w.frames); !e.empty()) {
      state.SkipWithError(e.c_str());
      break;
    }
  }
  set_counters(state, w);
  state.counters["instances"] = characters;
  state.SetLabel(g.device.device_name());
}

void gpu_upsample(benchmark::State& state, const Mesh* mesh, int instance_count) {
  Gpu& g = gpu_context();
  if (!g.error.empty()) {
    state.SkipWithError(("no Vulkan device: " + g.error).c_str());
    return;
  }
  const Workload& w = workload(*mesh);
  if (!w.error.empty()) {
    state.SkipWithError(w.error.c_str());
    return;
  }
  std::unique_ptr<gpu::GpuBinding> binding;
  if (Status s = g.pass->create_binding(w.data, {}, &binding); !s.ok() || binding->upload_pending()) {
    state.SkipWithError(s.ok() ? "the binding needs a staging upload (not benchmarked)" : s.message());
    return;
  }
  std::vector<std::unique_ptr<gpu::GpuInstance>> owned(static_cast<std::size_t>(instance_count));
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
  // One frame: update() + record() + submit + wait. "" or what failed.
  const auto frame = [&]() -> std::string {
    for (gpu::GpuInstance* inst : list) (void)inst->update(0, w.frames, w.alpha);
    vkResetCommandBuffer(g.cmd, 0);
    vkBeginCommandBuffer(g.cmd, &bi);
    const Status s = g.pass->record(g.cmd, 0, list);
    vkEndCommandBuffer(g.cmd);
    if (!s.ok()) return s.message();
    if (vkQueueSubmit(g.device.queue(), 1, &si, g.fence) != VK_SUCCESS ||
        vkWaitForFences(dev, 1, &g.fence, VK_TRUE, UINT64_MAX) != VK_SUCCESS)
      return "vkQueueSubmit or vkWaitForFences failed";
    vkResetFences(dev, 1, &g.fence);
    return "";
  };
  for (auto _ : state) {
    if (std::string e = frame(); !e.empty()) {
      state.SkipWithError(e.c_str());
      break;
    }
  }
  vkDeviceWaitIdle(dev);
  set_counters(state, w);
  state.counters["instances"] = instance_count;
  state.counters["binding_MB"] = static_cast<double>(binding->memory_bytes()) / 1e6;
  state.counters["instance_MB"] = static_cast<double>(owned[0]->memory_bytes()) / 1e6;
  state.SetLabel(g.device.device_name());

  // The ratio to the yardstick with as many characters, interleaved (7 calls
  // a round: a 16-character batch at 134k takes a second on lavapipe).
  LbsGpuBaseline lbs;
  if (std::string e = make_lbs_gpu(g, w, static_cast<std::uint32_t>(instance_count), &lbs); !e.empty()) {
    state.SkipWithError(e.c_str());
    return;
  }
  std::vector<double> samples;
  double pass = 0, plain = 0;
  for (int round = 0; round < 3; ++round) {
    pass += median_seconds([&] { (void)frame(); }, &samples, 7);
    plain += median_seconds([&] { (void)lbs.run(w.frames); }, &samples, 7);
  }
  state.counters["x_lbs_gpu"] = pass / plain;
}
#endif

}  // namespace
}  // namespace shellik::bench

int main(int argc, char** argv) {
  using namespace shellik::bench;
  for (const Mesh& mesh : kMeshes) {
    benchmark::RegisterBenchmark((std::string("Upsample/cpu/") + mesh.size).c_str(), cpu_upsample, &mesh)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark((std::string("Upsample/cpu_fast/") + mesh.size).c_str(), cpu_fast_upsample, &mesh)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark((std::string("Baseline/lbs/") + mesh.size).c_str(), baseline, &mesh, false)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark((std::string("Baseline/lbs_detail_normals/") + mesh.size).c_str(), baseline, &mesh,
                                 true)
        ->Unit(benchmark::kMillisecond);
#if SHELLIK_BENCH_HAVE_GPU
    benchmark::RegisterBenchmark((std::string("Upsample/gpu/") + mesh.size).c_str(), gpu_upsample, &mesh, 1)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark((std::string("Upsample/gpu_batch16/") + mesh.size).c_str(), gpu_upsample, &mesh, 16)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark((std::string("Baseline/lbs_gpu/") + mesh.size).c_str(), lbs_gpu_baseline, &mesh, 1)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark((std::string("Baseline/lbs_gpu_batch16/") + mesh.size).c_str(), lbs_gpu_baseline,
                                 &mesh, 16)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
#endif
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

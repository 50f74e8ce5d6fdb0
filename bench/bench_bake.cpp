// bench_bake: the baker on real meshes (BENCHMARKS.md). One bake per
// benchmark (they take seconds); counters give the asset size by section and
// the time of each step.
//   Bake/lion      sumner_lion_poses.glb, 5,000 vertices, 9 examples, levels 500 + 150, 4 feet
//   Bake/elephant  sumner_elephant_poses.glb, 42,321 vertices, 10 examples, levels 500 + 150
//   Bake/igea      static/cyberware_igea_tris.glb, 134,345 vertices, with 4 generated
//                  examples (bend and twist about its vertical axis), levels 500 + 150
#include <benchmark/benchmark.h>

#include <string>

#include "shellik/baker/bake.h"
#include "shellik/baker/import.h"
#include "shellik/content/deformers.h"
#include "shellik/content/selection.h"

#ifndef SHELLIK_SHARED_DATA_DIR
#define SHELLIK_SHARED_DATA_DIR ""
#endif

namespace shellik::bench {
namespace {

void bake_file(benchmark::State& state, const char* file, bool generate_examples, bool feet) {
  PoseSet poses;
  const std::string path = std::string(SHELLIK_SHARED_DATA_DIR) + "/" + file;
  if (Status s = baker::import_pose_set_gltf(path, &poses); !s.ok()) {
    state.SkipWithError(s.message());
    return;
  }
  if (generate_examples) {
    Eigen::AlignedBox3d box;
    for (const Vec3& p : poses.rest) box.extend(p);
    const Vec3 c = box.center();
    const Vec3 axis = Vec3::UnitY();
    const double h = box.sizes().y();
    const Vec3 bottom = c - 0.5 * h * axis;
    poses.examples = {content::twist(poses.rest, bottom, axis, 0.6, 0.0, h),
                      content::twist(poses.rest, bottom, axis, -0.6, 0.0, h),
                      content::stretch(poses.rest, bottom, axis, 1.2, 0.4 * h, 0.8 * h),
                      content::bend(poses.rest, bottom, axis, Vec3::UnitX(), 0.5, 0.3 * h, 0.9 * h)};
    poses.names = {"twist_plus", "twist_minus", "stretch", "bend"};
  }
  baker::BakeDescription d;
  d.levels = {500, 150};
  if (feet) {
    const auto f = content::lowest_vertex_per_quadrant(poses.rest, Vec3::UnitY(), Vec3::UnitZ());
    const char* names[4] = {"foot_fl", "foot_fr", "foot_bl", "foot_br"};
    for (int i = 0; i < 4; ++i) d.handles.push_back({names[i], {f[static_cast<std::size_t>(i)]}, "", 1, "", false});
  }
  baker::BakeReport report;
  std::vector<std::byte> bytes;
  for (auto _ : state) {
    if (Status s = baker::bake(poses, {}, d, &bytes, &report); !s.ok()) {
      state.SkipWithError(s.message());
      return;
    }
  }
  state.counters["asset_MB"] = static_cast<double>(bytes.size()) / 1e6;
  for (const auto& [kind, size] : report.section_bytes) state.counters[kind + "_MB"] = static_cast<double>(size) / 1e6;
  for (const auto& [step, ms] : report.timings_ms) state.counters[step + "_s"] = ms / 1e3;
}

}  // namespace

BENCHMARK_CAPTURE(bake_file, lion, "poses/sumner_lion_poses.glb", false, true)
    ->Name("Bake/lion")->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK_CAPTURE(bake_file, elephant, "poses/sumner_elephant_poses.glb", false, false)
    ->Name("Bake/elephant")->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK_CAPTURE(bake_file, igea, "static/cyberware_igea_tris.glb", true, false)
    ->Name("Bake/igea")->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace shellik::bench

#include "fuzz_support.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <span>
#include <vector>

#include "shellik/asset.h"
#include "shellik/frame_job.h"
#include "shellik/instance.h"

namespace shellik::fuzz {

std::string write_scratch(const std::uint8_t* data, std::size_t size, const char* suffix) {
  const char* dir = std::getenv("TMPDIR");
  const std::string path = std::string(dir != nullptr && *dir != '\0' ? dir : "/tmp") + "/shellik-fuzz-" +
                           std::to_string(static_cast<long>(getpid())) + suffix;
  FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  return path;
}

namespace {

void require(bool condition, const char* what) {
  if (!condition) {
    std::fprintf(stderr, "shellik fuzz: %s\n", what);
    std::abort();
  }
}

bool finite(std::span<const Float3> v) {
  for (const Float3& p : v)
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) return false;
  return true;
}

}  // namespace

void exercise_asset(const std::uint8_t* data, std::size_t size) {
  // The blob must outlive the asset (views into it) and be 8-byte aligned as a file read would be.
  std::vector<std::uint64_t> storage((size + 7) / 8);
  if (size > 0) std::memcpy(storage.data(), data, size);
  const std::span<const std::byte> blob(reinterpret_cast<const std::byte*>(storage.data()), size);
  Asset asset;
  if (!Asset::open(blob, &asset).ok()) return;
  // Keep the work per input bounded: big assets only open.
  if (asset.render_vertex_count() > 200000 || asset.shell_vertex_count() > 200000) return;
  std::vector<Float3> positions(asset.render_vertex_count()), normals(asset.render_vertex_count());
  for (std::uint32_t l = 0; l < asset.level_count() && l < 4; ++l) {
    InstanceConfig config;
    config.level = asset.level_count() - 1 - l;
    std::unique_ptr<Instance> instance;
    if (!Instance::create(asset, config, &instance).ok()) continue;
    std::vector<HandleTarget> targets;
    for (std::uint32_t h = 0; h < asset.handle_count() && targets.size() < 8; ++h) {
      if (asset.handle_kind(h) == asset::HandleKind::kFrozen) continue;
      HandleTarget t;
      t.handle = static_cast<std::int32_t>(h);
      t.kind = HandleTarget::Kind::kTransform;
      t.transform.col(3) = Vec3(0.1, 0.05 * h, -0.1) * asset.bbox_diagonal();
      targets.push_back(t);
    }
    for (int frame = 0; frame < 2; ++frame) {
      FrameJob job;
      job.instance = instance.get();
      if (frame == 1) job.targets = targets;
      job.settings = frame_settings(2);
      job.positions = positions;
      job.normals = normals;
      std::vector<double> alpha;
      if (!instance->solver_config().solve_alpha) {
        alpha.assign(asset.example_count(), 0.0);
        if (!alpha.empty()) alpha[0] = 0.5;
        job.alpha = alpha;
      }
      if (!job.run().ok()) break;
      require(finite(positions) && finite(normals), "an accepted frame gave a non-finite render output");
      for (const Vec3& p : instance->coarse_positions()) require(p.allFinite(), "an accepted frame gave a non-finite pose");
    }
  }
}

}  // namespace shellik::fuzz

// Assets baked before the regions (issue 31) open and play bit for bit:
// tests/data/compat holds an asset of the build of 24 Dec 2026 (commit
// 6995d89, before region sections existed) and the frames that build's
// runtime played from it. Any later build must reproduce those frames
// exactly. SHELLIK_WRITE_COMPAT=1 writes the frames file instead (only ever
// from the build that baked the asset).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include "shellik/asset.h"
#include "shellik/frame_job.h"
#include "shellik/instance.h"

namespace shellik {
namespace {

const std::filesystem::path kCompat = std::filesystem::path(SHELLIK_COMPAT_DATA_DIR);

std::vector<std::byte> read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<char> chars((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::byte> bytes(chars.size());
  std::memcpy(bytes.data(), chars.data(), chars.size());
  return bytes;
}

// 16 frames on every level: each target handle's rest centroid moved along
// its own smooth path (a tenth of the diagonal), one FrameJob a frame with
// the defaults; the render positions and α of every frame, back to back.
std::vector<float> play(const Asset& asset) {
  std::vector<float> out;
  for (std::uint32_t level = 0; level < asset.level_count(); ++level) {
    std::unique_ptr<Instance> instance;
    InstanceConfig config;
    config.level = level;
    // Bits that match across CPUs: the portable kernels and the reference upsampler.
    config.linear_solver = LinearSolver::kBlockCholeskyPortable;
    config.upsampler = CpuUpsampler::kReference;
    EXPECT_TRUE(Instance::create(asset, config, &instance).ok());
    if (!instance) return out;
    std::vector<Float3> positions(asset.render_vertex_count());
    const auto rest = asset.level(level).upsample.shell_rest;
    for (int frame = 0; frame < 16; ++frame) {
      std::vector<HandleTarget> targets;
      for (std::uint32_t h = 0; h < asset.handle_count(); ++h) {
        if (asset.handle_kind(h) != asset::HandleKind::kTarget) continue;
        Vec3 centroid = Vec3::Zero();
        for (std::uint32_t v : asset.handle_shell_vertices(h)) centroid += Vec3(rest[v].x, rest[v].y, rest[v].z);
        centroid /= static_cast<double>(asset.handle_shell_vertices(h).size());
        const double t = 0.25 * frame + h;
        HandleTarget target;
        target.handle = static_cast<std::int32_t>(h);
        target.point = centroid + 0.1 * asset.bbox_diagonal() * Vec3(std::sin(t), 0.5 * std::sin(1.3 * t), 0.3 * std::cos(t));
        targets.push_back(target);
      }
      FrameJob job;
      job.instance = instance.get();
      job.targets = targets;
      job.positions = positions;
      EXPECT_TRUE(job.run().ok());
      for (const Float3& p : positions) out.insert(out.end(), {p.x, p.y, p.z});
      for (double a : instance->alpha()) out.push_back(static_cast<float>(a));
    }
  }
  return out;
}

void check(const char* name) {
  const std::vector<std::byte> bytes = read_file(kCompat / (std::string(name) + ".shk"));
  ASSERT_FALSE(bytes.empty()) << "missing " << (kCompat / name);
  Asset asset;
  const Status s = Asset::open(bytes, &asset);
  ASSERT_TRUE(s.ok()) << s.message();
  for (std::uint32_t l = 0; l < asset.level_count(); ++l) EXPECT_EQ(asset.level(l).model.region_count(), 1);
  const std::vector<float> frames = play(asset);
  const std::filesystem::path stored = kCompat / (std::string(name) + ".frames");
  if (std::getenv("SHELLIK_WRITE_COMPAT") != nullptr) {
    std::ofstream out(stored, std::ios::binary);
    out.write(reinterpret_cast<const char*>(frames.data()), static_cast<std::streamsize>(frames.size() * sizeof(float)));
    GTEST_SKIP() << "wrote " << stored;
  }
  const std::vector<std::byte> expected = read_file(stored);
  ASSERT_EQ(expected.size(), frames.size() * sizeof(float)) << stored;
  std::size_t first_difference = frames.size();
  for (std::size_t i = 0; i < frames.size() && first_difference == frames.size(); ++i)
    if (std::memcmp(&frames[i], expected.data() + i * sizeof(float), sizeof(float)) != 0) first_difference = i;
  EXPECT_EQ(first_difference, frames.size()) << "the frames differ first at float " << first_difference;
}

TEST(AssetCompat, TheBarOfTheBuildBeforeRegionsPlaysBitForBit) { check("bar_2026-12-24"); }

}  // namespace
}  // namespace shellik

// Assets of earlier builds open and play bit for bit (asset_schema.h,
// "Compatibility"; tests/data/compat/README.md says what each is):
//   - the bar baked before regions existed (commit 6995d89), with the frames
//     that build's runtime played from it, float by float;
//   - the creature, the flag, a skinned glTF (the project's skinned bar) and
//     an Assimp character (X/anim_test.x) baked on 24 Dec 2026, with a 64-bit
//     FNV-1a hash of every frame that build played (the frames themselves
//     would be megabytes).
// Any later build must reproduce those frames exactly. SHELLIK_WRITE_COMPAT=1
// writes the frames files instead (only ever from the build that baked the
// assets). Then the format's rules: a newer major version and an unknown
// required section are refused naming them, an unknown optional section and
// a newer minor version are read as before.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "asset_patch.h"
#include "shellik/asset.h"
#include "shellik/asset_container.h"
#include "shellik/asset_schema.h"
#include "shellik/frame_job.h"
#include "shellik/instance.h"

namespace shellik {
namespace {

const std::filesystem::path kCompat = std::filesystem::path(SHELLIK_COMPAT_DATA_DIR);

std::vector<std::byte> read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<char> chars((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::byte> bytes(chars.size());
  if (!chars.empty()) std::memcpy(bytes.data(), chars.data(), chars.size());  // a missing file: empty, no memcpy from null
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

// One 64-bit FNV-1a hash per played frame (positions and α of level l,
// frame f, in play()'s order): 16 frames a level.
std::vector<std::uint64_t> frame_hashes(const Asset& asset, const std::vector<float>& frames) {
  const std::size_t per_frame_floats = 3 * std::size_t{asset.render_vertex_count()} + asset.example_count();
  std::vector<std::uint64_t> hashes;
  for (std::size_t at = 0; at + per_frame_floats <= frames.size(); at += per_frame_floats) {
    std::uint64_t h = 0xcbf29ce484222325ull;
    const auto* b = reinterpret_cast<const unsigned char*>(frames.data() + at);
    for (std::size_t i = 0; i < per_frame_floats * sizeof(float); ++i) h = (h ^ b[i]) * 0x100000001b3ull;
    hashes.push_back(h);
  }
  return hashes;
}

void check_hashed(const std::string& name) {
  const std::vector<std::byte> bytes = read_file(kCompat / (name + ".shk"));
  ASSERT_FALSE(bytes.empty()) << "missing " << (kCompat / (name + ".shk"));
  Asset asset;
  const Status s = Asset::open(bytes, &asset);
  ASSERT_TRUE(s.ok()) << name << ": " << s.message();
  const std::vector<std::uint64_t> hashes = frame_hashes(asset, play(asset));
  ASSERT_EQ(hashes.size(), 16u * asset.level_count());
  const std::filesystem::path stored = kCompat / (name + ".frames.fnv1a");
  if (std::getenv("SHELLIK_WRITE_COMPAT") != nullptr) {
    std::ofstream out(stored);
    for (std::size_t i = 0; i < hashes.size(); ++i)
      out << "level " << i / 16 << " frame " << i % 16 << " " << std::hex << hashes[i] << std::dec << "\n";
    GTEST_SKIP() << "wrote " << stored;
  }
  std::ifstream in(stored);
  ASSERT_TRUE(in) << "missing " << stored;
  std::vector<std::uint64_t> expected;
  std::string word;
  std::size_t level = 0, frame = 0;
  std::uint64_t h = 0;
  while (in >> word >> level >> word >> frame >> std::hex >> h >> std::dec) expected.push_back(h);
  ASSERT_EQ(expected.size(), hashes.size()) << stored;
  for (std::size_t i = 0; i < hashes.size(); ++i)
    ASSERT_EQ(hashes[i], expected[i]) << name << ": level " << i / 16 << " frame " << i % 16
                                      << " plays other bits than the build that baked it";
}

TEST(AssetCompat, TheCreatureOf2026_12_24PlaysBitForBit) { check_hashed("creature_2026-12-24"); }
TEST(AssetCompat, TheFlagOf2026_12_24PlaysBitForBit) { check_hashed("flag_2026-12-24"); }
TEST(AssetCompat, ASkinnedGltfOf2026_12_24PlaysBitForBit) { check_hashed("skinned_bar_2026-12-24"); }
TEST(AssetCompat, AnAssimpCharacterOf2026_12_24PlaysBitForBit) { check_hashed("anim_test_x_2026-12-24"); }

// The container rebuilt from its sections plus `extra` (type, one element
// of `size` bytes), with `version` in its header: a test's asset of a later
// format.
std::vector<std::byte> rebuilt(const std::vector<std::byte>& bytes, std::uint32_t version,
                               std::vector<std::pair<std::uint32_t, std::vector<std::byte>>> extra) {
  asset::Container c;
  EXPECT_TRUE(asset::Container::open(bytes, &c).ok());
  struct Section {
    std::uint32_t type, element_size;
    std::vector<std::byte> bytes;
  };
  std::vector<Section> sections;
  for (std::uint32_t i = 0; i < c.section_count(); ++i) {
    const asset::SectionInfo s = c.section_at(i);
    sections.push_back({s.type, s.element_size, {s.bytes.begin(), s.bytes.end()}});
  }
  for (auto& [type, data] : extra)
    sections.push_back({type, static_cast<std::uint32_t>(data.size()), data});
  std::sort(sections.begin(), sections.end(), [](const Section& a, const Section& b) { return a.type < b.type; });
  std::size_t at = asset::kHeaderSize + sections.size() * asset::kSectionEntrySize;
  std::vector<std::uint64_t> offsets;
  for (const Section& s : sections) {
    at = (at + asset::kAlignment - 1) / asset::kAlignment * asset::kAlignment;
    offsets.push_back(at);
    at += s.bytes.size();
  }
  at = (at + asset::kAlignment - 1) / asset::kAlignment * asset::kAlignment;
  std::vector<std::byte> out(at);
  auto put32 = [&](std::size_t o, std::uint32_t v) { std::memcpy(out.data() + o, &v, 4); };
  auto put64 = [&](std::size_t o, std::uint64_t v) { std::memcpy(out.data() + o, &v, 8); };
  put32(0, asset::kMagic);
  put32(4, version);
  put64(8, out.size());
  put32(20, static_cast<std::uint32_t>(sections.size()));
  for (std::size_t i = 0; i < sections.size(); ++i) {
    const std::size_t e = asset::kHeaderSize + i * asset::kSectionEntrySize;
    put32(e, sections[i].type);
    put32(e + 4, sections[i].element_size);
    put64(e + 8, offsets[i]);
    put64(e + 16, sections[i].bytes.size());
    // An empty section's bytes have no data() to copy from (memcpy from null is
    // undefined even for 0 bytes: UBSan's nonnull-attribute).
    if (!sections[i].bytes.empty())
      std::memcpy(out.data() + offsets[i], sections[i].bytes.data(), sections[i].bytes.size());
  }
  testing::reseal(&out);
  return out;
}

std::vector<std::byte> format_info(std::uint32_t minor) {
  std::vector<std::byte> b(sizeof(asset::FormatInfo));
  std::memcpy(b.data(), &minor, 4);
  return b;
}

TEST(AssetCompat, TheFormatsRulesNewerMajorAndUnknownRequiredSectionsAreRefusedByName) {
  const std::vector<std::byte> bar = read_file(kCompat / "bar_2026-12-24.shk");
  ASSERT_FALSE(bar.empty());
  Asset asset;
  // The same sections rebuilt: the test's container writer is the baker's.
  ASSERT_TRUE(Asset::open(rebuilt(bar, 1, {}), &asset).ok());
  EXPECT_EQ(rebuilt(bar, 1, {}), bar);
  // A newer major version.
  Status s = Asset::open(rebuilt(bar, 2, {}), &asset);
  EXPECT_EQ(s.code(), ErrorCode::kUnsupportedVersion);
  EXPECT_NE(std::string(s.message()).find("asset format version 2.x; this runtime reads formats 1.0 to 1.0"),
            std::string::npos) << s.message();
  // A required section this runtime does not know, at the top and in a level.
  const std::vector<std::byte> one(16);
  s = Asset::open(rebuilt(bar, 1, {{asset::kRequiredSectionBit | 16u, one}, {asset::kFormatSection, format_info(3)}}),
                  &asset);
  EXPECT_EQ(s.code(), ErrorCode::kUnsupportedVersion);
  EXPECT_NE(std::string(s.message()).find("asset format 1.3: required section 0x80000010 is unknown"),
            std::string::npos) << s.message();
  s = Asset::open(rebuilt(bar, 1, {{asset::kRequiredSectionBit | asset::level_section(1, 23), one}}), &asset);
  EXPECT_NE(std::string(s.message()).find("required section 0x80002017 (level 1, kind 23) is unknown"),
            std::string::npos) << s.message();
  // An optional section it does not know, and a newer minor: read as before,
  // and played bit for bit.
  const std::vector<std::byte> later =
      rebuilt(bar, 1, {{asset::kFormatSection, format_info(7)}, {asset::level_section(0, 40), one}, {99u, one}});
  s = Asset::open(later, &asset);
  ASSERT_TRUE(s.ok()) << s.message();
  asset::Container c;
  ASSERT_TRUE(asset::Container::open(later, &c).ok());
  EXPECT_EQ(c.minor_version(), 7u);
  Asset original;
  ASSERT_TRUE(Asset::open(bar, &original).ok());
  EXPECT_EQ(play(asset), play(original));
}

}  // namespace
}  // namespace shellik

// The .shk container: round trip, determinism, and rejection of every kind of
// broken blob (truncation, bit flips, crafted offsets) without reading outside
// the span.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <thread>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include "shellik/asset_container.h"
#include "asset_patch.h"
#include "shellik/baker/asset_writer.h"

namespace shellik {
namespace {

std::vector<std::byte> sample_blob() {
  baker::AssetWriter w;
  const std::vector<float> floats = {1.0f, 2.5f, -3.0f, 4.0f, 5.0f};
  const std::vector<std::int32_t> ints = {7, 8, 9};
  const std::vector<std::byte> odd(9, std::byte{0x5A});
  EXPECT_TRUE(w.add_array<float>(20, floats).ok());
  EXPECT_TRUE(w.add_array<std::int32_t>(3, ints).ok());
  EXPECT_TRUE(w.add_section(11, 3, odd).ok());
  std::vector<std::byte> blob;
  EXPECT_TRUE(w.finish(&blob).ok());
  return blob;
}

void put_u32(std::vector<std::byte>* b, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) (*b)[at + static_cast<std::size_t>(i)] = static_cast<std::byte>((v >> (8 * i)) & 0xFFu);
}
using testing::reseal;

TEST(AssetContainer, RoundTripsSectionsInPlace) {
  const std::vector<std::byte> blob = sample_blob();
  EXPECT_EQ(blob.size() % asset::kAlignment, 0u);
  asset::Container c;
  ASSERT_TRUE(asset::Container::open(blob, &c).ok());
  EXPECT_EQ(c.version(), asset::kFormatVersion);
  EXPECT_EQ(c.section_count(), 3u);
  std::span<const float> floats;
  ASSERT_TRUE(c.array<float>(20, &floats).ok());
  ASSERT_EQ(floats.size(), 5u);
  EXPECT_EQ(floats[1], 2.5f);
  std::span<const std::int32_t> ints;
  ASSERT_TRUE(c.array<std::int32_t>(3, &ints).ok());
  EXPECT_EQ(ints[2], 9);
  EXPECT_EQ(c.find(11).element_count(), 3u);
  for (std::uint32_t i = 0; i < c.section_count(); ++i)
    EXPECT_EQ((c.section_at(i).bytes.data() - blob.data()) % static_cast<std::ptrdiff_t>(asset::kAlignment), 0);
  // Wrong element type, missing section: errors, not garbage.
  std::span<const double> doubles;
  EXPECT_EQ(c.array<double>(20, &doubles).code(), ErrorCode::kCorruptAsset);
  EXPECT_EQ(c.array<float>(99, &floats).code(), ErrorCode::kCorruptAsset);
}

TEST(AssetContainer, SameSectionsGiveTheSameBytesInAnyOrder) {
  baker::AssetWriter a, b;
  const std::vector<std::int32_t> x = {1, 2, 3}, y = {4};
  ASSERT_TRUE(a.add_array<std::int32_t>(1, x).ok());
  ASSERT_TRUE(a.add_array<std::int32_t>(2, y).ok());
  ASSERT_TRUE(b.add_array<std::int32_t>(2, y).ok());
  ASSERT_TRUE(b.add_array<std::int32_t>(1, x).ok());
  std::vector<std::byte> ba, bb;
  ASSERT_TRUE(a.finish(&ba).ok());
  ASSERT_TRUE(b.finish(&bb).ok());
  EXPECT_EQ(ba, bb);
  EXPECT_EQ(a.add_array<std::int32_t>(1, x).code(), ErrorCode::kInvalidArgument);  // duplicate type
}

TEST(AssetContainer, RejectsEveryTruncation) {
  const std::vector<std::byte> blob = sample_blob();
  for (std::size_t n = 0; n < blob.size(); ++n) {
    // A copy of exactly n bytes, so a sanitizer sees any read past the end.
    const std::vector<std::byte> cut(blob.begin(), blob.begin() + static_cast<std::ptrdiff_t>(n));
    asset::Container c;
    const Status s = asset::Container::open(cut, &c);
    ASSERT_FALSE(s.ok()) << "truncated to " << n << " bytes";
    EXPECT_EQ(s.code(), ErrorCode::kCorruptAsset) << s.message();
  }
}

TEST(AssetContainer, RandomByteFlipsAreRejectedOrHarmless) {
  const std::vector<std::byte> blob = sample_blob();
  std::mt19937 rng(17);
  std::uniform_int_distribution<std::size_t> where(0, blob.size() - 1);
  std::uniform_int_distribution<int> value(1, 255), how_many(1, 4);
  int accepted = 0;
  for (int trial = 0; trial < 5000; ++trial) {
    std::vector<std::byte> bad = blob;
    for (int k = how_many(rng); k > 0; --k) bad[where(rng)] ^= static_cast<std::byte>(value(rng));
    asset::Container c;
    if (!asset::Container::open(bad, &c).ok()) continue;
    ++accepted;  // only possible if the flips cancelled out
    for (std::uint32_t i = 0; i < c.section_count(); ++i) {
      const auto s = c.section_at(i);
      EXPECT_GE(s.bytes.data(), bad.data());
      EXPECT_LE(s.bytes.data() + s.bytes.size(), bad.data() + bad.size());
    }
  }
  EXPECT_LT(accepted, 5);
}

TEST(AssetContainer, RejectsCraftedOffsetsSizesAndVersions) {
  const std::vector<std::byte> blob = sample_blob();
  asset::Container c;
  auto expect = [&](std::vector<std::byte> b, ErrorCode code, const char* fragment) {
    reseal(&b);
    const Status s = asset::Container::open(b, &c);
    EXPECT_EQ(s.code(), code) << s.message();
    EXPECT_NE(std::string(s.message()).find(fragment), std::string::npos) << s.message();
  };
  const std::size_t entry0 = asset::kHeaderSize;  // first section's table entry
  std::vector<std::byte> b = blob;
  put_u32(&b, entry0 + 8, 8);  // misaligned offset
  expect(b, ErrorCode::kCorruptAsset, "aligned");
  b = blob;
  put_u32(&b, entry0 + 16, 0xFFFFFFF0u);  // size far past the end
  put_u32(&b, entry0 + 20, 0xFFFFFFFFu);
  expect(b, ErrorCode::kCorruptAsset, "leave the file");
  b = blob;
  // The second section moved onto the first one's offset.
  std::copy(blob.begin() + static_cast<std::ptrdiff_t>(entry0 + 8), blob.begin() + static_cast<std::ptrdiff_t>(entry0 + 16),
            b.begin() + static_cast<std::ptrdiff_t>(entry0 + asset::kSectionEntrySize + 8));
  expect(b, ErrorCode::kCorruptAsset, "overlap");
  b = blob;
  put_u32(&b, entry0 + asset::kSectionEntrySize, 3);  // duplicate type
  expect(b, ErrorCode::kCorruptAsset, "ascending");
  b = blob;
  put_u32(&b, entry0 + 4, 0);  // element size 0
  expect(b, ErrorCode::kCorruptAsset, "element size 0");
  b = blob;
  put_u32(&b, 4, asset::kFormatVersion + 1);
  expect(b, ErrorCode::kUnsupportedVersion, "version");
  b = blob;
  put_u32(&b, 20, 1u << 20);  // absurd section count
  expect(b, ErrorCode::kCorruptAsset, "sections");
  b = blob;
  b[0] = std::byte{'X'};
  expect(b, ErrorCode::kCorruptAsset, "not a shellik asset");
  b = blob;
  b[blob.size() - 1] ^= std::byte{1};  // payload change without resealing
  const Status s = asset::Container::open(b, &c);
  EXPECT_EQ(s.code(), ErrorCode::kCorruptAsset);
  EXPECT_NE(std::string(s.message()).find("checksum"), std::string::npos);
}

TEST(AssetContainer, WritesFilesAtomically) {
  const std::vector<std::byte> blob = sample_blob();
  const auto dir = std::filesystem::temp_directory_path() / "shellik_asset_test";
  std::filesystem::create_directories(dir);
  const auto path = (dir / "sample.shk").string();
  ASSERT_TRUE(baker::write_file_atomically(path, blob).ok());
  std::ifstream in(path, std::ios::binary);
  const std::vector<char> read((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_EQ(read.size(), blob.size());
  EXPECT_TRUE(std::equal(read.begin(), read.end(), reinterpret_cast<const char*>(blob.data())));
  const auto missing = (dir / "no_such_folder" / "x.shk").string();
  const Status s = baker::write_file_atomically(missing, blob);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(std::string(s.message()).find("no_such_folder"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(missing));
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(entry.path().string().find(".tmp-shellik"), std::string::npos) << entry.path();
  std::filesystem::remove_all(dir);
}

// Two writers of one output at once (issue 23: parallel build jobs baking the
// same asset) never mix: the file ends as one writer's bytes whole, each call
// that returned ok wrote its own temporary file, and none is left behind.
TEST(AssetContainer, ConcurrentWritesOfOneOutputNeverMix) {
  const auto dir = std::filesystem::temp_directory_path() / "shellik_asset_concurrent_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto path = (dir / "same.shk").string();
  // Two contents of different sizes, so that a mix shows in the size too.
  const std::vector<std::byte> a(300000, std::byte{0x11}), b(170000, std::byte{0x22});
  for (int round = 0; round < 20; ++round) {
    Status sa = Status::ok_status(), sb = Status::ok_status();
    std::thread ta([&] { sa = baker::write_file_atomically(path, a); });
    std::thread tb([&] { sb = baker::write_file_atomically(path, b); });
    ta.join();
    tb.join();
    ASSERT_TRUE(sa.ok()) << sa.message();
    ASSERT_TRUE(sb.ok()) << sb.message();
    std::ifstream in(path, std::ios::binary);
    const std::vector<char> read((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const bool is_a = read.size() == a.size() && std::all_of(read.begin(), read.end(), [](char c) { return c == 0x11; });
    const bool is_b = read.size() == b.size() && std::all_of(read.begin(), read.end(), [](char c) { return c == 0x22; });
    EXPECT_TRUE(is_a || is_b) << "round " << round << ": " << read.size() << " bytes, neither writer's";
    for (const auto& entry : std::filesystem::directory_iterator(dir))
      EXPECT_EQ(entry.path().filename().string(), "same.shk") << "left behind: " << entry.path();
  }
  std::filesystem::remove_all(dir);
}

// The 16-byte promise of shellik_c.h and asset.h is what the container
// checks: the same blob at an 8-byte boundary is refused, saying why, and
// at every 16-byte boundary it opens.
TEST(AssetContainer, BlobOffTheSixteenByteBoundaryIsRefused) {
  const std::vector<std::byte> blob = sample_blob();
  std::vector<std::byte> storage(blob.size() + 64);
  auto* base = reinterpret_cast<std::byte*>((reinterpret_cast<std::uintptr_t>(storage.data()) + 15) / 16 * 16);
  for (std::size_t shift : {0, 8, 4, 1, 16, 32}) {
    std::copy(blob.begin(), blob.end(), base + shift);
    asset::Container c;
    const Status s = asset::Container::open(std::span<const std::byte>(base + shift, blob.size()), &c);
    if (shift % 16 == 0) {
      EXPECT_TRUE(s.ok()) << "shift " << shift << ": " << s.message();
    } else {
      EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument) << "shift " << shift;
      EXPECT_NE(std::string(s.message()).find("16-byte boundary"), std::string::npos) << s.message();
    }
  }
}

// What a file holds: "a", "b", "c" (one writer's bytes, whole) or "mixed".
std::string whose(const std::string& path, const std::vector<std::vector<std::byte>>& contents) {
  std::ifstream in(path, std::ios::binary);
  const std::vector<char> read((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (std::size_t k = 0; k < contents.size(); ++k)
    if (read.size() == contents[k].size() &&
        std::equal(read.begin(), read.end(), contents[k].begin(),
                   [](char c, std::byte b) { return static_cast<std::byte>(c) == b; }))
      return std::string(1, static_cast<char>('a' + k));
  return "mixed (" + std::to_string(read.size()) + " bytes)";
}

std::vector<std::string> folder_entries(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// Issue 23's goal: 200 randomised runs of three processes (as parallel build
// jobs are) writing one output, each after its own random delay: every
// writer exits 0, the file is one writer's bytes whole, nothing else is left.
TEST(AssetContainer, ConcurrentProcessesWritingOneOutputLeaveOneWholeFile) {
  const auto dir = std::filesystem::temp_directory_path() / ("shellik_asset_processes_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto path = (dir / "same.shk").string();
  // Three sizes, so that a mix shows in the size as well as the bytes.
  const std::vector<std::vector<std::byte>> contents = {std::vector<std::byte>(300000, std::byte{0x11}),
                                                        std::vector<std::byte>(170000, std::byte{0x22}),
                                                        std::vector<std::byte>(230001, std::byte{0x33})};
  std::mt19937 random(23);
  std::uniform_int_distribution<int> delay_us(0, 3000);
  int winners[3] = {0, 0, 0};
  for (int run = 0; run < 200; ++run) {
    pid_t children[3];
    for (int k = 0; k < 3; ++k) {
      const int delay = delay_us(random);
      children[k] = ::fork();
      ASSERT_GE(children[k], 0) << "fork failed";
      if (children[k] == 0) {
        ::usleep(static_cast<useconds_t>(delay));
        ::_exit(baker::write_file_atomically(path, contents[static_cast<std::size_t>(k)]).ok() ? 0 : 1);
      }
    }
    for (int k = 0; k < 3; ++k) {
      int status = 0;
      ASSERT_EQ(::waitpid(children[k], &status, 0), children[k]);
      ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "run " << run << ": writer " << k << " failed";
    }
    const std::string holder = whose(path, contents);
    ASSERT_EQ(holder.size(), 1u) << "run " << run << ": the file is " << holder;
    ++winners[holder[0] - 'a'];
    ASSERT_EQ(folder_entries(dir), std::vector<std::string>{"same.shk"}) << "run " << run << ": a file left behind";
  }
  // The delays are random enough that more than one writer wins sometimes:
  // the test does exercise the race.
  EXPECT_GT((winners[0] > 0) + (winners[1] > 0) + (winners[2] > 0), 1);
  std::filesystem::remove_all(dir);
}

// A writer killed at any moment (SIGKILL: no handler runs) leaves the old
// output as it was, or the new one whole, and no temporary file behind.
TEST(AssetContainer, KilledWriterLeavesNoTemporaryFile) {
  const auto dir = std::filesystem::temp_directory_path() / ("shellik_asset_killed_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto path = (dir / "out.shk").string();
  const std::vector<std::vector<std::byte>> contents = {std::vector<std::byte>(1000, std::byte{0x44}),
                                                        std::vector<std::byte>(std::size_t{48} << 20, std::byte{0x55})};
  ASSERT_TRUE(baker::write_file_atomically(path, contents[0]).ok());
  std::mt19937 random(7);
  std::uniform_int_distribution<int> delay_us(0, 40000);
  for (int run = 0; run < 12; ++run) {
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) ::_exit(baker::write_file_atomically(path, contents[1]).ok() ? 0 : 1);
    ::usleep(static_cast<useconds_t>(delay_us(random)));
    ::kill(child, SIGKILL);
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    const std::string holder = whose(path, contents);
    ASSERT_EQ(holder.size(), 1u) << "run " << run << ": the file is " << holder;
    ASSERT_EQ(folder_entries(dir), std::vector<std::string>{"out.shk"}) << "run " << run << ": a file left behind";
    if (holder == "b") {  // back to the old one
      ASSERT_TRUE(baker::write_file_atomically(path, contents[0]).ok());
    }
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace shellik

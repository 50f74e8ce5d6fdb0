// Files for the importer tests: a scratch folder per test, raw bytes in and
// out, a skip when shared data is absent, and a Status as text.
#pragma once

#include <gtest/gtest.h>

#include <cstddef>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "shellik/asset.h"
#include "shellik/status.h"

// Skips the test, saying what is missing and where it was looked for, when
// `path` (a std::filesystem::path) does not exist.
#define SHELLIK_SKIP_WITHOUT(path)                                                      \
  if (!::shellik::testing::note_test_data(path)) {                                      \
    GTEST_SKIP() << "shared test data not found: " << (path).string()                   \
                 << " (see ../shared/data/MANIFEST.md; the test data folder is "         \
                 << ::shellik::testing::test_data_dir().string() << ")";                \
  }

namespace shellik::testing {

// The folder of real third-party test data (never committed): the
// environment's SHELLIK_TEST_DATA_DIR when set (a run without it:
// SHELLIK_TEST_DATA_DIR=/nonexistent ctest ...), else the CMake cache
// variable of the same name (default ../shared/data).
std::filesystem::path test_data_dir();
// Whether `path` (under test_data_dir()) exists. Says so in the test's
// output, "shellik-test-data: used|missing PATH", which the test command's
// closing line counts (tools/count-real-data-tests.sh).
bool note_test_data(const std::filesystem::path& path);

// "CODE: message".
std::string describe(const Status& s);

std::vector<unsigned char> read_bytes(const std::filesystem::path& path);

// An asset the build baked into its content folder (SHELLIK_CONTENT_DIR,
// content/): the file's bytes and the Asset that views them (so it stays
// where it is opened).
struct BuiltAsset {
  std::vector<unsigned char> bytes;
  Asset asset;
};
// Opens content/`name`. False, saying why in *why, when the build made no
// content (a build without the baker), the file is not there, or it does
// not open.
bool open_built_asset(const std::string& name, BuiltAsset* out, std::string* why);
void write_bytes(const std::filesystem::path& path, const void* data, std::size_t size);

// A fixture with a fresh folder under the system's temporary folder (named
// `prefix` and two random numbers), removed after each test.
class ScratchDirTest : public ::testing::Test {
 protected:
  explicit ScratchDirTest(std::string prefix) : prefix_(std::move(prefix)) {}
  void SetUp() override;
  void TearDown() override;
  std::filesystem::path path(const std::string& name) const { return dir_ / name; }

  std::filesystem::path dir_;

 private:
  std::string prefix_;
};

}  // namespace shellik::testing

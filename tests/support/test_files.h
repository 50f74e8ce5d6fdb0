// Files for the importer tests: a scratch folder per test, raw bytes in and
// out, a skip when shared data is absent, and a Status as text.
#pragma once

#include <gtest/gtest.h>

#include <cstddef>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "shellik/status.h"

// Skips the test, saying what is missing and where it was looked for, when
// `path` (a std::filesystem::path) does not exist.
#define SHELLIK_SKIP_WITHOUT(path)                                                           \
  if (!std::filesystem::exists(path)) {                                                      \
    GTEST_SKIP() << "shared test data not found: " << (path).string()                        \
                 << " (see ../shared/data/MANIFEST.md; SHELLIK_SHARED_DATA_DIR points at "   \
                 << SHELLIK_SHARED_DATA_DIR << ")";                                          \
  }

namespace shellik::testing {

// "CODE: message".
std::string describe(const Status& s);

std::vector<unsigned char> read_bytes(const std::filesystem::path& path);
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

#include "test_files.h"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <random>
#include <span>

namespace shellik::testing {

std::filesystem::path test_data_dir() {
  const char* env = std::getenv("SHELLIK_TEST_DATA_DIR");
  return std::filesystem::path(env != nullptr && *env != '\0' ? env : SHELLIK_TEST_DATA_DIR);
}

bool note_test_data(const std::filesystem::path& path) {
  const bool found = std::filesystem::exists(path);
  std::printf("shellik-test-data: %s %s\n", found ? "used" : "missing", path.string().c_str());
  std::fflush(stdout);
  return found;
}

std::string describe(const Status& s) { return std::string(to_string(s.code())) + ": " + s.message(); }

std::vector<unsigned char> read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<unsigned char>(std::istreambuf_iterator<char>(in), {});
}

void write_bytes(const std::filesystem::path& path, const void* data, std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
}

void ScratchDirTest::SetUp() {
  std::random_device rd;
  dir_ = std::filesystem::temp_directory_path() / (prefix_ + std::to_string(rd()) + "_" + std::to_string(rd()));
  std::filesystem::create_directories(dir_);
}

void ScratchDirTest::TearDown() {
  std::error_code ec;
  std::filesystem::remove_all(dir_, ec);
}

bool open_built_asset(const std::string& name, BuiltAsset* out, std::string* why) {
#ifdef SHELLIK_CONTENT_DIR
  const std::filesystem::path path = std::filesystem::path(SHELLIK_CONTENT_DIR) / name;
  if (!std::filesystem::exists(path)) {
    *why = path.string() + " not built";
    return false;
  }
  out->bytes = read_bytes(path);
  if (const Status s = Asset::open(std::as_bytes(std::span(out->bytes)), &out->asset); !s.ok()) {
    *why = path.string() + ": " + describe(s);
    return false;
  }
  return true;
#else
  *why = "this build makes no content (no baker)";
  (void)name, (void)out;
  return false;
#endif
}

}  // namespace shellik::testing

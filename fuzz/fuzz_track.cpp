// The demo's track JSON (demo/track.cpp), parsed against the build's creature
// and, when it parses, evaluated at a few times.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string_view>
#include <vector>

#include "shellik/asset.h"
#include "track.h"

namespace {

const shellik::Asset& creature() {
  static std::vector<std::uint64_t> storage;
  static shellik::Asset asset;
  static bool loaded = false;
  if (!loaded) {
    std::ifstream in(SHELLIK_FUZZ_TRACK_ASSET, std::ios::binary);
    const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    storage.resize((bytes.size() + 7) / 8);
    if (!bytes.empty()) std::memcpy(storage.data(), bytes.data(), bytes.size());
    const std::span<const std::byte> blob(reinterpret_cast<const std::byte*>(storage.data()), bytes.size());
    if (!shellik::Asset::open(blob, &asset).ok()) {
      std::fprintf(stderr, "fuzz_track: cannot open %s\n", SHELLIK_FUZZ_TRACK_ASSET);
      std::abort();
    }
    loaded = true;
  }
  return asset;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const shellik::Asset& asset = creature();
  shellik::demo::Track track;
  const std::string error =
      shellik::demo::Track::parse(std::string_view(reinterpret_cast<const char*>(data), size), asset, &track);
  if (!error.empty()) return 0;
  std::vector<shellik::HandleTarget> targets;
  // Non-finite targets from extreme keys are not a crash: set_targets refuses them.
  for (double t : {-1.0, 0.0, 0.37, track.duration(), 1e9}) track.evaluate(t, &targets);
  return 0;
}

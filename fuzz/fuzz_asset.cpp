// The asset loader: Asset::open on arbitrary bytes; when valid, instances,
// solves and the CPU upsampler (fuzz_support.cpp).
#include <cstddef>
#include <cstdint>

#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  shellik::fuzz::exercise_asset(data, size);
  return 0;
}

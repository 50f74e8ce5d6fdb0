// The asset loader behind its checksum: a custom mutator that, after
// libFuzzer's own mutation, writes the true size into the header and
// recomputes the CRC (runtime/src/asset/asset_container.cpp: u64 size at byte 8,
// CRC-32 at byte 16 over bytes 20..end), so that mutations reach the
// section table and the per-section checks instead of stopping at the
// checksum. The target is fuzz_asset's.
#include <cstddef>
#include <cstdint>
#include <span>

#include "fuzz_support.h"
#include "shellik/asset_container.h"

extern "C" std::size_t LLVMFuzzerMutate(std::uint8_t* data, std::size_t size, std::size_t max_size);

namespace {

void repair(std::uint8_t* data, std::size_t size) {
  if (size < shellik::asset::kHeaderSize) return;
  const auto total = static_cast<std::uint64_t>(size);
  for (int i = 0; i < 8; ++i) data[8 + i] = static_cast<std::uint8_t>(total >> (8 * i));
  const std::uint32_t crc =
      shellik::asset::crc32(std::span<const std::byte>(reinterpret_cast<const std::byte*>(data) + 20, size - 20));
  for (int i = 0; i < 4; ++i) data[16 + i] = static_cast<std::uint8_t>(crc >> (8 * i));
}

}  // namespace

extern "C" std::size_t LLVMFuzzerCustomMutator(std::uint8_t* data, std::size_t size, std::size_t max_size,
                                               unsigned int /*seed*/) {
  const std::size_t n = LLVMFuzzerMutate(data, size, max_size);
  repair(data, n);
  return n;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  shellik::fuzz::exercise_asset(data, size);
  return 0;
}

// Changes bytes inside a baked asset and repairs its CRC, so that what a test
// reaches is the per-section check of Asset::open, not the checksum.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

#include <gtest/gtest.h>

#include "shellik/asset_container.h"

namespace shellik::testing {

// The container's CRC-32 covers everything after its 20-byte header; it sits
// at byte 16.
inline void reseal(std::vector<std::byte>* bytes) {
  const std::uint32_t crc = asset::crc32(std::span(*bytes).subspan(20));
  std::memcpy(bytes->data() + 16, &crc, 4);
}

// A copy of `bytes` with `value` written at `byte_offset` into section `type`, resealed.
template <class T>
std::vector<std::byte> patched_section(const std::vector<std::byte>& bytes, std::uint32_t type,
                                       std::size_t byte_offset, T value) {
  std::vector<std::byte> copy = bytes;
  asset::Container c;
  EXPECT_TRUE(asset::Container::open(copy, &c).ok());
  const asset::SectionInfo s = c.find(type);
  EXPECT_LE(byte_offset + sizeof(T), s.bytes.size()) << "section " << type;
  std::memcpy(copy.data() + (s.bytes.data() - copy.data()) + byte_offset, &value, sizeof(T));
  reseal(&copy);
  return copy;
}

}  // namespace shellik::testing

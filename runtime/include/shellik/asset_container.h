// The container of a .shk asset (DESIGN.md §7): a validated binary blob that
// the runtime reads in place, with no parse step and no copy.
//
//   offset 0   Header (32 bytes, little-endian)
//                magic "SHLK", format version, total size, CRC-32 of every
//                byte after the CRC field, section count, reserved (0)
//   offset 32  section table: one 24-byte SectionEntry per section
//   then       the sections, each starting on a 16-byte boundary, zero padded
//
// A section is an array of fixed-size elements with a type id. What the
// sections mean (levels, feature tables, binding...) is the asset schema's
// business; this layer guarantees that every section it hands out lies inside
// the blob, is aligned, does not overlap another and holds whole elements.
// Opening never reads outside the span, whatever the bytes are.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "shellik/export.h"
#include "shellik/status.h"

namespace shellik::asset {

inline constexpr std::uint32_t kMagic = 0x4B4C4853u;  // "SHLK" read as little-endian
// The format's major version (asset_schema.h, "Compatibility"): never
// renumbered; readers accept <= theirs.
inline constexpr std::uint32_t kFormatVersion = 1;
inline constexpr std::size_t kHeaderSize = 32;
inline constexpr std::size_t kSectionEntrySize = 24;
inline constexpr std::size_t kAlignment = 16;
inline constexpr std::uint32_t kMaxSections = 4096;

// CRC-32 (IEEE 802.3, reflected, as zlib's crc32).
SHELLIK_API std::uint32_t crc32(std::span<const std::byte> bytes, std::uint32_t seed = 0);

struct SectionInfo {
  std::uint32_t type = 0;
  std::uint32_t element_size = 0;
  std::span<const std::byte> bytes;
  std::size_t element_count() const { return element_size ? bytes.size() / element_size : 0; }
};

class SHELLIK_API Container {
 public:
  // Validates the whole container. On failure `out` is left empty. Refused
  // with kUnsupportedVersion, naming both versions or the section: a newer
  // major version, or a required section (asset_schema.h,
  // kRequiredSectionBit) this runtime does not know.
  static Status open(std::span<const std::byte> blob, Container* out);

  std::uint32_t version() const { return version_; }  // the major version
  std::uint32_t minor_version() const { return minor_; }  // the kFormatSection's, 0 without one
  std::uint32_t section_count() const { return section_count_; }
  SectionInfo section_at(std::uint32_t index) const;
  // The section of a type, or an empty SectionInfo if there is none.
  SectionInfo find(std::uint32_t type) const;

  // A section viewed as an array of T (checked: element size, alignment).
  template <class T>
  Status array(std::uint32_t type, std::span<const T>* out) const {
    const SectionInfo s = find(type);
    if (s.bytes.data() == nullptr && s.element_size == 0)
      return Status::error(ErrorCode::kCorruptAsset, "asset has no section of type %u", type);
    if (s.element_size != sizeof(T))
      return Status::error(ErrorCode::kCorruptAsset,
                           "section of type %u holds %u-byte elements, expected %zu", type,
                           s.element_size, sizeof(T));
    if (reinterpret_cast<std::uintptr_t>(s.bytes.data()) % alignof(T) != 0)
      return Status::error(ErrorCode::kInvalidArgument,
                           "section of type %u is not %zu-byte aligned in memory: the blob must start "
                           "on a 16-byte boundary", type, alignof(T));
    *out = {reinterpret_cast<const T*>(s.bytes.data()), s.element_count()};
    return Status::ok_status();
  }

 private:
  std::span<const std::byte> blob_;
  std::uint32_t version_ = 0, minor_ = 0, section_count_ = 0;
};

}  // namespace shellik::asset

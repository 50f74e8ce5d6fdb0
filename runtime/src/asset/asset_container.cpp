#include "shellik/asset_container.h"

#include <cstdio>

#include "shellik/asset_schema.h"

#include <cstdint>

#include <array>

namespace shellik::asset {
namespace {

std::uint32_t read_u32(std::span<const std::byte> b, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<std::uint32_t>(b[at + static_cast<std::size_t>(i)]);
  return v;
}

std::uint64_t read_u64(std::span<const std::byte> b, std::size_t at) {
  return static_cast<std::uint64_t>(read_u32(b, at)) | (static_cast<std::uint64_t>(read_u32(b, at + 4)) << 32);
}

struct Entry {
  std::uint32_t type, element_size;
  std::uint64_t offset, size;
};

Entry read_entry(std::span<const std::byte> b, std::uint32_t index) {
  const std::size_t at = kHeaderSize + static_cast<std::size_t>(index) * kSectionEntrySize;
  return {read_u32(b, at), read_u32(b, at + 4), read_u64(b, at + 8), read_u64(b, at + 16)};
}

constexpr std::array<std::uint32_t, 256> make_crc_table() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    table[i] = c;
  }
  return table;
}
constexpr std::array<std::uint32_t, 256> kCrcTable = make_crc_table();

}  // namespace

std::uint32_t crc32(std::span<const std::byte> bytes, std::uint32_t seed) {
  std::uint32_t c = ~seed;
  for (std::byte b : bytes) c = kCrcTable[(c ^ static_cast<std::uint32_t>(b)) & 0xFFu] ^ (c >> 8);
  return ~c;
}

Status Container::open(std::span<const std::byte> blob, Container* out) {
  if (out == nullptr) return Status::error(ErrorCode::kInvalidArgument, "asset: output is null");
  *out = Container();
  // The sections are read in place as arrays of float, Float4 and 64-byte
  // records, at 16-byte offsets: the promise (shellik_c.h, asset.h) is a
  // blob on a 16-byte boundary, and this is where it is checked, once, for
  // every section, rather than per array at its type's own alignment (which
  // let a blob at an 8-byte boundary through).
  if (reinterpret_cast<std::uintptr_t>(blob.data()) % kAlignment != 0)
    return Status::error(ErrorCode::kInvalidArgument,
                         "asset bytes at %p are not aligned: they must start on a %zu-byte boundary (read or copy "
                         "them into memory from malloc or operator new)", static_cast<const void*>(blob.data()), kAlignment);
  if (blob.size() < kHeaderSize)
    return Status::error(ErrorCode::kCorruptAsset, "asset is %zu bytes, smaller than its %zu-byte header",
                         blob.size(), kHeaderSize);
  if (read_u32(blob, 0) != kMagic)
    return Status::error(ErrorCode::kCorruptAsset, "not a shellik asset: magic is 0x%08x, expected 0x%08x",
                         read_u32(blob, 0), kMagic);
  const std::uint32_t version = read_u32(blob, 4);
  if (version == 0 || version > kFormatVersion)
    return Status::error(ErrorCode::kUnsupportedVersion,
                         "asset format version %u.x; this runtime reads formats 1.0 to %u.%u (a newer major version "
                         "changes what sections mean: rebake the asset, or update shellik)", version, kFormatVersion,
                         kFormatMinorVersion);
  const std::uint64_t total = read_u64(blob, 8);
  if (total != blob.size())
    return Status::error(ErrorCode::kCorruptAsset,
                         "asset header says %llu bytes but %zu were given (truncated or padded)",
                         static_cast<unsigned long long>(total), blob.size());
  const std::uint32_t stored_crc = read_u32(blob, 16);
  const std::uint32_t count = read_u32(blob, 20);
  if (read_u64(blob, 24) != 0) return Status::error(ErrorCode::kCorruptAsset, "asset header: reserved field is not 0");
  if (count > kMaxSections)
    return Status::error(ErrorCode::kCorruptAsset, "asset declares %u sections (at most %u)", count, kMaxSections);
  const std::size_t table_end = kHeaderSize + static_cast<std::size_t>(count) * kSectionEntrySize;
  if (table_end > blob.size())
    return Status::error(ErrorCode::kCorruptAsset, "asset section table (%u entries) runs past the end", count);
  const std::uint32_t actual_crc = crc32(blob.subspan(20));
  if (actual_crc != stored_crc)
    return Status::error(ErrorCode::kCorruptAsset, "asset checksum mismatch: stored 0x%08x, computed 0x%08x",
                         stored_crc, actual_crc);
  std::uint64_t previous_end = table_end;
  for (std::uint32_t i = 0; i < count; ++i) {
    const Entry e = read_entry(blob, i);
    if (e.element_size == 0)
      return Status::error(ErrorCode::kCorruptAsset, "asset section %u (type %u): element size 0", i, e.type);
    if (e.offset % kAlignment != 0)
      return Status::error(ErrorCode::kCorruptAsset, "asset section %u (type %u): offset %llu is not %zu-byte aligned",
                           i, e.type, static_cast<unsigned long long>(e.offset), kAlignment);
    if (e.offset < previous_end || e.offset > total || e.size > total - e.offset)
      return Status::error(ErrorCode::kCorruptAsset,
                           "asset section %u (type %u): bytes [%llu, +%llu) overlap another part or leave the file",
                           i, e.type, static_cast<unsigned long long>(e.offset), static_cast<unsigned long long>(e.size));
    if (e.size % e.element_size != 0)
      return Status::error(ErrorCode::kCorruptAsset, "asset section %u (type %u): %llu bytes is not a whole number of %u-byte elements",
                           i, e.type, static_cast<unsigned long long>(e.size), e.element_size);
    if (i > 0 && read_entry(blob, i - 1).type >= e.type)
      return Status::error(ErrorCode::kCorruptAsset, "asset section %u: types must be unique and ascending (type %u)", i, e.type);
    previous_end = e.offset + e.size;
  }
  // The minor version (kFormatSection), then every required section known.
  std::uint32_t minor = 0;
  for (std::uint32_t i = 0; i < count; ++i) {
    const Entry e = read_entry(blob, i);
    if (e.type == kFormatSection) {
      if (e.element_size != sizeof(FormatInfo) || e.size != sizeof(FormatInfo))
        return Status::error(ErrorCode::kCorruptAsset, "asset format section: %llu bytes of %u-byte elements, "
                             "expected one of %zu", static_cast<unsigned long long>(e.size), e.element_size,
                             sizeof(FormatInfo));
      minor = read_u32(blob, static_cast<std::size_t>(e.offset));
    }
  }
  for (std::uint32_t i = 0; i < count; ++i) {
    const Entry e = read_entry(blob, i);
    if ((e.type & kRequiredSectionBit) == 0 || is_known_required_section(e.type)) continue;
    const std::uint32_t id = e.type & ~kRequiredSectionBit;
    char where[48] = "";
    if (id >= 0x1000u) std::snprintf(where, sizeof where, " (level %u, kind %u)", id / 0x1000u - 1u, id % 0x1000u);
    return Status::error(ErrorCode::kUnsupportedVersion,
                         "asset format %u.%u: required section 0x%08x%s is unknown to this runtime, which reads "
                         "formats 1.0 to %u.%u: update shellik to play this asset", version, minor, e.type, where,
                         kFormatVersion, kFormatMinorVersion);
  }
  out->blob_ = blob;
  out->version_ = version;
  out->minor_ = minor;
  out->section_count_ = count;
  return Status::ok_status();
}

SectionInfo Container::section_at(std::uint32_t index) const {
  if (index >= section_count_) return {};
  const Entry e = read_entry(blob_, index);
  return {e.type, e.element_size, blob_.subspan(static_cast<std::size_t>(e.offset), static_cast<std::size_t>(e.size))};
}

SectionInfo Container::find(std::uint32_t type) const {
  std::uint32_t lo = 0, hi = section_count_;
  while (lo < hi) {  // types are ascending (checked in open)
    const std::uint32_t mid = lo + (hi - lo) / 2;
    const std::uint32_t t = read_entry(blob_, mid).type;
    if (t == type) return section_at(mid);
    if (t < type) lo = mid + 1; else hi = mid;
  }
  return {};
}

}  // namespace shellik::asset

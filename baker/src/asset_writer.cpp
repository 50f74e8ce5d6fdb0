#include "shellik/baker/asset_writer.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <system_error>

namespace shellik::baker {
namespace {

void put_u32(std::vector<std::byte>* b, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) (*b)[at + static_cast<std::size_t>(i)] = static_cast<std::byte>((v >> (8 * i)) & 0xFFu);
}
void put_u64(std::vector<std::byte>* b, std::size_t at, std::uint64_t v) {
  put_u32(b, at, static_cast<std::uint32_t>(v));
  put_u32(b, at + 4, static_cast<std::uint32_t>(v >> 32));
}
std::size_t align_up(std::size_t v) { return (v + asset::kAlignment - 1) / asset::kAlignment * asset::kAlignment; }

}  // namespace

Status AssetWriter::add_section(std::uint32_t type, std::uint32_t element_size, std::span<const std::byte> data) {
  if (element_size == 0 || data.size() % element_size != 0)
    return Status::error(ErrorCode::kInvalidArgument, "asset section type %u: %zu bytes are not whole %u-byte elements",
                         type, data.size(), element_size);
  for (const Section& s : sections_)
    if (s.type == type) return Status::error(ErrorCode::kInvalidArgument, "asset section type %u added twice", type);
  if (sections_.size() >= asset::kMaxSections)
    return Status::error(ErrorCode::kInvalidArgument, "an asset holds at most %u sections", asset::kMaxSections);
  sections_.push_back({type, element_size, std::vector<std::byte>(data.begin(), data.end())});
  return Status::ok_status();
}

Status AssetWriter::finish(std::vector<std::byte>* out) const {
  std::vector<const Section*> order;
  for (const Section& s : sections_) order.push_back(&s);
  std::sort(order.begin(), order.end(), [](const Section* a, const Section* b) { return a->type < b->type; });
  const std::size_t table_end = asset::kHeaderSize + order.size() * asset::kSectionEntrySize;
  std::size_t size = align_up(table_end);
  std::vector<std::size_t> offsets;
  for (const Section* s : order) {
    offsets.push_back(size);
    size = align_up(size + s->data.size());
  }
  std::vector<std::byte> blob(size, std::byte{0});
  put_u32(&blob, 0, asset::kMagic);
  put_u32(&blob, 4, asset::kFormatVersion);
  put_u64(&blob, 8, size);
  put_u32(&blob, 20, static_cast<std::uint32_t>(order.size()));
  for (std::size_t i = 0; i < order.size(); ++i) {
    const std::size_t at = asset::kHeaderSize + i * asset::kSectionEntrySize;
    put_u32(&blob, at, order[i]->type);
    put_u32(&blob, at + 4, order[i]->element_size);
    put_u64(&blob, at + 8, offsets[i]);
    put_u64(&blob, at + 16, order[i]->data.size());
    std::copy(order[i]->data.begin(), order[i]->data.end(), blob.begin() + static_cast<std::ptrdiff_t>(offsets[i]));
  }
  put_u32(&blob, 16, asset::crc32(std::span<const std::byte>(blob).subspan(20)));
  *out = std::move(blob);
  return Status::ok_status();
}

Status write_file_atomically(const std::string& path, std::span<const std::byte> bytes) {
  const std::filesystem::path target(path);
  std::filesystem::path temp = target;
  temp += ".tmp-shellik";
  std::FILE* f = std::fopen(temp.string().c_str(), "wb");
  if (f == nullptr) return Status::error(ErrorCode::kInvalidArgument, "%s: cannot create a temporary file beside it", path.c_str());
  const bool written = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  const bool closed = std::fclose(f) == 0;
  std::error_code ec;
  if (!written || !closed) {
    std::filesystem::remove(temp, ec);
    return Status::error(ErrorCode::kInvalidArgument, "%s: writing %zu bytes failed (disk full?)", path.c_str(), bytes.size());
  }
  std::filesystem::rename(temp, target, ec);
  if (ec) {
    const std::string why = ec.message();
    std::filesystem::remove(temp, ec);
    return Status::error(ErrorCode::kInvalidArgument, "%s: cannot replace the file: %s", path.c_str(), why.c_str());
  }
  return Status::ok_status();
}

}  // namespace shellik::baker

#include "keyframe_headers.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstring>

namespace shellik::baker::detail {
namespace {

bool read_i32(std::span<const unsigned char> b, std::size_t at, std::int32_t* v) {
  if (at > b.size() || b.size() - at < 4) return false;
  std::uint32_t u = 0;
  for (int i = 0; i < 4; ++i) u |= static_cast<std::uint32_t>(b[at + static_cast<std::size_t>(i)]) << (8 * i);
  std::memcpy(v, &u, 4);
  return true;
}

// MD2 (id Software's Quake II): "IDP2", version 8, then 16 int32 fields;
// frames at ofs_frames, frame_size bytes each: scale[3], translate[3],
// name[16], then the vertices.
KeyframeTable read_md2(std::span<const unsigned char> b) {
  KeyframeTable table;
  std::int32_t frame_size = 0, frame_count = 0, frames_at = 0;
  if (b.size() < 68 || std::memcmp(b.data(), "IDP2", 4) != 0 || !read_i32(b, 16, &frame_size) ||
      !read_i32(b, 40, &frame_count) || !read_i32(b, 56, &frames_at))
    return table;
  if (frame_size < 40 || frame_count <= 0 || frames_at < 0) return table;
  const auto size = static_cast<std::size_t>(frame_size), at = static_cast<std::size_t>(frames_at);
  const auto count = static_cast<std::size_t>(frame_count);
  if (at > b.size() || (b.size() - at) / size < count) return table;
  table.frame_count = count;
  for (std::size_t f = 0; f < count; ++f) {
    const unsigned char* name = b.data() + at + f * size + 24;
    std::size_t length = 0;
    while (length < 16 && name[length] != 0) ++length;
    table.names.emplace_back(reinterpret_cast<const char*>(name), length);
  }
  return table;
}

// MD3 (Quake III): "IDP3", version, name[64], flags, then num_frames at 76.
// MDC (Return to Castle Wolfenstein): "IDPC", version, name[64], flags,
// num_frames at 76 as well. MDL (Quake): "IDPO", num_frames at 68; its frames
// may be groups, which Assimp reads as one, so the count is an upper bound
// that Assimp's own refusal of a frame past the end then corrects.
KeyframeTable read_counted(std::span<const unsigned char> b, const char* magic, std::size_t count_at) {
  KeyframeTable table;
  std::int32_t count = 0;
  if (b.size() < count_at + 4 || std::memcmp(b.data(), magic, 4) != 0 || !read_i32(b, count_at, &count) || count <= 0)
    return table;
  table.frame_count = static_cast<std::size_t>(count);
  return table;
}

}  // namespace

KeyframeFormat keyframe_format(const std::string& extension) {
  std::string e = extension;
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (!e.empty() && e[0] == '.') e.erase(0, 1);
  if (e == "md2") return KeyframeFormat::kMd2;
  if (e == "md3") return KeyframeFormat::kMd3;
  if (e == "mdl") return KeyframeFormat::kMdl;
  if (e == "mdc") return KeyframeFormat::kMdc;
  return KeyframeFormat::kNone;
}

KeyframeTable read_keyframe_table(KeyframeFormat format, std::span<const unsigned char> bytes) {
  switch (format) {
    case KeyframeFormat::kMd2: return read_md2(bytes);
    case KeyframeFormat::kMd3: return read_counted(bytes, "IDP3", 76);
    case KeyframeFormat::kMdc: return read_counted(bytes, "IDPC", 76);
    case KeyframeFormat::kMdl: return read_counted(bytes, "IDPO", 68);
    case KeyframeFormat::kNone: break;
  }
  return {};
}

std::string animation_of_frame(const std::string& frame_name) {
  std::size_t end = frame_name.size();
  while (end > 0 && std::isdigit(static_cast<unsigned char>(frame_name[end - 1]))) --end;
  return frame_name.substr(0, end);
}

}  // namespace shellik::baker::detail

// What Assimp does not say about the Quake keyframe formats: how many frames
// a file holds and (MD2) their names. Assimp imports one keyframe per read
// (AI_CONFIG_IMPORT_GLOBAL_KEYFRAME), so the baker reads the headers itself.
// Bounds-checked on untrusted bytes: a header that does not fit gives no
// frames, never a read past the end.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace shellik::baker::detail {

enum class KeyframeFormat { kNone, kMd2, kMd3, kMdl, kMdc };

// The keyframe format of a file with this extension ("md2", any case).
KeyframeFormat keyframe_format(const std::string& extension);

struct KeyframeTable {
  std::size_t frame_count = 0;      // 0: the header is unreadable (Assimp still reads frame 0)
  std::vector<std::string> names;   // MD2: one per frame ("run3"); others empty
};

KeyframeTable read_keyframe_table(KeyframeFormat format, std::span<const unsigned char> bytes);

// "run3" → "run": an MD2 frame name without its trailing frame number.
std::string animation_of_frame(const std::string& frame_name);

}  // namespace shellik::baker::detail

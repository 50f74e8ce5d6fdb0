// --check: what the sample must have done, verified every frame.
//   buffers: what GL holds in a character's vertex buffers (read back with
//            glGetBufferSubData) is bit for bit what Instance::upsample
//            writes into plain vectors: the same code ran on the mapped
//            memory, nothing was lost between the mapping and the GPU;
//   images:  a written PNG, decoded again, is not blank (its pixels vary and
//            many are not the background), and the frames change over time.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <OGRE/Ogre.h>

#include "character.h"

namespace shellik_ogre {

// Compares `character`'s OGRE buffers with `positions`/`normals`, its
// Instance::upsample output of this frame. Returns "" or the first difference.
std::string check_buffers(const Character& character, std::span<const shellik::Float3> positions,
                          std::span<const shellik::Float3> normals);

struct ImageSummary {
  double non_background = 0;  // share of pixels away from the background colour
  double luminance_stddev = 0;
  std::uint64_t hash = 0;     // of the pixels, to see frames change
};
// Loads the PNG at `path` back through OGRE's codec and summarises it.
// Returns "" or why it is unreadable or blank.
std::string check_image(const std::string& path, const Ogre::ColourValue& background, ImageSummary* out);

}  // namespace shellik_ogre

#include "frame_check.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <memory>

namespace shellik_ogre {
namespace {

std::string first_difference(const char* what, std::span<const shellik::Float3> got,
                             std::span<const shellik::Float3> want) {
  for (std::size_t v = 0; v < want.size(); ++v) {
    if (std::memcmp(&got[v], &want[v], sizeof(shellik::Float3)) == 0) continue;
    char text[256];
    std::snprintf(text, sizeof text, "%s of render vertex %zu: the OGRE buffer holds (%.9g, %.9g, %.9g), "
                  "Instance::upsample gives (%.9g, %.9g, %.9g)", what, v, got[v].x, got[v].y, got[v].z,
                  want[v].x, want[v].y, want[v].z);
    return text;
  }
  return "";
}

}  // namespace

std::string check_buffers(const Character& character, std::span<const shellik::Float3> positions,
                          std::span<const shellik::Float3> normals) {
  std::vector<shellik::Float3> gpu_positions(positions.size()), gpu_normals(normals.size());
  character.mesh().read_back(gpu_positions, gpu_normals);
  if (std::string e = first_difference("position", gpu_positions, positions); !e.empty())
    return character.name() + ": " + e;
  if (std::string e = first_difference("normal", gpu_normals, normals); !e.empty())
    return character.name() + ": " + e;
  return "";
}

std::string check_image(const std::string& path, const Ogre::ColourValue& background, ImageSummary* out) {
  std::ifstream file(path, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  if (bytes.empty()) return path + ": was not written";
  Ogre::Image image;
  try {
    Ogre::DataStreamPtr stream = std::make_shared<Ogre::MemoryDataStream>(bytes.data(), bytes.size(), false, true);
    image.load(stream, "png");
  } catch (const Ogre::Exception& e) {
    return path + ": cannot be read back as PNG: " + e.getDescription();
  }
  const std::uint32_t w = image.getWidth(), h = image.getHeight();
  if (w == 0 || h == 0) return path + ": empty image";
  std::size_t away = 0;
  double sum = 0, sum2 = 0;
  std::uint64_t hash = 1469598103934665603ull;  // FNV-1a over the 8-bit channels
  for (std::uint32_t y = 0; y < h; ++y)
    for (std::uint32_t x = 0; x < w; ++x) {
      const Ogre::ColourValue c = image.getColourAt(x, y, 0);
      const double d = std::abs(c.r - background.r) + std::abs(c.g - background.g) + std::abs(c.b - background.b);
      if (d > 0.06) ++away;
      const double l = 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b;
      sum += l;
      sum2 += l * l;
      for (float channel : {c.r, c.g, c.b}) {
        hash ^= static_cast<std::uint64_t>(std::lround(channel * 255.0f));
        hash *= 1099511628211ull;
      }
    }
  const double n = static_cast<double>(w) * h;
  out->non_background = static_cast<double>(away) / n;
  out->luminance_stddev = std::sqrt(std::max(0.0, sum2 / n - (sum / n) * (sum / n))) * 255.0;
  out->hash = hash;
  char text[160];
  if (out->non_background < 0.05 || out->luminance_stddev < 2.0) {
    std::snprintf(text, sizeof text, ": looks blank (%.1f%% of the pixels away from the background, "
                  "luminance spread %.2f of 255)", 100 * out->non_background, out->luminance_stddev);
    return path + text;
  }
  return "";
}

}  // namespace shellik_ogre

// A small .glb writer for the tests' own glTF files: one binary buffer with
// 4-byte aligned views, float and integer accessors, the JSON document left
// to the caller (`doc`). Header-only (nlohmann::json).
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "shellik/types.h"

namespace shellik::testing {

class GlbWriter {
 public:
  nlohmann::json doc;

  explicit GlbWriter(const std::string& generator) {
    doc["asset"] = {{"version", "2.0"}, {"generator", generator}};
    doc["bufferViews"] = nlohmann::json::array();
    doc["accessors"] = nlohmann::json::array();
  }

  // A FLOAT accessor of `count` elements of `type` ("SCALAR", "VEC3", ...);
  // with min_max, its per-component "min" and "max" (required for POSITION).
  int floats(const std::vector<float>& v, const char* type, std::size_t count, bool min_max = false) {
    nlohmann::json a = {{"bufferView", view(v.data(), v.size() * 4)}, {"componentType", 5126},
                        {"count", count}, {"type", type}};
    if (min_max && count > 0) {
      const std::size_t width = v.size() / count;
      std::vector<float> lo(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(width));
      std::vector<float> hi = lo;
      for (std::size_t i = 0; i < v.size(); ++i) {
        lo[i % width] = std::min(lo[i % width], v[i]);
        hi[i % width] = std::max(hi[i % width], v[i]);
      }
      a["min"] = lo;
      a["max"] = hi;
    }
    return accessor(a);
  }

  // xyz of each point as a FLOAT VEC3 accessor.
  int points(const std::vector<Vec3>& p, bool min_max) {
    std::vector<float> v;
    for (const Vec3& x : p)
      v.insert(v.end(), {static_cast<float>(x.x()), static_cast<float>(x.y()), static_cast<float>(x.z())});
    return floats(v, "VEC3", p.size(), min_max);
  }

  // An integer accessor (component_type 5121, 5123 or 5125) over raw bytes.
  int integers(const void* data, std::size_t bytes, int component_type, const char* type, std::size_t count) {
    return accessor({{"bufferView", view(data, bytes)}, {"componentType", component_type}, {"count", count},
                     {"type", type}});
  }

  // Triangle indices as UNSIGNED_SHORT.
  int triangles(const std::vector<Triangle>& triangles) {
    std::vector<std::uint16_t> indices;
    for (const Triangle& t : triangles)
      for (const int v : t) indices.push_back(static_cast<std::uint16_t>(v));
    return integers(indices.data(), indices.size() * 2, 5123, "SCALAR", indices.size());
  }

  // The file: header, JSON chunk (space-padded), BIN chunk (zero-padded).
  std::vector<unsigned char> glb() {
    doc["buffers"] = nlohmann::json::array({{{"byteLength", bin_.size()}}});
    std::string text = doc.dump();
    text.resize((text.size() + 3) / 4 * 4, ' ');
    std::vector<unsigned char> bin = bin_;
    bin.resize((bin.size() + 3) / 4 * 4, 0);
    std::vector<unsigned char> out;
    const auto u32 = [&out](std::uint32_t v) {
      for (int i = 0; i < 4; ++i) out.push_back(static_cast<unsigned char>(v >> (8 * i)));
    };
    u32(0x46546C67);  // "glTF"
    u32(2);
    u32(static_cast<std::uint32_t>(12 + 8 + text.size() + 8 + bin.size()));
    u32(static_cast<std::uint32_t>(text.size()));
    u32(0x4E4F534A);  // "JSON"
    out.insert(out.end(), text.begin(), text.end());
    u32(static_cast<std::uint32_t>(bin.size()));
    u32(0x004E4942);  // "BIN\0"
    out.insert(out.end(), bin.begin(), bin.end());
    return out;
  }

 private:
  int view(const void* data, std::size_t bytes) {
    bin_.resize((bin_.size() + 3) / 4 * 4, 0);
    const std::size_t at = bin_.size();
    bin_.resize(at + bytes);
    if (bytes > 0) std::memcpy(bin_.data() + at, data, bytes);
    doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", at}, {"byteLength", bytes}});
    return static_cast<int>(doc["bufferViews"].size()) - 1;
  }

  int accessor(const nlohmann::json& a) {
    doc["accessors"].push_back(a);
    return static_cast<int>(doc["accessors"].size()) - 1;
  }

  std::vector<unsigned char> bin_;
};

}  // namespace shellik::testing

#include "simple_skin.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <numbers>
#include <sstream>
#include <vector>

#include "test_files.h"

namespace shellik::testing {
namespace {

constexpr int kRows = 5;  // rows of two vertices, 0.5 apart
constexpr int kVertices = 2 * kRows;

class Buffer {
 public:
  std::size_t size() const { return bytes_.size(); }
  void f32(float v) { put(&v, 4); }
  void u16(std::uint16_t v) { put(&v, 2); }
  void zeros(std::size_t n) { bytes_.insert(bytes_.end(), n, 0); }
  std::string base64() const {
    static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (std::size_t i = 0; i < bytes_.size(); i += 3) {
      const std::size_t left = bytes_.size() - i;
      std::uint32_t n = std::uint32_t{bytes_[i]} << 16;
      if (left > 1) n |= std::uint32_t{bytes_[i + 1]} << 8;
      if (left > 2) n |= std::uint32_t{bytes_[i + 2]};
      out.push_back(kAlphabet[(n >> 18) & 63]);
      out.push_back(kAlphabet[(n >> 12) & 63]);
      out.push_back(left > 1 ? kAlphabet[(n >> 6) & 63] : '=');
      out.push_back(left > 2 ? kAlphabet[n & 63] : '=');
    }
    return out;
  }

 private:
  void put(const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    bytes_.insert(bytes_.end(), b, b + n);
  }
  std::vector<unsigned char> bytes_;
};

// A key's component, rounded to three decimals.
float rounded(double v) { return static_cast<float>(std::round(1000.0 * v) / 1000.0); }

}  // namespace

std::string simple_skin_gltf() {
  Buffer buf;
  std::ostringstream views;
  const auto view = [&](std::size_t start, const char* extra) {
    views << (start == 0 ? "" : ",") << "{\"buffer\":0,\"byteOffset\":" << start
          << ",\"byteLength\":" << buf.size() - start << extra << "}";
  };

  // View 0: two triangles per pair of rows, counter-clockwise seen from +z.
  for (int r = 0; r + 1 < kRows; ++r) {
    const auto a = static_cast<std::uint16_t>(2 * r);
    for (const std::uint16_t v : {a, std::uint16_t(a + 1), std::uint16_t(a + 3), a, std::uint16_t(a + 3),
                                  std::uint16_t(a + 2)})
      buf.u16(v);
  }
  view(0, ",\"target\":34963");
  // View 1: positions.
  std::size_t start = buf.size();
  for (int v = 0; v < kVertices; ++v) {
    buf.f32(static_cast<float>(v % 2));
    buf.f32(0.5f * static_cast<float>(v / 2));
    buf.f32(0.0f);
  }
  view(start, ",\"target\":34962");
  // View 2: joints (4 × u16, padded to the 16-byte stride), then weights.
  start = buf.size();
  for (int v = 0; v < kVertices; ++v) {
    buf.u16(0);
    buf.u16(1);
    buf.zeros(12);
  }
  for (int v = 0; v < kVertices; ++v) {
    const float y = 0.5f * static_cast<float>(v / 2);
    buf.f32(1.0f - y / 2.0f);
    buf.f32(y / 2.0f);
    buf.f32(0.0f);
    buf.f32(0.0f);
  }
  view(start, ",\"byteStride\":16");
  // View 3: the inverse bind matrices, column-major: T(-0.5, -1, 0) twice.
  start = buf.size();
  for (int j = 0; j < 2; ++j) {
    for (int column = 0; column < 4; ++column) {
      for (int row = 0; row < 4; ++row) {
        const float translation = row == 0 ? -0.5f : row == 1 ? -1.0f : 0.0f;
        buf.f32(column == 3 ? (row == 3 ? 1.0f : translation) : (row == column ? 1.0f : 0.0f));
      }
    }
  }
  view(start, "");
  // View 4: key times, then rotations about +z (x, y, z, w).
  start = buf.size();
  const double degrees[12] = {0, 45, 90, 90, 45, 0, 0, -45, -90, -90, -45, 0};
  for (int k = 0; k < 12; ++k) buf.f32(0.5f * static_cast<float>(k));
  for (const double d : degrees) {
    const double half = 0.5 * d * std::numbers::pi / 180.0;
    buf.f32(0.0f);
    buf.f32(0.0f);
    buf.f32(rounded(std::sin(half)));
    buf.f32(rounded(std::cos(half)));
  }
  view(start, "");

  const float key_max = rounded(std::sin(std::numbers::pi / 4.0));
  std::ostringstream ibm;
  ibm << "[1,0,0,0,0,1,0,0,0,0,1,0,-0.5,-1,0,1]";
  std::ostringstream doc;
  doc << "{\"asset\":{\"version\":\"2.0\",\"generator\":\"shellik tests (simple_skin.cpp)\"},"
      << "\"scene\":0,\"scenes\":[{\"nodes\":[0]}],"
      << "\"nodes\":[{\"skin\":0,\"mesh\":0,\"children\":[1]},{\"children\":[2],\"translation\":[0,1,0]},"
      << "{\"rotation\":[0,0,0,1]}],"
      << "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":1,\"JOINTS_0\":2,\"WEIGHTS_0\":3},"
      << "\"indices\":0}]}],"
      << "\"skins\":[{\"inverseBindMatrices\":4,\"joints\":[1,2]}],"
      << "\"animations\":[{\"channels\":[{\"sampler\":0,\"target\":{\"node\":2,\"path\":\"rotation\"}}],"
      << "\"samplers\":[{\"input\":5,\"interpolation\":\"LINEAR\",\"output\":6}]}],"
      << "\"buffers\":[{\"byteLength\":" << buf.size() << ",\"uri\":\"data:application/octet-stream;base64,"
      << buf.base64() << "\"}],"
      << "\"bufferViews\":[" << views.str() << "],"
      << "\"accessors\":["
      << "{\"bufferView\":0,\"componentType\":5123,\"count\":" << 6 * (kRows - 1)
      << ",\"type\":\"SCALAR\",\"min\":[0],\"max\":[" << kVertices - 1 << "]},"
      << "{\"bufferView\":1,\"componentType\":5126,\"count\":" << kVertices
      << ",\"type\":\"VEC3\",\"min\":[0,0,0],\"max\":[1," << 0.5 * (kRows - 1) << ",0]},"
      << "{\"bufferView\":2,\"byteOffset\":0,\"componentType\":5123,\"count\":" << kVertices
      << ",\"type\":\"VEC4\"},"
      << "{\"bufferView\":2,\"byteOffset\":" << 16 * kVertices << ",\"componentType\":5126,\"count\":" << kVertices
      << ",\"type\":\"VEC4\"},"
      << "{\"bufferView\":3,\"componentType\":5126,\"count\":2,\"type\":\"MAT4\",\"min\":" << ibm.str()
      << ",\"max\":" << ibm.str() << "},"
      << "{\"bufferView\":4,\"byteOffset\":0,\"componentType\":5126,\"count\":12,\"type\":\"SCALAR\","
      << "\"min\":[0],\"max\":[5.5]},"
      << "{\"bufferView\":4,\"byteOffset\":48,\"componentType\":5126,\"count\":12,\"type\":\"VEC4\","
      << "\"min\":[0,0,-" << key_max << "," << key_max << "],\"max\":[0,0," << key_max << ",1]}"
      << "]}";
  return doc.str();
}

std::filesystem::path write_simple_skin_gltf(const std::filesystem::path& path) {
  const std::string text = simple_skin_gltf();
  write_bytes(path, text.data(), text.size());
  return path;
}

}  // namespace shellik::testing

#include "lbs_baseline.h"

#include <cmath>

namespace shellik::bench {
namespace {

// Row-major 3x4 [R | t] of a coarse frame: R from the unit quaternion, t =
// c − R C, so that R P + t = R (P − C) + c.
void bone_matrix(const CoarseFrame& f, const Float4& rest, float* m) {
  const float x = f.rotation[0], y = f.rotation[1], z = f.rotation[2], w = f.rotation[3];
  const float r[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - z * w),     2 * (x * z + y * w),
                      2 * (x * y + z * w),     1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
                      2 * (x * z - y * w),     2 * (y * z + x * w),     1 - 2 * (x * x + y * y)};
  for (int row = 0; row < 3; ++row) {
    m[4 * row + 0] = r[3 * row + 0];
    m[4 * row + 1] = r[3 * row + 1];
    m[4 * row + 2] = r[3 * row + 2];
    m[4 * row + 3] = f.translation[row] - (r[3 * row] * rest.x + r[3 * row + 1] * rest.y + r[3 * row + 2] * rest.z);
  }
}

// The blended 3x4 matrix of one shell vertex.
void blend_matrix(const Influences& in, const float* bones, float* m) {
  for (int k = 0; k < 12; ++k) m[k] = 0.0f;
  for (std::uint32_t s = 0; s < kMaxInfluences; ++s) {
    const float w = in.weight[s];
    const float* b = bones + 12 * static_cast<std::size_t>(in.index[s]);
    for (int k = 0; k < 12; ++k) m[k] += w * b[k];
  }
}

void build_bones(const UpsampleData& data, std::span<const CoarseFrame> frames, std::vector<float>* bones) {
  bones->resize(12 * static_cast<std::size_t>(data.coarse_vertex_count));
  bone_matrices(data, frames, *bones);
}

}  // namespace

void bone_matrices(const UpsampleData& data, std::span<const CoarseFrame> frames, std::span<float> out) {
  for (std::uint32_t j = 0; j < data.coarse_vertex_count; ++j)
    bone_matrix(frames[j], data.coarse_rest[j], out.data() + 12 * static_cast<std::size_t>(j));
}

LbsBaseline::LbsBaseline(const UpsampleData& data) {
  rest_normals.assign(data.shell_vertex_count, Float3{});
  std::vector<float> n(3 * static_cast<std::size_t>(data.shell_vertex_count), 0.0f);
  for (std::size_t t = 0; t + 2 < data.shell_triangles.size(); t += 3) {
    const Float4& a = data.shell_rest[data.shell_triangles[t]];
    const Float4& b = data.shell_rest[data.shell_triangles[t + 1]];
    const Float4& c = data.shell_rest[data.shell_triangles[t + 2]];
    const float e1[3] = {b.x - a.x, b.y - a.y, b.z - a.z}, e2[3] = {c.x - a.x, c.y - a.y, c.z - a.z};
    const float face[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d) n[3 * data.shell_triangles[t + static_cast<std::size_t>(k)] + static_cast<std::size_t>(d)] += face[d];
  }
  for (std::uint32_t v = 0; v < data.shell_vertex_count; ++v) {
    const float* p = &n[3 * static_cast<std::size_t>(v)];
    const float len = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    const float s = len > 0.0f ? 1.0f / len : 0.0f;
    rest_normals[v] = {p[0] * s, p[1] * s, p[2] * s};
  }
}

void LbsBaseline::run(const UpsampleData& data, std::span<const CoarseFrame> frames,
                      std::span<Float3> positions) const {
  build_bones(data, frames, &bones);
  const float* b = bones.data();
  // The usual form: blend the bone matrices (12 contiguous floats, which the
  // compiler vectorises), then transform the rest position once.
  for (std::uint32_t r = 0; r < data.render_vertex_count; ++r) {
    const std::uint32_t v = data.render_to_shell[r];
    const Float4& p = data.shell_rest[v];
    float m[12];
    blend_matrix(data.influences[v], b, m);
    positions[r] = {m[0] * p.x + m[1] * p.y + m[2] * p.z + m[3], m[4] * p.x + m[5] * p.y + m[6] * p.z + m[7],
                    m[8] * p.x + m[9] * p.y + m[10] * p.z + m[11]};
  }
}

void LbsBaseline::run_detail_normals(const UpsampleData& data, std::span<const CoarseFrame> frames,
                                     std::span<const float> alpha, std::span<Float3> positions,
                                     std::span<Float3> normals) const {
  build_bones(data, frames, &bones);
  const float* b = bones.data();
  const std::size_t shell = data.shell_vertex_count;
  for (std::uint32_t r = 0; r < data.render_vertex_count; ++r) {
    const std::uint32_t v = data.render_to_shell[r];
    const Float4& p = data.shell_rest[v];
    float m[12];
    blend_matrix(data.influences[v], b, m);
    float dx = 0, dy = 0, dz = 0;
    for (std::uint32_t i = 0; i < data.example_count; ++i) {
      const Float4& d = data.detail[i * shell + v];
      dx += alpha[i] * d.x;
      dy += alpha[i] * d.y;
      dz += alpha[i] * d.z;
    }
    const float qx = p.x, qy = p.y, qz = p.z;
    positions[r] = {m[0] * qx + m[1] * qy + m[2] * qz + m[3] + m[0] * dx + m[1] * dy + m[2] * dz,
                    m[4] * qx + m[5] * qy + m[6] * qz + m[7] + m[4] * dx + m[5] * dy + m[6] * dz,
                    m[8] * qx + m[9] * qy + m[10] * qz + m[11] + m[8] * dx + m[9] * dy + m[10] * dz};
    const Float3& n = rest_normals[v];
    const float nx = m[0] * n.x + m[1] * n.y + m[2] * n.z, ny = m[4] * n.x + m[5] * n.y + m[6] * n.z,
                nz = m[8] * n.x + m[9] * n.y + m[10] * n.z;
    const float len = std::sqrt(nx * nx + ny * ny + nz * nz);
    const float s = len > 0.0f ? 1.0f / len : 0.0f;
    normals[r] = {nx * s, ny * s, nz * s};
  }
}

}  // namespace shellik::bench

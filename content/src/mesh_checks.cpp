#include "shellik/content/mesh_checks.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace shellik::content {
namespace {

// Möller–Trumbore: does the closed segment p-q cross the triangle (a, b, c)?
// Segments in the triangle's plane count as missing it.
bool segment_hits_triangle(const Vec3& p, const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 d = q - p, e1 = b - a, e2 = c - a;
  const Vec3 h = d.cross(e2);
  const double det = e1.dot(h);
  if (std::abs(det) < 1e-14 * d.norm() * e1.norm() * e2.norm()) return false;
  const double inv = 1.0 / det;
  const Vec3 s = p - a;
  const double u = inv * s.dot(h);
  if (u < 0.0 || u > 1.0) return false;
  const Vec3 qv = s.cross(e1);
  const double v = inv * d.dot(qv);
  if (v < 0.0 || u + v > 1.0) return false;
  const double t = inv * e2.dot(qv);
  return t >= 0.0 && t <= 1.0;
}

bool triangles_intersect(const std::array<Vec3, 3>& x, const std::array<Vec3, 3>& y) {
  for (int k = 0; k < 3; ++k) {
    if (segment_hits_triangle(x[static_cast<std::size_t>(k)], x[static_cast<std::size_t>((k + 1) % 3)], y[0], y[1], y[2]))
      return true;
    if (segment_hits_triangle(y[static_cast<std::size_t>(k)], y[static_cast<std::size_t>((k + 1) % 3)], x[0], x[1], x[2]))
      return true;
  }
  return false;
}

}  // namespace

std::int64_t count_self_intersections(std::span<const Vec3> positions, std::span<const Triangle> triangles) {
  if (triangles.empty()) return 0;
  auto corner = [&](std::size_t t, int k) {
    return positions[static_cast<std::size_t>(triangles[t][static_cast<std::size_t>(k)])];
  };
  Vec3 lo = corner(0, 0), hi = lo;
  double edge_sum = 0;
  for (std::size_t t = 0; t < triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      lo = lo.cwiseMin(corner(t, k));
      hi = hi.cwiseMax(corner(t, k));
      edge_sum += (corner(t, k) - corner(t, (k + 1) % 3)).norm();
    }
  const double cell = std::max(2.0 * edge_sum / (3.0 * static_cast<double>(triangles.size())), 1e-12);
  std::array<std::int64_t, 3> dims{};
  for (int a = 0; a < 3; ++a) dims[static_cast<std::size_t>(a)] = static_cast<std::int64_t>((hi[a] - lo[a]) / cell) + 1;
  struct Range {
    std::array<std::int64_t, 3> lo, hi;
  };
  std::vector<Range> ranges(triangles.size());
  std::vector<std::pair<std::int64_t, std::int32_t>> entries;  // (cell, triangle)
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    Range& r = ranges[t];
    for (int a = 0; a < 3; ++a) {
      double mn = corner(t, 0)[a], mx = mn;
      for (int k = 1; k < 3; ++k) {
        mn = std::min(mn, corner(t, k)[a]);
        mx = std::max(mx, corner(t, k)[a]);
      }
      const auto sa = static_cast<std::size_t>(a);
      r.lo[sa] = std::clamp(static_cast<std::int64_t>((mn - lo[a]) / cell), std::int64_t{0}, dims[sa] - 1);
      r.hi[sa] = std::clamp(static_cast<std::int64_t>((mx - lo[a]) / cell), std::int64_t{0}, dims[sa] - 1);
    }
    for (std::int64_t k = r.lo[2]; k <= r.hi[2]; ++k)
      for (std::int64_t j = r.lo[1]; j <= r.hi[1]; ++j)
        for (std::int64_t i = r.lo[0]; i <= r.hi[0]; ++i)
          entries.emplace_back((k * dims[1] + j) * dims[0] + i, static_cast<std::int32_t>(t));
  }
  std::sort(entries.begin(), entries.end());
  std::int64_t count = 0;
  for (std::size_t begin = 0; begin < entries.size();) {
    std::size_t end = begin;
    while (end < entries.size() && entries[end].first == entries[begin].first) ++end;
    const std::int64_t here = entries[begin].first;
    for (std::size_t x = begin; x < end; ++x) {
      for (std::size_t y = x + 1; y < end; ++y) {
        const auto s = static_cast<std::size_t>(entries[x].second), u = static_cast<std::size_t>(entries[y].second);
        // Count each pair once: in the first cell their ranges share.
        std::array<std::int64_t, 3> first{};
        for (std::size_t a = 0; a < 3; ++a) first[a] = std::max(ranges[s].lo[a], ranges[u].lo[a]);
        if ((first[2] * dims[1] + first[1]) * dims[0] + first[0] != here) continue;
        bool shares = false;
        for (std::int32_t v : triangles[s])
          for (std::int32_t w : triangles[u]) shares = shares || v == w;
        if (shares) continue;
        const std::array<Vec3, 3> a = {corner(s, 0), corner(s, 1), corner(s, 2)};
        const std::array<Vec3, 3> b = {corner(u, 0), corner(u, 1), corner(u, 2)};
        if (triangles_intersect(a, b)) ++count;
      }
    }
    begin = end;
  }
  return count;
}

double min_relative_triangle_area(std::span<const Vec3> positions, std::span<const Triangle> triangles) {
  if (triangles.empty()) return 0;
  double mn = 1e300, sum = 0;
  for (const Triangle& t : triangles) {
    const Vec3& a = positions[static_cast<std::size_t>(t[0])];
    const Vec3& b = positions[static_cast<std::size_t>(t[1])];
    const Vec3& c = positions[static_cast<std::size_t>(t[2])];
    const double area = 0.5 * (b - a).cross(c - a).norm();
    mn = std::min(mn, area);
    sum += area;
  }
  return mn / (sum / static_cast<double>(triangles.size()));
}

}  // namespace shellik::content

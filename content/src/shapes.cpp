#include "shellik/content/shapes.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <span>
#include <vector>

#include <Eigen/Geometry>

#include "shellik/content/deformers.h"

namespace shellik::content {
namespace {

// One cross-section of a tube: its centre and two orthonormal directions in
// its plane. The tube runs along tangent = normal x binormal.
struct RingFrame {
  Vec3 centre;
  Vec3 normal;
  Vec3 binormal;
};

// Triangulates a convex polygon whose vertices, numbered 0..n-1, run
// counter-clockwise about the polygon's normal, as a zig-zag strip
// (0, 1, n-1, 2, n-2, ...): better shaped than a fan, no centre vertex.
// Each triangle is emitted with ascending local indices, which is
// counter-clockwise for any three vertices of a convex polygon.
std::vector<std::array<std::int32_t, 3>> zigzag_polygon(std::int32_t n) {
  std::vector<std::int32_t> order;
  order.reserve(static_cast<std::size_t>(n));
  order.push_back(0);
  std::int32_t lo = 1;
  std::int32_t hi = n - 1;
  bool take_lo = true;
  while (lo <= hi) {
    order.push_back(take_lo ? lo++ : hi--);
    take_lo = !take_lo;
  }
  std::vector<std::array<std::int32_t, 3>> tris;
  for (std::size_t i = 0; i + 2 < order.size(); ++i) {
    std::array<std::int32_t, 3> t = {order[i], order[i + 1], order[i + 2]};
    std::sort(t.begin(), t.end());
    tris.push_back(t);
  }
  return tris;
}

PoseSet build_tube(std::span<const RingFrame> rings, std::int32_t segments, double radius) {
  PoseSet set;
  const auto ring_count = static_cast<std::int32_t>(rings.size());
  set.rest.reserve(rings.size() * static_cast<std::size_t>(segments));
  for (const RingFrame& ring : rings) {
    for (std::int32_t j = 0; j < segments; ++j) {
      const double phi = 2.0 * std::numbers::pi * static_cast<double>(j) /
                         static_cast<double>(segments);
      set.rest.push_back(ring.centre +
                         radius * (std::cos(phi) * ring.normal + std::sin(phi) * ring.binormal));
    }
  }

  auto vid = [segments](std::int32_t k, std::int32_t j) {
    return k * segments + (j % segments);
  };
  set.triangles.reserve(static_cast<std::size_t>(2 * segments * ring_count));
  // Side: quad (k, j) - (k, j+1) - (k+1, j+1) - (k+1, j). With j running
  // counter-clockwise about the tangent, (j+1 - j) x tangent points outward.
  for (std::int32_t k = 0; k + 1 < ring_count; ++k) {
    for (std::int32_t j = 0; j < segments; ++j) {
      const std::int32_t a = vid(k, j);
      const std::int32_t b = vid(k, j + 1);
      const std::int32_t c = vid(k + 1, j + 1);
      const std::int32_t d = vid(k + 1, j);
      set.triangles.push_back({a, b, c});
      set.triangles.push_back({a, c, d});
    }
  }
  // Caps: the rim polygon runs counter-clockwise about the tangent, so the end
  // cap keeps that order (normal +tangent) and the start cap reverses it.
  const auto cap = zigzag_polygon(segments);
  const std::int32_t last = ring_count - 1;
  for (const auto& t : cap) {
    set.triangles.push_back({vid(0, t[0]), vid(0, t[2]), vid(0, t[1])});
  }
  for (const auto& t : cap) {
    set.triangles.push_back({vid(last, t[0]), vid(last, t[1]), vid(last, t[2])});
  }
  return set;
}

bool positive_finite(double x) { return std::isfinite(x) && x > 0.0; }

}  // namespace

PoseSet make_bar(const BarParams& params) {
  if (params.segments < 3 || params.rings < 2 || !positive_finite(params.length) ||
      !positive_finite(params.radius)) {
    return {};
  }
  std::vector<RingFrame> rings;
  rings.reserve(static_cast<std::size_t>(params.rings));
  for (std::int32_t k = 0; k < params.rings; ++k) {
    const double z = params.length * static_cast<double>(k) / static_cast<double>(params.rings - 1);
    rings.push_back({Vec3(0.0, 0.0, z), Vec3::UnitX(), Vec3::UnitY()});
  }
  return build_tube(rings, params.segments, params.radius);
}

PoseSet make_helix(const HelixParams& params) {
  const double big_r = params.helix_radius;
  const double c = params.pitch / (2.0 * std::numbers::pi);  // rise per radian
  if (params.segments < 3 || params.rings < 2 || !positive_finite(big_r) ||
      !positive_finite(params.pitch) || !positive_finite(params.turns) ||
      !positive_finite(params.tube_radius)) {
    return {};
  }
  const double curvature_radius = (big_r * big_r + c * c) / big_r;
  if (params.tube_radius >= curvature_radius || 2.0 * params.tube_radius >= params.pitch) {
    return {};
  }
  // The helix has constant speed in u, so even steps in u are even in arc length.
  const double u_end = 2.0 * std::numbers::pi * params.turns;
  std::vector<RingFrame> rings;
  rings.reserve(static_cast<std::size_t>(params.rings));
  for (std::int32_t k = 0; k < params.rings; ++k) {
    const double u = u_end * static_cast<double>(k) / static_cast<double>(params.rings - 1);
    const Vec3 centre(big_r * std::cos(u), big_r * std::sin(u), c * u);
    const Vec3 tangent = Vec3(-big_r * std::sin(u), big_r * std::cos(u), c).normalized();
    const Vec3 normal(-std::cos(u), -std::sin(u), 0.0);  // Frenet normal: towards the axis
    const Vec3 binormal = tangent.cross(normal);         // so normal x binormal = tangent
    rings.push_back({centre, normal, binormal});
  }
  return build_tube(rings, params.segments, params.tube_radius);
}

PoseSet make_bar_pose_set(const BarParams& params) {
  PoseSet set = make_bar(params);
  if (set.rest.empty()) return set;
  const double len = params.length;
  const Vec3 origin = Vec3::Zero();
  const Vec3 z = Vec3::UnitZ();
  const double half_pi = 0.5 * std::numbers::pi;
  set.examples.push_back(bend(set.rest, origin, z, Vec3::UnitX(), half_pi, 0.25 * len, 0.75 * len));
  set.names.emplace_back("bend_90");
  set.examples.push_back(
      bend(set.rest, origin, z, Vec3::UnitX(), std::numbers::pi, 0.25 * len, 0.75 * len));
  set.names.emplace_back("bend_180");
  set.examples.push_back(twist(set.rest, origin, z, half_pi, 0.0, len));
  set.names.emplace_back("twist_90");
  set.examples.push_back(stretch(set.rest, origin, z, 1.3, 0.25 * len, 0.75 * len));
  set.names.emplace_back("stretch_1.3");
  return set;
}

PoseSet make_helix_pose_set(const HelixParams& params) {
  PoseSet set = make_helix(params);
  if (set.rest.empty()) return set;
  double z_min = set.rest.front().z();
  double z_max = z_min;
  for (const Vec3& p : set.rest) {
    z_min = std::min(z_min, p.z());
    z_max = std::max(z_max, p.z());
  }
  const Vec3 origin = Vec3::Zero();
  const Vec3 z = Vec3::UnitZ();
  set.examples.push_back(stretch(set.rest, origin, z, 1.3, z_min, z_max));
  set.names.emplace_back("stretch_1.3");
  set.examples.push_back(stretch(set.rest, origin, z, 0.7, z_min, z_max));
  set.names.emplace_back("compress_0.7");
  set.examples.push_back(twist(set.rest, origin, z, 0.5 * std::numbers::pi, z_min, z_max));
  set.names.emplace_back("twist_90");
  return set;
}

}  // namespace shellik::content

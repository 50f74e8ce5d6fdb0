#include "shellik/content/selection.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>

namespace shellik::content {
namespace {

std::vector<std::int32_t> by_axis_coord(std::span<const Vec3> positions, const Vec3& axis,
                                        double value, bool below) {
  std::vector<std::int32_t> out;
  const double n = axis.norm();
  if (!(n > 0.0) || !std::isfinite(n)) return out;
  const Vec3 a = axis / n;
  for (std::size_t i = 0; i < positions.size(); ++i) {
    const double t = positions[i].dot(a);
    if (below ? (t < value) : (t > value)) out.push_back(static_cast<std::int32_t>(i));
  }
  return out;
}

}  // namespace

std::vector<std::int32_t> select_vertices(std::span<const Vec3> positions,
                                          const std::function<bool(const Vec3&)>& predicate) {
  std::vector<std::int32_t> out;
  for (std::size_t i = 0; i < positions.size(); ++i) {
    if (predicate(positions[i])) out.push_back(static_cast<std::int32_t>(i));
  }
  return out;
}

std::vector<std::int32_t> vertices_with_axis_coord_below(std::span<const Vec3> positions,
                                                         const Vec3& axis, double value) {
  return by_axis_coord(positions, axis, value, true);
}

std::vector<std::int32_t> vertices_with_axis_coord_above(std::span<const Vec3> positions,
                                                         const Vec3& axis, double value) {
  return by_axis_coord(positions, axis, value, false);
}

std::int32_t nearest_vertex(std::span<const Vec3> positions, const Vec3& point) {
  std::int32_t best = kNoVertex;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < positions.size(); ++i) {
    const double d2 = (positions[i] - point).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = static_cast<std::int32_t>(i);
    }
  }
  return best;
}

Vec3 centroid(std::span<const Vec3> positions, std::span<const std::int32_t> indices) {
  Vec3 sum = Vec3::Zero();
  if (indices.empty()) return sum;
  for (const std::int32_t i : indices) sum += positions[static_cast<std::size_t>(i)];
  return sum / static_cast<double>(indices.size());
}

std::array<std::int32_t, 4> lowest_vertex_per_quadrant(std::span<const Vec3> positions,
                                                       const Vec3& up, const Vec3& forward,
                                                       double ground_fraction,
                                                       double contact_fraction) {
  std::array<std::int32_t, 4> feet = {kNoVertex, kNoVertex, kNoVertex, kNoVertex};
  const double up_norm = up.norm();
  if (positions.empty() || !(up_norm > 0.0) || !std::isfinite(up_norm)) return feet;
  const Vec3 u = up / up_norm;
  const Vec3 f_raw = forward - forward.dot(u) * u;
  const double f_norm = f_raw.norm();
  if (!(f_norm > 1e-12 * std::max(1.0, forward.norm())) || !std::isfinite(f_norm)) return feet;
  const Vec3 f = f_raw / f_norm;
  const Vec3 side = u.cross(f);
  if (!std::isfinite(ground_fraction)) ground_fraction = 0.1;
  if (!std::isfinite(contact_fraction)) contact_fraction = 0.005;

  double h_min = std::numeric_limits<double>::infinity();
  double h_max = -std::numeric_limits<double>::infinity();
  for (const Vec3& p : positions) {
    h_min = std::min(h_min, p.dot(u));
    h_max = std::max(h_max, p.dot(u));
  }
  const double height = h_max - h_min;

  // 1. Split point: the middle of the ground set's extent in the ground plane.
  const double ground_level = h_min + std::max(0.0, ground_fraction) * height;
  double f_lo = std::numeric_limits<double>::infinity();
  double f_hi = -f_lo;
  double s_lo = f_lo;
  double s_hi = -f_lo;
  for (const Vec3& p : positions) {
    if (p.dot(u) > ground_level) continue;
    f_lo = std::min(f_lo, p.dot(f));
    f_hi = std::max(f_hi, p.dot(f));
    s_lo = std::min(s_lo, p.dot(side));
    s_hi = std::max(s_hi, p.dot(side));
  }
  const double f_mid = 0.5 * (f_lo + f_hi);
  const double s_mid = 0.5 * (s_lo + s_hi);
  auto quadrant = [&](const Vec3& p) -> std::size_t {
    const bool front = p.dot(f) >= f_mid;
    const bool left = p.dot(side) >= s_mid;
    return (front ? 0u : 2u) + (left ? 0u : 1u);
  };

  // 2. Lowest height per quadrant, then the contact patch's middle vertex.
  std::array<double, 4> lowest;
  lowest.fill(std::numeric_limits<double>::infinity());
  for (const Vec3& p : positions) {
    const std::size_t q = quadrant(p);
    lowest[q] = std::min(lowest[q], p.dot(u));
  }
  const double tolerance = std::max(0.0, contact_fraction) * height;
  std::array<Vec3, 4> patch_sum;
  std::array<std::size_t, 4> patch_count = {0, 0, 0, 0};
  patch_sum.fill(Vec3::Zero());
  for (const Vec3& p : positions) {
    const std::size_t q = quadrant(p);
    if (p.dot(u) <= lowest[q] + tolerance) {
      patch_sum[q] += p;
      ++patch_count[q];
    }
  }
  for (std::size_t q = 0; q < 4; ++q) {
    if (patch_count[q] == 0) continue;
    const Vec3 centre = patch_sum[q] / static_cast<double>(patch_count[q]);
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < positions.size(); ++i) {
      const Vec3& p = positions[i];
      if (quadrant(p) != q || p.dot(u) > lowest[q] + tolerance) continue;
      const double d2 = (p - centre).squaredNorm();
      if (d2 < best) {
        best = d2;
        feet[q] = static_cast<std::int32_t>(i);
      }
    }
  }
  return feet;
}

}  // namespace shellik::content

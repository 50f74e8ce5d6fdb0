#include "shellik/content/deformers.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace shellik::content {
namespace {

bool finite(const Vec3& v) { return v.allFinite(); }

// Unit axis, or false if the direction is unusable.
bool unit_axis(const Vec3& axis, Vec3* out) {
  if (!finite(axis)) return false;
  const double n = axis.norm();
  if (!(n > 0.0) || !std::isfinite(n)) return false;
  *out = axis / n;
  return true;
}

bool valid_range(double t_min, double t_max) {
  return std::isfinite(t_min) && std::isfinite(t_max) && t_max > t_min;
}

std::vector<Vec3> copy_of(std::span<const Vec3> positions) {
  return std::vector<Vec3>(positions.begin(), positions.end());
}

}  // namespace

std::vector<Vec3> bend(std::span<const Vec3> positions, const Vec3& axis_origin,
                       const Vec3& axis_dir, const Vec3& bend_dir, double angle, double t_min,
                       double t_max) {
  Vec3 a;
  if (!unit_axis(axis_dir, &a) || !finite(axis_origin) || !finite(bend_dir) ||
      !valid_range(t_min, t_max) || !std::isfinite(angle) || angle == 0.0) {
    return copy_of(positions);
  }
  // Gram-Schmidt: the bend direction orthogonal to the axis.
  const Vec3 b_raw = bend_dir - bend_dir.dot(a) * a;
  Vec3 b;
  if (b_raw.norm() <= 1e-12 * std::max(1.0, bend_dir.norm()) || !unit_axis(b_raw, &b)) {
    return copy_of(positions);
  }
  const double length = t_max - t_min;
  const double radius = length / angle;  // signed: negative curls towards -b
  const Vec3 centre = axis_origin + t_min * a + radius * b;
  // Direction from the centre to the neutral fibre, and the fibre's tangent,
  // at turning angle theta: radial(theta) = -cos b + sin a, tangent = sin b + cos a.
  const double end_cos = std::cos(angle);
  const double end_sin = std::sin(angle);
  const Vec3 end_radial = -end_cos * b + end_sin * a;
  const Vec3 end_tangent = end_sin * b + end_cos * a;

  std::vector<Vec3> out;
  out.reserve(positions.size());
  for (const Vec3& p : positions) {
    const Vec3 d = p - axis_origin;
    const double t = d.dot(a);
    if (t <= t_min) {
      out.push_back(p);
      continue;
    }
    const double u = d.dot(b);
    const Vec3 w = d - t * a - u * b;  // orthogonal to the bend plane: unchanged
    if (t < t_max) {
      const double theta = (t - t_min) / radius;
      const Vec3 radial = -std::cos(theta) * b + std::sin(theta) * a;
      out.push_back(centre + (radius - u) * radial + w);
    } else {
      out.push_back(centre + (radius - u) * end_radial + (t - t_max) * end_tangent + w);
    }
  }
  return out;
}

std::vector<Vec3> twist(std::span<const Vec3> positions, const Vec3& origin, const Vec3& axis,
                        double angle, double t_min, double t_max) {
  Vec3 a;
  if (!unit_axis(axis, &a) || !finite(origin) || !valid_range(t_min, t_max) ||
      !std::isfinite(angle)) {
    return copy_of(positions);
  }
  std::vector<Vec3> out;
  out.reserve(positions.size());
  for (const Vec3& p : positions) {
    const Vec3 d = p - origin;
    const double t = d.dot(a);
    const double s = std::clamp((t - t_min) / (t_max - t_min), 0.0, 1.0);
    if (s == 0.0) {
      out.push_back(p);
      continue;
    }
    const Eigen::AngleAxisd rotation(s * angle, a);
    out.push_back(origin + rotation * d);
  }
  return out;
}

std::vector<Vec3> stretch(std::span<const Vec3> positions, const Vec3& origin, const Vec3& axis,
                          double factor, double t_min, double t_max) {
  Vec3 a;
  if (!unit_axis(axis, &a) || !finite(origin) || !valid_range(t_min, t_max) ||
      !std::isfinite(factor) || !(factor > 0.0)) {
    return copy_of(positions);
  }
  std::vector<Vec3> out;
  out.reserve(positions.size());
  for (const Vec3& p : positions) {
    const double t = (p - origin).dot(a);
    double t_new = t;
    if (t >= t_max) {
      t_new = t + (factor - 1.0) * (t_max - t_min);
    } else if (t > t_min) {
      t_new = t_min + factor * (t - t_min);
    }
    out.push_back(p + (t_new - t) * a);
  }
  return out;
}

}  // namespace shellik::content

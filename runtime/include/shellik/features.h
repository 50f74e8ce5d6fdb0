// The shell's shape space: edge lengths and signed dihedral angles, with their
// analytic gradients (DESIGN.md §2). Free functions on 3-vectors so that the
// solver, the baker and the tests share one definition.
#pragma once

#include <cmath>
#include <numbers>

#include "shellik/export.h"
#include "shellik/types.h"

namespace shellik {

inline double edge_length(const Vec3& a, const Vec3& b) { return (b - a).norm(); }

// Wraps an angle into (-pi, pi].
inline double wrap_angle(double a) {
  constexpr double kPi = std::numbers::pi;
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  if (a > -kPi && a <= kPi) return a;  // the common case; fmod is slow
  a = std::fmod(a + kPi, kTwoPi);
  if (a <= 0.0) a += kTwoPi;
  return a - kPi;
}

// Signed dihedral angle of the hinge (p1, p2) between the triangles
// (p0, p1, p2) and (p3, p2, p1): 0 when flat, positive when the hinge folds
// towards the normals (convex for an outward-oriented closed surface).
SHELLIK_API double dihedral_angle(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& p3);

// Same angle and its gradient with respect to p0..p3 (the four sum to zero).
// Returns false (gradient zeroed) if a triangle of the hinge is degenerate.
SHELLIK_API bool dihedral_angle_gradient(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& p3,
                             double* angle, Vec3 gradient[4]);

// Area of triangle (a, b, c).
inline double triangle_area(const Vec3& a, const Vec3& b, const Vec3& c) {
  return 0.5 * (b - a).cross(c - a).norm();
}

}  // namespace shellik

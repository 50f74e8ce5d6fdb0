#include "shellik/features.h"

#include <cmath>

#include "fast_atan2.h"

namespace shellik {

double dihedral_angle(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& p3) {
  const Vec3 n1 = (p1 - p0).cross(p2 - p0);
  const Vec3 n2 = (p2 - p3).cross(p1 - p3);
  const Vec3 e = p2 - p1;
  const double e_len = e.norm();
  // atan2 of unnormalised quantities: both arguments carry the same positive
  // factor |n1| |n2| (and |e| for the sine), which atan2 ignores.
  const double sine = n1.cross(n2).dot(e);
  const double cosine = n1.dot(n2) * e_len;
  if (sine == 0.0 && cosine == 0.0) return 0.0;
  return detail::fast_atan2(sine, cosine);
}

bool dihedral_angle_gradient(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& p3,
                             double* angle, Vec3 gradient[4]) {
  const Vec3 n1 = (p1 - p0).cross(p2 - p0);
  const Vec3 n2 = (p2 - p3).cross(p1 - p3);
  const Vec3 e = p2 - p1;
  const double e_len = e.norm();
  const double n1_sq = n1.squaredNorm();
  const double n2_sq = n2.squaredNorm();
  // A hinge with a degenerate triangle has no defined angle: report flat and
  // no gradient, so the solver neither blows up nor gets pushed by noise.
  constexpr double kTiny = 1e-300;
  if (e_len <= kTiny || n1_sq <= kTiny || n2_sq <= kTiny) {
    *angle = 0.0;
    for (int k = 0; k < 4; ++k) gradient[k].setZero();
    return false;
  }
  *angle = detail::fast_atan2(n1.cross(n2).dot(e), n1.dot(n2) * e_len);
  // Three reciprocals instead of nine component divisions.
  const Vec3 e_hat = e * (1.0 / e_len);
  const Vec3 t1 = n1 * (-1.0 / n1_sq);
  const Vec3 t2 = n2 * (-1.0 / n2_sq);
  gradient[0] = e_len * t1;
  gradient[3] = e_len * t2;
  gradient[1] = (p0 - p2).dot(e_hat) * t1 + (p3 - p2).dot(e_hat) * t2;
  gradient[2] = (p1 - p0).dot(e_hat) * t1 + (p1 - p3).dot(e_hat) * t2;
  return true;
}

}  // namespace shellik

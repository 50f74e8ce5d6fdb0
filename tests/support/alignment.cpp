#include "alignment.h"

#include <algorithm>
#include <cmath>

#include "shellik/rigid_fit.h"

namespace shellik::testing {

PoseDistance pose_distance(std::span<const Vec3> a, std::span<const Vec3> b) {
  PoseDistance d;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double e = (a[i] - b[i]).norm();
    d.mean += e;
    d.rms += e * e;
    d.max = std::max(d.max, e);
  }
  d.mean /= static_cast<double>(a.size());
  d.rms = std::sqrt(d.rms / static_cast<double>(a.size()));
  return d;
}

std::vector<Vec3> rigidly_aligned(std::span<const Vec3> a, std::span<const Vec3> b) {
  const Eigen::Isometry3d t = best_rigid_motion(a, b);
  std::vector<Vec3> out(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) out[i] = t * a[i];
  return out;
}

PoseDistance aligned_pose_distance(std::span<const Vec3> a, std::span<const Vec3> b) {
  const std::vector<Vec3> aligned = rigidly_aligned(a, b);
  return pose_distance(aligned, b);
}

}  // namespace shellik::testing

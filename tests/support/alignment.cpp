#include "alignment.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>
#include <Eigen/SVD>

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
  Vec3 ca = Vec3::Zero(), cb = Vec3::Zero();
  for (std::size_t i = 0; i < a.size(); ++i) { ca += a[i]; cb += b[i]; }
  ca /= static_cast<double>(a.size());
  cb /= static_cast<double>(b.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < a.size(); ++i) cov += (b[i] - cb) * (a[i] - ca).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) d(2, 2) = -1;
  const Eigen::Matrix3d r = svd.matrixU() * d * svd.matrixV().transpose();
  std::vector<Vec3> out(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) out[i] = r * (a[i] - ca) + cb;
  return out;
}

PoseDistance aligned_pose_distance(std::span<const Vec3> a, std::span<const Vec3> b) {
  const std::vector<Vec3> aligned = rigidly_aligned(a, b);
  return pose_distance(aligned, b);
}

}  // namespace shellik::testing

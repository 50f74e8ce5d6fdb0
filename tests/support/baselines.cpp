#include "baselines.h"

#include <Eigen/Dense>

namespace shellik::testing {

std::vector<Vec3> linear_blend_fit(const PoseSet& poses, std::span<const std::int32_t> handles,
                                   std::span<const Vec3> targets) {
  const auto k = static_cast<Eigen::Index>(poses.examples.size());
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(3 * static_cast<Eigen::Index>(handles.size()) + k, k);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(a.rows());
  for (std::size_t h = 0; h < handles.size(); ++h) {
    const auto v = static_cast<std::size_t>(handles[h]);
    for (Eigen::Index i = 0; i < k; ++i)
      a.block<3, 1>(3 * static_cast<Eigen::Index>(h), i) = poses.examples[static_cast<std::size_t>(i)][v] - poses.rest[v];
    b.segment<3>(3 * static_cast<Eigen::Index>(h)) = targets[h] - poses.rest[v];
  }
  a.bottomRows(k) = 1e-3 * Eigen::MatrixXd::Identity(k, k);
  const Eigen::VectorXd alpha = a.colPivHouseholderQr().solve(b);
  std::vector<Vec3> x = poses.rest;
  for (std::size_t v = 0; v < x.size(); ++v)
    for (Eigen::Index i = 0; i < k; ++i) x[v] += alpha[i] * (poses.examples[static_cast<std::size_t>(i)][v] - poses.rest[v]);
  return x;
}

}  // namespace shellik::testing

#include "shell_checks.h"

#include <gtest/gtest.h>

#include <cmath>

#include "shellik/energy.h"

namespace shellik::testing {

void expect_jacobian_matches_finite_differences(const ShellModel& model, const std::vector<Vec3>& x,
                                                const std::vector<double>& alpha, double lambda, double mu,
                                                std::span<const std::int32_t> columns, double h,
                                                double tolerance) {
  Eigen::VectorXd r;
  Eigen::SparseMatrix<double> jac;
  shell_residuals(model, x, alpha, lambda, mu, &r, &jac);
  const std::int32_t n = model.vertex_count();
  std::vector<std::int32_t> all;
  if (columns.empty()) {
    for (std::int32_t c = 0; c < 3 * n + model.example_count(); ++c) all.push_back(c);
    columns = all;
  }
  for (std::int32_t c : columns) {
    std::vector<Vec3> xp = x, xm = x;
    std::vector<double> ap = alpha, am = alpha;
    if (c < 3 * n) {
      xp[static_cast<std::size_t>(c / 3)][c % 3] += h;
      xm[static_cast<std::size_t>(c / 3)][c % 3] -= h;
    } else {
      ap[static_cast<std::size_t>(c - 3 * n)] += h;
      am[static_cast<std::size_t>(c - 3 * n)] -= h;
    }
    Eigen::VectorXd rp, rm;
    shell_residuals(model, xp, ap, lambda, mu, &rp, nullptr);
    shell_residuals(model, xm, am, lambda, mu, &rm, nullptr);
    const Eigen::VectorXd fd = (rp - rm) / (2 * h);
    const Eigen::VectorXd analytic = jac.col(c);
    for (Eigen::Index row = 0; row < fd.size(); ++row) {
      if (std::abs(rp[row] - rm[row]) > 1.0) continue;
      ASSERT_NEAR(fd[row], analytic[row], tolerance * (1.0 + std::abs(analytic[row])))
          << "row " << row << " column " << c;
    }
  }
}

double fraction_of_edges_at_interpolated_length(const ShellModel& model, std::span<const Vec3> x,
                                                std::span<const double> alpha, double tolerance) {
  int good = 0;
  for (std::int32_t e = 0; e < model.edge_count(); ++e) {
    const EdgeStencil& s = model.topology().edges()[static_cast<std::size_t>(e)];
    double ideal = model.rest_length()[static_cast<std::size_t>(e)];
    for (std::size_t i = 0; i < alpha.size(); ++i) ideal += alpha[i] * model.length_delta(e)[i];
    const double l = (x[static_cast<std::size_t>(s.p2)] - x[static_cast<std::size_t>(s.p1)]).norm();
    if (std::abs(l - ideal) <= tolerance * ideal) ++good;
  }
  return static_cast<double>(good) / model.edge_count();
}

}  // namespace shellik::testing

// The shell energy and its residual form, evaluated outside any solver: for
// tools, reports and the tests that check the solver's derivatives.
#pragma once

#include <span>

#include <Eigen/SparseCore>

#include "shellik/export.h"
#include "shellik/shell_model.h"

namespace shellik {

struct ShellEnergy {
  double stretch = 0.0;  // λ Σ w_s (l − l*)²
  double bend = 0.0;     // μ Σ w_b wrap(θ − θ*)²
  double total() const { return stretch + bend; }
};

// E(x, α) of DESIGN.md §3 for all-vertex positions x and example weights α
// (alpha.size() == model.example_count(), or empty for α = 0).
SHELLIK_API ShellEnergy shell_energy(const ShellModel& model, std::span<const Vec3> x,
                         std::span<const double> alpha, double lambda = 1.0, double mu = 1.0);

// Residual vector r (E = rᵀr; rows: one per edge, then one per bending term) and,
// if `jacobian` is not null, ∂r/∂(x, α) with 3 columns per vertex then one per example.
SHELLIK_API void shell_residuals(const ShellModel& model, std::span<const Vec3> x,
                     std::span<const double> alpha, double lambda, double mu,
                     Eigen::VectorXd* residuals, Eigen::SparseMatrix<double>* jacobian);

}  // namespace shellik

// Evaluation of one stretch or bending residual of the shell energy with its
// derivatives: the single definition the energy, the explicit Jacobian and the
// normal-equation assembly all use.
#pragma once

#include <cmath>
#include <span>

#include "shellik/features.h"
#include "shellik/shell_model.h"

namespace shellik::detail {

struct TermStiffness {
  double stretch = 1.0;  // λ
  double bend = 1.0;     // μ
};

// Residual √(λ w_s) (l − l*(α)); gradient[0..1] w.r.t. p1, p2; alpha_coeff[i] = ∂r/∂α_i.
inline double stretch_residual(const ShellModel& m, std::int32_t e, std::span<const Vec3> x,
                               std::span<const double> alpha, double lambda, Vec3* gradient,
                               double* alpha_coeff) {
  const EdgeStencil& s = m.topology().edges()[static_cast<std::size_t>(e)];
  const double sw = std::sqrt(lambda * m.stretch_weight()[static_cast<std::size_t>(e)]);
  const auto deltas = m.length_delta(e);
  double target = m.rest_length()[static_cast<std::size_t>(e)];
  for (std::size_t i = 0; i < alpha.size(); ++i) target += alpha[i] * deltas[i];
  const Vec3 d = x[static_cast<std::size_t>(s.p2)] - x[static_cast<std::size_t>(s.p1)];
  const double l = d.norm();
  if (gradient != nullptr) {
    const Vec3 g = l > 0.0 ? Vec3(sw * d / l) : Vec3::Zero();
    gradient[0] = -g;
    gradient[1] = g;
  }
  if (alpha_coeff != nullptr)
    for (std::size_t i = 0; i < deltas.size(); ++i) alpha_coeff[i] = -sw * deltas[i];
  return sw * (l - target);
}

// Residual √(μ w_b) wrap(θ − θ*(α)) from a hinge angle θ computed elsewhere
// (hinge_kernels.h, or bend_residual below): dtheta (4 x 3 doubles, or null)
// is ∂θ/∂p0..p3, written scaled into gradient[0..3] (which may alias it).
inline double bend_residual_at(const ShellModel& m, std::int32_t term, std::span<const double> alpha, double mu,
                               double theta, const double* dtheta, Vec3* gradient, double* alpha_coeff) {
  const double sw = std::sqrt(mu * m.bend_weight()[static_cast<std::size_t>(term)]);
  const auto deltas = m.angle_delta(term);
  double target = m.rest_angle()[static_cast<std::size_t>(term)];
  for (std::size_t i = 0; i < alpha.size(); ++i) target += alpha[i] * deltas[i];
  if (gradient != nullptr)
    for (int k = 0; k < 4; ++k) gradient[k] = sw * Vec3(dtheta[3 * k], dtheta[3 * k + 1], dtheta[3 * k + 2]);
  if (alpha_coeff != nullptr)
    for (std::size_t i = 0; i < deltas.size(); ++i) alpha_coeff[i] = -sw * deltas[i];
  return sw * wrap_angle(theta - target);
}

// The same residual with the hinge's angle from x; gradient[0..3] w.r.t. p0..p3.
inline double bend_residual(const ShellModel& m, std::int32_t term, std::span<const Vec3> x,
                            std::span<const double> alpha, double mu, Vec3* gradient,
                            double* alpha_coeff) {
  const std::int32_t e = m.bend_edges()[static_cast<std::size_t>(term)];
  const EdgeStencil& s = m.topology().edges()[static_cast<std::size_t>(e)];
  const Vec3& p0 = x[static_cast<std::size_t>(s.p0)];
  const Vec3& p1 = x[static_cast<std::size_t>(s.p1)];
  const Vec3& p2 = x[static_cast<std::size_t>(s.p2)];
  const Vec3& p3 = x[static_cast<std::size_t>(s.p3)];
  double theta;
  if (gradient != nullptr) {
    dihedral_angle_gradient(p0, p1, p2, p3, &theta, gradient);
    static_assert(sizeof(Vec3) == 3 * sizeof(double), "gradient[] is read as packed doubles");
    return bend_residual_at(m, term, alpha, mu, theta, gradient[0].data(), gradient, alpha_coeff);
  }
  theta = dihedral_angle(p0, p1, p2, p3);
  return bend_residual_at(m, term, alpha, mu, theta, nullptr, nullptr, alpha_coeff);
}

}  // namespace shellik::detail

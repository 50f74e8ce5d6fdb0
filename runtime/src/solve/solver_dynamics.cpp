// The dynamic mode (issue 25; SolveSettings::dynamics, solver_impl.h). A
// solve is one implicit-Euler step: the shell energy plus a mass term that
// pulls every free vertex toward where it would coast to, x̂ = x_t + h v_t +
// h² g. With m_v = mass · a_v, minimising (1/(2h²)) Σ m_v |x_v − x̂_v|² + E
// gives M (x − x̂)/h² = −∇E, Newton's second law for the elastic body, and
// the implicit step is stable for any h. In the Gauss–Newton system the
// term is a diagonal weight on each free vertex, like a soft target
// (normal_equations.cpp): it adds no fill.
#include <algorithm>
#include <cmath>

#include "solve/solver_impl.h"

namespace shellik {

std::int32_t Solver::Impl::solve_steps(const SolveSettings& settings) {
  const SolveSettings::Dynamics& d = settings.dynamics;
  if (!(d.mass > 0.0) || !(d.max_step > 0.0)) return settings.substeps;
  // check_settings bounds the quotient by kMaxInternalSteps; the 1e-9 keeps
  // an exact multiple (1/30 over 1/240) from rounding up to one step more.
  const auto internal = static_cast<std::int32_t>(std::ceil(d.time_step / d.max_step - 1e-9));
  return std::max(settings.substeps, std::max(internal, 1));
}

bool Solver::Impl::begin_dynamics(const SolveInput& input, const SolveSettings& settings, double step_length,
                                  detail::EnergyParams* params, bool* teleported) {
  *teleported = false;
  placing = false;
  const SolveSettings::Dynamics& d = settings.dynamics;
  if (!(d.mass > 0.0)) {
    // Quasi-static: the body stops (a later dynamic frame starts at rest).
    if (in_motion) std::fill(velocity.begin(), velocity.end(), Vec3::Zero());
    in_motion = false;
    return false;
  }
  const double h = step_length;
  // A teleport: a hard handle jumps farther in one step than a body moves.
  // Its momentum would throw the body after it, so the step starts at rest.
  // The first solve after a create or a reset, when dynamic and moving a
  // handle, places the body there: it ends at rest too, so that a spawn on a
  // track's first targets is no throw at any frame rate.
  const double jump = SolveSettings::Dynamics::kTeleportDiagonals * model->bbox_diagonal();
  for (std::size_t i = 0; i < hard.size(); ++i) {
    const double move = (input.handle_targets[i] - x[static_cast<std::size_t>(hard[i])]).norm();
    if (!(move <= jump)) *teleported = true;
    if (!placed && move > 0.0) placing = true;
  }
  if (*teleported) std::fill(velocity.begin(), velocity.end(), Vec3::Zero());
  coast(settings, h);
  params->inertia = d.mass / (2.0 * h * h);
  params->inertial_targets = x_inertial;
  return true;
}

void Solver::Impl::coast(const SolveSettings& settings, double step_length) {
  const Vec3 fall = step_length * step_length * settings.dynamics.gravity;
  for (std::size_t v = 0; v < x.size(); ++v) {
    x_step_start[v] = x[v];
    x_inertial[v] = x[v] + step_length * velocity[v] + fall;
  }
}

void Solver::Impl::advance_dynamics(const SolveSettings& settings, double step_length, bool zero_velocity) {
  end_dynamics(settings, step_length, zero_velocity);
  coast(settings, step_length);
}

void Solver::Impl::end_dynamics(const SolveSettings& settings, double step_length, bool zero_velocity) {
  const SolveSettings::Dynamics& d = settings.dynamics;
  if (zero_velocity) {
    std::fill(velocity.begin(), velocity.end(), Vec3::Zero());
    return;
  }
  // Damping as a rate: the same decay per second at any frame rate.
  const double keep = std::exp(-d.damping * step_length) / step_length;
  for (std::size_t v = 0; v < x.size(); ++v) velocity[v] = keep * (x[v] - x_step_start[v]);
  // Data, not bodies: the handles and the frozen vertices carry no momentum.
  for (const std::int32_t v : hard) velocity[static_cast<std::size_t>(v)] = Vec3::Zero();
  for (const std::int32_t v : frozen) velocity[static_cast<std::size_t>(v)] = Vec3::Zero();
}

}  // namespace shellik

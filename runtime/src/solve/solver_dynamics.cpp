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

#include <Eigen/Geometry>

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

bool Solver::Impl::begin_dynamics(const SolveInput& input, const SolveSettings& settings, std::int32_t steps,
                                  double step_length, detail::EnergyParams* params, bool* teleported) {
  *teleported = false;
  placing = false;
  const SolveSettings::Dynamics& d = settings.dynamics;
  if (!(d.mass > 0.0)) {
    // Quasi-static: the body stops (a later dynamic frame starts at rest).
    if (in_motion) std::fill(velocity.begin(), velocity.end(), Vec3::Zero());
    in_motion = false;
    frame_moving = frame_teleport = false;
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
  if (frame_teleport) *teleported = true;
  if (*teleported) {
    std::fill(velocity.begin(), velocity.end(), Vec3::Zero());
    frame_moving = false;
  }
  if (frame_moving) split_frame_motion(steps);
  coast(settings, h);
  params->inertia = d.mass / (2.0 * h * h);
  params->inertial_targets = x_inertial;
  return true;
}

void Solver::Impl::coast(const SolveSettings& settings, double step_length) {
  const Vec3 fall = step_length * step_length * settings.dynamics.gravity;
  if (frame_moving) {
    // The frame moved: where the body was and how it moved, seen from the
    // new frame (one internal step's share of the motion).
    for (std::size_t v = 0; v < x.size(); ++v) {
      x_step_start[v] = frame_step_rotation * x[v] + frame_step_shift;
      velocity[v] = frame_step_rotation * velocity[v];
      x_inertial[v] = x_step_start[v] + step_length * velocity[v] + fall;
    }
    return;
  }
  for (std::size_t v = 0; v < x.size(); ++v) {
    x_step_start[v] = x[v];
    x_inertial[v] = x[v] + step_length * velocity[v] + fall;
  }
}

// The frame's motion split into `steps` equal parts: the rotation's angle
// and the translation along the screw, so that N internal steps are N frames.
void Solver::Impl::split_frame_motion(std::int32_t steps) {
  const Eigen::AngleAxisd turn(frame_rotation);
  const double fraction = 1.0 / std::max(steps, 1);
  frame_step_rotation = Eigen::AngleAxisd(turn.angle() * fraction, turn.axis()).toRotationMatrix();
  // N steps of (R_s, t_s) give (R_s^N, (R_s^(N−1) + … + R_s + I) t_s) = (R, t):
  // t_s solves the sum of powers against t. The sum is regular: a turn above
  // kTeleportRadians (1) is a teleport and never split, and the sum is
  // singular only for a whole turn.
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero(), power = Eigen::Matrix3d::Identity();
  for (std::int32_t i = 0; i < std::max(steps, 1); ++i) {
    sum += power;
    power = frame_step_rotation * power;
  }
  frame_step_shift = sum.partialPivLu().solve(frame_shift);
}

void Solver::Impl::advance_dynamics(const SolveSettings& settings, double step_length, bool zero_velocity) {
  end_dynamics(settings, step_length, zero_velocity);
  coast(settings, step_length);
}

void Solver::Impl::end_dynamics(const SolveSettings& settings, double step_length, bool zero_velocity) {
  const SolveSettings::Dynamics& d = settings.dynamics;
  // Damping as a rate: the same decay per second at any frame rate.
  const double keep = std::exp(-d.damping * step_length) / step_length;
  if (frame_moving) {
    // In a moving frame, at rest means at rest in the frame (moving with it),
    // and the damping acts on the motion relative to the frame, not on the
    // frame's own (which would be a drag that streams the ears back for as
    // long as the character runs): the velocity is the frame's at the point,
    // plus the damped rest.
    const Eigen::Matrix3d back = frame_step_rotation.transpose();
    for (std::size_t v = 0; v < x.size(); ++v) {
      const Vec3 was = back * (x_step_start[v] - frame_step_shift);  // x_t: a point riding the frame is here now
      const Vec3 riding = (was - x_step_start[v]) / step_length;
      velocity[v] = zero_velocity ? riding : Vec3(riding + keep * (x[v] - was));
    }
  } else if (zero_velocity) {
    std::fill(velocity.begin(), velocity.end(), Vec3::Zero());
    return;
  } else {
    for (std::size_t v = 0; v < x.size(); ++v) velocity[v] = keep * (x[v] - x_step_start[v]);
  }
  // Data, not bodies: the handles and the frozen vertices carry no momentum.
  for (const std::int32_t v : hard) velocity[static_cast<std::size_t>(v)] = Vec3::Zero();
  for (const std::int32_t v : frozen) velocity[static_cast<std::size_t>(v)] = Vec3::Zero();
}

}  // namespace shellik

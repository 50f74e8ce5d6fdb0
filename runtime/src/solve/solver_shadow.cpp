// The shadow (issue 22; solver_impl.h, SolveSettings::shadow_interval).
//
// The restart test ranks where a frame starts by the energy there, before any
// step. A warm start can win that test and still descend into a poor local
// minimum, while the fitted blend, which started higher, descends to the
// right pose: on the baked gallop at 150 vertices a warm solve held 97.0 for
// good where a fresh one reaches 0.10 in ten frames. Only iterating both
// tells them apart. So beside the warm trajectory the solver keeps a second
// one, begun at the blend fitted to the targets and advanced one iteration
// per due frame on the same targets. When it ends lower, the frame returns
// it. Its energy is also the quality signal: a warm pose far above it is a
// wrong pose, whether or not the switch is allowed.
#include <algorithm>
#include <cmath>

#include "solve/solver_impl.h"

namespace shellik {
namespace {

// The shadow is taken when it ends 10% below the warm solution: two
// trajectories in one valley differ by less, and are left alone.
constexpr double kTakeShadow = 0.9;
// SolveResult::far_above_reference: the warm solution above twenty times the
// shadow's energy. One iteration per frame lags a converging shadow on clean
// playback of the truth sets: with the shadow measuring only, at 5x the flag
// fired on a frame of CesiumMan and of the creature, at 10x on none; with
// the shadow taken, at 10x on a frame of CesiumMan's coarse level and of the
// twisted bar, at 20x on none. A stuck pose sits 100 to 1000x above it (the
// gallop: 97 against 0.10).
constexpr double kFarAboveReference = 20.0;
// The shadow's rest (SolveSettings::shadow_rest). A frame whose handles all
// moved less than kHeldMove diagonals holds its targets; a joined shadow's
// pose is the warm one when no vertex is kJoinedPose diagonals from it.
constexpr double kHeldMove = 1e-6;
constexpr double kJoinedPose = 1e-2;

}  // namespace

void Solver::Impl::advance_shadow(const SolveInput& input, const SolveSettings& settings, detail::EnergyParams params,
                                  detail::EnergyBreakdown* energy, SolveResult* result) {
  // A frame that restarted from the fitted blend is a fresh start itself:
  // the shadow would repeat it. The next due frame begins a new one.
  if (result->restarted) {
    shadow_age = -1;
    return;
  }
  const auto interval = static_cast<std::uint32_t>(settings.shadow_interval);
  if ((shadow_clock++ + static_cast<std::uint32_t>(settings.shadow_phase)) % interval != 0) return;
  // A shadow begins afresh when none runs, or when it has lived its life
  // without ending lower than the warm solution (one that did, and was not
  // taken because adopt_shadow is off, stays: it is the reference).
  if (shadow_age < 0 || (shadow_age >= settings.shadow_lifetime && !shadow_lower)) {
    if (shadow_resting > 0) {
      if (!shadow_should_wake(input, detail::shape_energy(*energy), result->converged)) {
        --shadow_resting;
        return;
      }
      shadow_resting = 0;
    }
    // A fresh start: the blend fitted with the frame's ridge, as a cold start.
    if (!fit_blend(input.handle_targets, settings.blend_ridge)) return;
    pin_x_blend(input.handle_targets);
    std::copy(x_blend.begin(), x_blend.end(), x_shadow.begin());
    std::copy(alpha_blend.begin(), alpha_blend.end(), alpha_shadow.begin());
    shadow_age = 0;
    shadow_damping = std::max(settings.initial_damping, settings.min_damping);
  } else {
    // The running shadow follows the targets. Its frozen vertices are where
    // its start put them (pin_x_blend: x's), and only a reset moves x's,
    // which also ends the shadow.
    for (std::size_t h = 0; h < hard.size(); ++h)
      x_shadow[static_cast<std::size_t>(hard[h])] = input.handle_targets[h];
  }
  // Its iterations run on (x, α) like the warm ones: swap it in and out
  // (vector swaps, no copies), with its own α as the regulariser's centre.
  std::copy(alpha_shadow.begin(), alpha_shadow.end(), alpha_shadow_centre.begin());
  params.alpha_prev = alpha_shadow_centre;
  std::swap(x, x_shadow);
  std::swap(alpha, alpha_shadow);
  // Its damping carries over from frame to frame, as in one solve spread
  // over frames: ν falls tenfold per full step to min_damping, and only then
  // do the smoothest modes move. A shadow that began each frame at
  // initial_damping stalled beside the warm one (gallop: 96 where a cold
  // solve, at its 17th iteration, drops to 0.3).
  detail::EnergyBreakdown shadow_energy{};
  std::int32_t iterations = 0;
  iterate(params, settings, settings.shadow_iterations, &shadow_damping, &shadow_energy, &iterations,
          &result->timings, {});
  std::swap(x, x_shadow);
  std::swap(alpha, alpha_shadow);
  ++shadow_age;
  result->shadow_iterations = iterations;

  const double fresh = detail::shape_energy(shadow_energy);
  const double warm = detail::shape_energy(*energy);
  if (!std::isfinite(fresh)) {
    shadow_age = -1;
    return;
  }
  result->reference_energy = fresh;
  shadow_lower = fresh < kTakeShadow * warm;
  // The tiny absolute term keeps two converged trajectories at rounding
  // level from raising the flag.
  const double tiny = 1e-12;
  result->far_above_reference = warm > kFarAboveReference * fresh + tiny;
  if (settings.adopt_shadow && fresh < kTakeShadow * warm - tiny) {
    std::swap(x, x_shadow);
    std::swap(alpha, alpha_shadow);
    *energy = shadow_energy;
    result->took_shadow = true;
    has_previous = false;  // the motion so far was the other trajectory's
    shadow_age = -1;
  } else if (shadow_age >= 2 && std::abs(fresh - warm) <= 1e-3 * std::max(warm, tiny)) {
    // It has joined the warm trajectory: begin a fresh one next time, or
    // after a rest (SolveSettings::shadow_rest).
    shadow_age = -1;
    // It rests only where a rest is safe: on a converged warm solution, or
    // in motion with the two poses one (shadow_should_wake ends a rest when
    // the targets stop before the warm solve has converged).
    const bool held = largest_handle_move(input) <= kHeldMove;
    if (settings.shadow_rest > 0 && (held ? result->converged : shadow_pose_agrees())) {
      shadow_resting = settings.shadow_rest;
      shadow_join_energy = warm;
      shadow_rest_held = held;
    }
  }
}

double Solver::Impl::largest_handle_move(const SolveInput& input) const {
  // handle_start: where each hard handle was before this solve moved it.
  double largest = 0.0;
  for (std::size_t h = 0; h < hard.size(); ++h)
    largest = std::max(largest, (input.handle_targets[h] - handle_start[h]).norm());
  return largest / model->bbox_diagonal();
}

bool Solver::Impl::shadow_pose_agrees() const {
  const double far = kJoinedPose * model->bbox_diagonal();
  for (std::size_t v = 0; v < x.size(); ++v)
    if (!((x[v] - x_shadow[v]).norm() <= far)) return false;
  return true;
}

bool Solver::Impl::shadow_should_wake(const SolveInput& input, double warm_energy, bool converged) const {
  const double move = largest_handle_move(input);
  const bool held = move <= kHeldMove;
  // A rest holds while the frames are like the one that earned it: a rest
  // begun on held targets ends when they move (an idle character setting
  // off), one begun in motion when they stop before the warm solve has
  // converged (where a warm solve settles in a wrong valley, issue 22).
  if (held != shadow_rest_held && !(held && converged)) return true;
  if (!(move <= SolveSettings::kShadowWakeMove)) return true;  // a cut, a teleport (or NaN)
  return !(warm_energy <= SolveSettings::kShadowWakeRise * shadow_join_energy + 1e-12);
}

}  // namespace shellik

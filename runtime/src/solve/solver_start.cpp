// Where a solve starts (solver_impl.h): the linear blends of the examples
// fitted to the targets, the per-frame restart test that weighs them against
// the warm start, and the opt-in motion prediction.
#include <algorithm>
#include <cmath>

#include "solve/solver_impl.h"

namespace shellik {
namespace {

bool all_finite(std::span<const Vec3> v) {
  return std::all_of(v.begin(), v.end(), [](const Vec3& p) { return p.allFinite(); });
}

}  // namespace

using detail::Clock;
using detail::ms_since;

bool Solver::Impl::fit_weights(std::span<const Vec3> targets, double ridge) {
  const ShellModel& m = *model;
  const auto rest = m.rest_positions();
  for (std::size_t j = 0; j < hard.size(); ++j)
    fit_residual.segment<3>(3 * static_cast<Eigen::Index>(j)) = targets[j] - rest[static_cast<std::size_t>(hard[j])];
  // min ‖A α − b‖² + (ridge · scale)² ‖α‖²: examples the handles cannot tell
  // apart stay small instead of cancelling each other out.
  const double r = ridge * std::max(fit_scale, 1e-12);
  fit_normal.noalias() = fit_offsets.transpose() * fit_offsets;
  fit_normal.diagonal().array() += r * r;
  fit_rhs.noalias() = fit_offsets.transpose() * fit_residual;
  fit_llt->compute(fit_normal);
  if (fit_llt->info() != Eigen::Success) return false;
  fit_alpha = fit_rhs;
  fit_llt->solveInPlace(fit_alpha);
  if (!fit_alpha.allFinite()) return false;
  // With regions every region starts at the global fit: a few handles leave
  // R · k weights underdetermined, and the solve moves them from there.
  const auto k = static_cast<std::size_t>(fit_alpha.size());
  for (std::size_t i = 0; i < alpha_blend.size(); ++i) alpha_blend[i] = fit_alpha[static_cast<Eigen::Index>(i % k)];
  return true;
}

bool Solver::Impl::fit_blend(std::span<const Vec3> targets, double ridge) {
  if (!fit_weights(targets, ridge)) return false;
  blend_onto(model->rest_positions(), alpha_blend, x_blend);
  return all_finite(x_blend);
}

double Solver::Impl::fit_misfit() const {
  double worst = 0.0;
  for (Eigen::Index j = 0; j + 2 < fit_offsets.rows(); j += 3) {
    Vec3 miss = -fit_residual.segment<3>(j);
    for (Eigen::Index i = 0; i < fit_offsets.cols(); ++i) miss += fit_alpha[i] * fit_offsets.block<3, 1>(j, i);
    worst = std::max(worst, miss.norm());
  }
  return worst;
}

void Solver::Impl::blend_onto(std::span<const Vec3> base, std::span<const double> weights,
                              std::span<Vec3> out) const {
  const ShellModel& m = *model;
  const auto rest = m.rest_positions();
  if (m.region_count() > 1 && weights.size() == static_cast<std::size_t>(m.weight_count())) {
    // Per region: each vertex blends with its own α_v = Σ_r w_r(v) A_r.
    const auto k = static_cast<std::size_t>(m.example_count());
    for (std::size_t v = 0; v < out.size(); ++v) {
      m.vertex_alpha(static_cast<std::int32_t>(v), weights, vertex_alpha.data());
      Vec3 p = base[v];
      for (std::size_t i = 0; i < k; ++i)
        p += vertex_alpha[i] * (m.example_positions(static_cast<std::int32_t>(i))[v] - rest[v]);
      out[v] = p;
    }
    return;
  }
  for (std::size_t v = 0; v < out.size(); ++v) {
    Vec3 p = base[v];
    for (std::size_t i = 0; i < weights.size(); ++i)
      p += weights[i] * (m.example_positions(static_cast<std::int32_t>(i))[v] - rest[v]);
    out[v] = p;
  }
}

void Solver::Impl::pin_x_blend(std::span<const Vec3> targets) {
  for (std::size_t h = 0; h < hard.size(); ++h) x_blend[static_cast<std::size_t>(hard[h])] = targets[h];
  for (std::int32_t v : frozen) x_blend[static_cast<std::size_t>(v)] = x[static_cast<std::size_t>(v)];
}

void Solver::Impl::choose_start(const SolveInput& input, const SolveSettings& settings, bool alpha_path,
                                const detail::EnergyParams& params, SolveResult* result) {
  const ShellModel& m = *model;
  result->blend_energy = -1.0;
  if (!settings.restart_from_blend) return;
  if (equations.solves_alpha() && !hard.empty()) {
    // Example-driven mode with hard handles: the warm start against the
    // blends fitted to this solve's targets, all with the handles on their
    // targets; the solve starts from the lowest energy. A warm start that
    // slid into a valley far from the examples (issue 12) comes back as soon
    // as the fitted blend beats it. The comparison leaves out the α
    // regulariser, whose centre is the warm start's own α (ρ = 0 here).
    x_trial = x;
    for (std::size_t h = 0; h < hard.size(); ++h) x_trial[static_cast<std::size_t>(hard[h])] = input.handle_targets[h];
    double best = equations.evaluate(x_trial, alpha, params).total();
    bool from_warm = true;  // else x_expanded, alpha_expanded hold the chosen start
    auto consider = [&](bool is_blend) {
      pin_x_blend(input.handle_targets);
      const double e = equations.evaluate(x_blend, alpha_blend, params).total();
      if (!std::isfinite(e)) return;
      if (is_blend && (result->blend_energy < 0.0 || e < result->blend_energy)) result->blend_energy = e;
      if (!(best <= e)) {
        best = e;
        std::swap(x_expanded, x_blend);  // every candidate rewrites all of x_blend
        alpha_expanded = alpha_blend;    // same size: no allocation
        from_warm = false;
        result->restarted = is_blend;
      }
    };
    // Two fits: the ridge's, which keeps examples the handles cannot tell
    // apart small, and one 10⁴ times weaker, exact to 1e-8 when the targets are
    // an example's own handles (that example then has zero energy).
    for (const double ridge : {settings.blend_ridge, 1e-4 * settings.blend_ridge}) {
      if (!fit_weights(input.handle_targets, ridge)) continue;
      // The weak ridge is there for blends that meet the handles (an
      // example's own targets, or a blend of them): any other such fit is
      // the strong ridge's with wilder weights, not worth two evaluations.
      if (ridge < settings.blend_ridge && !(fit_misfit() <= 1e-6 * m.bbox_diagonal())) continue;
      blend_onto(m.rest_positions(), alpha_blend, x_blend);
      if (!all_finite(x_blend)) continue;
      consider(true);
      // Not in the dynamic mode (on a model with mass anywhere: painted 0
      // everywhere it is the quasi-static solve, bit for bit): the carried
      // start would move every vertex once a frame, outside the motion (a
      // frame of N internal steps would then not be N frames), and where the
      // body coasts to is the start that mode needs (x̂, solver_dynamics.cpp).
      if (!settings.carry_warm_start || (settings.dynamics.mass > 0.0 && has_inertia)) continue;
      // The warm start carried along by the fitted blend: x + B(α_fit) − B(α),
      // the last solve's nonlinear correction of its blend kept on the new
      // one. The warm start alone has its handles jump while the limbs stay
      // (thin legs then fold on the way, issue 12); the blend alone loses
      // the correction.
      if (m.region_count() == 1) {
        for (std::size_t i = 0; i < alpha.size(); ++i) fit_alpha[static_cast<Eigen::Index>(i)] -= alpha[i];
        blend_onto(x, std::span<const double>(fit_alpha.data(), alpha.size()), x_blend);
      } else {
        for (std::size_t p = 0; p < alpha.size(); ++p) alpha_scratch[p] = alpha_blend[p] - alpha[p];
        blend_onto(x, alpha_scratch, x_blend);
      }
      consider(false);
    }
    if (!from_warm) {
      std::swap(x, x_expanded);
      alpha = alpha_expanded;
      has_previous = false;
    }
  } else if (alpha_path) {
    // The same test with α given: the warm start against the examples' own
    // blend at the requested weights. At α = e_i that blend is example i
    // (zero energy), so asking for an example gives it from any state; in
    // between, the nonlinear solve starts from whichever is lower.
    x_trial = x;
    for (std::size_t h = 0; h < hard.size(); ++h) x_trial[static_cast<std::size_t>(hard[h])] = input.handle_targets[h];
    const double warm = equations.evaluate(x_trial, input.alpha, params).total();
    blend_onto(m.rest_positions(), input.alpha, x_blend);
    pin_x_blend(input.handle_targets);
    const double e = equations.evaluate(x_blend, input.alpha, params).total();
    if (std::isfinite(e)) {
      result->blend_energy = e;
      if (!(warm <= e)) {
        std::swap(x, x_blend);
        std::copy(input.alpha.begin(), input.alpha.end(), alpha.begin());
        has_previous = false;
        result->restarted = true;
      }
    }
  }
}

double Solver::Impl::motion_agreement(const SolveInput& input, bool alpha_path) {
  // γ = <d_now, d_last> / |d_last|², clamped to [0, 1]: how much of the last
  // solve's motion this one continues. d: the hard handles' moves (over the
  // bbox diagonal, to be dimensionless like α) and, with α given, the weights'
  // changes. Steady motion gives γ ≈ 1, a stop or a reversal 0.
  const double scale = 1.0 / std::max(model->bbox_diagonal(), 1e-300);
  double along = 0.0, last = 0.0;
  for (std::size_t h = 0; h < hard.size(); ++h) {
    const Vec3 now = scale * (input.handle_targets[h] - handle_start[h]);
    const Vec3 before = scale * handle_motion[h];
    along += now.dot(before);
    last += before.squaredNorm();
  }
  if (alpha_path)
    for (std::size_t i = 0; i < alpha.size(); ++i) {
      along += (input.alpha[i] - alpha[i]) * alpha_motion[i];
      last += alpha_motion[i] * alpha_motion[i];
    }
  const double gamma = last > 0.0 ? along / last : 0.0;
  return std::isfinite(gamma) ? std::clamp(gamma, 0.0, 1.0) : 0.0;
}

void Solver::Impl::predict_motion(double gamma, const detail::EnergyParams& params, SolveTimings* timings) {
  // x: the last solution, its handles already at this solve's (first
  // substep's) targets. Every free vertex moves on by γ times its motion in
  // the last solve; frozen vertices and hard handles stay. The prediction is
  // kept only if it starts lower than x itself: unchecked, one bad frame's
  // large motion is extrapolated into a worse start, and so on (the coarse
  // lion reached energies of 1e9 that way with γ halved).
  const auto start = Clock::now();
  for (std::size_t v = 0; v < x.size(); ++v) x_expanded[v] = x[v] + gamma * (x[v] - x_previous[v]);
  for (std::int32_t v : hard) x_expanded[static_cast<std::size_t>(v)] = x[static_cast<std::size_t>(v)];
  for (std::int32_t v : frozen) x_expanded[static_cast<std::size_t>(v)] = x[static_cast<std::size_t>(v)];
  x_previous = x;  // this solve's start, for the next prediction (same size: no allocation)
  const double predicted = equations.evaluate(x_expanded, alpha, params).total();
  if (std::isfinite(predicted) && predicted < equations.evaluate(x, alpha, params).total()) std::swap(x, x_expanded);
  timings->line_search_ms += ms_since(start);
}

}  // namespace shellik

// Gauss–Newton iterations of a solve (solver_impl.h): the damped step (a fresh
// factor, or CG preconditioned by a lagged one), the Armijo line search and
// its expansion, and the stopping tests.
#include <algorithm>
#include <cmath>

#include "solve/solver_impl.h"

namespace shellik {

using detail::Clock;
using detail::ms_since;

bool Solver::Impl::factorize(double damping, SolveTimings* timings) {
  const auto start = Clock::now();
  equations.damping_shift(damping, shift);
  bool ok;
  if (cholmod) {
    ok = cholmod->factorize(equations, shift);
  } else if (linear_solver != LinearSolver::kSimplicialLDLT) {
    ok = block_cholesky.factorize(equations.blocks(), equations.border_cols(),
                                  equations.border_diag(), shift);
  } else {
    SparseReference& r = *sparse;
    equations.fill_scalar_values(&r.scalar_matrix);
    double* values = r.scalar_matrix.valuePtr();
    for (std::size_t i = 0; i < r.scalar_diag_pos.size(); ++i)
      values[r.scalar_diag_pos[i]] += shift[static_cast<Eigen::Index>(i)];
    r.ldlt.factorize(r.scalar_matrix);
    ok = r.ldlt.info() == Eigen::Success && (r.ldlt.vectorD().array() > 0.0).all();
  }
  timings->factorization_ms += ms_since(start);
  ++timings->factorizations;
  factor_age = ok ? 0 : -1;
  return ok;
}

bool Solver::Impl::lagged_step(double damping, const SolveSettings& settings, SolveTimings* timings) {
  // Preconditioned CG on the current damped system, preconditioned by the
  // factor of an earlier one; starts from the preconditioned right-hand side.
  const auto start = Clock::now();
  equations.damping_shift(damping, shift);
  cg_r = -equations.gradient();
  const double target = settings.cg_tolerance * cg_r.norm();
  step.setZero();
  bool converged = cg_r.norm() <= target;
  cg_z = cg_r;
  block_cholesky.solve(cg_z);
  cg_p = cg_z;
  double rz = cg_r.dot(cg_z);
  for (std::int32_t it = 0; it < settings.max_cg_iterations && !converged; ++it) {
    equations.multiply(shift, cg_p, cg_ap);
    const double curvature = cg_p.dot(cg_ap);
    if (!(curvature > 0.0)) break;
    const double a = rz / curvature;
    step += a * cg_p;
    cg_r -= a * cg_ap;
    ++timings->cg_iterations;
    if (cg_r.norm() <= target) { converged = true; break; }
    cg_z = cg_r;
    block_cholesky.solve(cg_z);
    const double rz_next = cg_r.dot(cg_z);
    cg_p = cg_z + (rz_next / rz) * cg_p;
    rz = rz_next;
  }
  timings->back_substitution_ms += ms_since(start);
  return converged && step.allFinite();
}

bool Solver::Impl::compute_step(double damping, const SolveSettings& settings, SolveTimings* timings) {
  const bool may_lag = linear_solver != LinearSolver::kSimplicialLDLT && !cholmod && settings.refactor_interval > 1 &&
                       factor_age >= 0 && factor_age < settings.refactor_interval;
  if (may_lag && lagged_step(damping, settings, timings)) {
    ++factor_age;
    step_is_exact = false;
    return true;
  }
  step_is_exact = true;
  if (!factorize(damping, timings)) return false;
  solve_step(timings);
  ++factor_age;
  return step.allFinite();
}

void Solver::Impl::solve_step(SolveTimings* timings) {
  const auto start = Clock::now();
  step = -equations.gradient();
  if (cholmod) {
    cholmod->solve(step);
  } else if (linear_solver != LinearSolver::kSimplicialLDLT) {
    block_cholesky.solve(step);
  } else {
    step = sparse->ldlt.solve(step);
  }
  timings->back_substitution_ms += ms_since(start);
}

double Solver::Impl::expand_step(double slope, double energy, const detail::EnergyParams& params,
                                 std::int32_t max_expansions, detail::EnergyBreakdown* trial_energy) {
  // x_trial holds the full step (h = 1), already accepted. Along the step,
  // E(h) ≈ E(0) + 2·slope·h + c·h². The Gauss–Newton model has c = −slope,
  // its minimum at h = 1; fit c to the best point so far instead and try that
  // parabola's minimum, at most 4x further out each time. Returns the h kept.
  double best_h = 1.0;
  for (std::int32_t k = 0; k < max_expansions; ++k) {
    const double c = (trial_energy->total() - energy - 2.0 * slope * best_h) / (best_h * best_h);
    const double h_next = c > 0.0 ? std::min(-slope / c, 4.0 * best_h) : 4.0 * best_h;
    // Only worth an energy evaluation if it goes well beyond the current point
    // (the Gauss–Newton model is right when the parabola's minimum is near 1).
    if (!(h_next >= 1.5 * best_h)) break;
    equations.apply_step(step, h_next, x, alpha, &x_expanded, &alpha_expanded);
    const detail::EnergyBreakdown e = equations.evaluate(x_expanded, alpha_expanded, params);
    if (!(e.total() < trial_energy->total())) break;
    *trial_energy = e;
    best_h = h_next;
    std::swap(x_trial, x_expanded);
    std::swap(alpha_trial, alpha_expanded);
  }
  return best_h;
}

double Solver::Impl::line_search(double slope, const detail::EnergyBreakdown& energy,
                                 const detail::EnergyParams& params, detail::EnergyBreakdown* trial_energy) {
  double h = 1.0;
  for (int halving = 0; halving < 10; ++halving, h *= 0.5) {
    equations.apply_step(step, h, x, alpha, &x_trial, &alpha_trial);
    *trial_energy = equations.evaluate(x_trial, alpha_trial, params);
    // Armijo test on E = rᵀr, whose directional derivative is 2·slope.
    if (std::isfinite(trial_energy->total()) && trial_energy->total() <= energy.total() + 1e-4 * 2.0 * h * slope &&
        trial_energy->total() < energy.total())
      return h;
  }
  return 0.0;
}

detail::IterationRun Solver::Impl::iterate(const detail::EnergyParams& params, const SolveSettings& settings,
                                           std::int32_t max_iterations, double* damping,
                                           detail::EnergyBreakdown* energy, std::int32_t* iterations,
                                           SolveTimings* timings, std::span<double> trace) {
  detail::IterationRun run;
  const double step_limit = settings.step_tolerance * model->bbox_diagonal();
  detail::EnergyBreakdown trial_energy{};
  std::int32_t accepted_steps = 0;
  for (std::int32_t iter = 0; iter < max_iterations; ++iter) {
    // The time limit (SolveSettings::time_limit_ms): checked between
    // iterations only, so the first always runs.
    if (iter > 0 && has_deadline && Clock::now() >= deadline) {
      hit_deadline = true;
      break;
    }
    const auto assembly_start = Clock::now();
    *energy = equations.assemble(x, alpha, params);
    timings->assembly_ms += ms_since(assembly_start);
    if (iter == 0) run.first_energy = energy->total();
    if (energy->total() <= 1e-30) {
      run.converged = true;
      break;
    }

    // Gauss–Newton step with Levenberg–Marquardt damping; on failure (no
    // factorisation, or no decrease along the step) raise the damping.
    bool accepted = false, negligible = false;
    double step_max = 0.0;
    // 16 tenfold raises: from ν = 1e-8 up to 1e7, about the range 1e-3 … 1e8 had.
    for (int attempt = 0; attempt < 16 && !accepted; ++attempt) {
      if (!compute_step(*damping, settings, timings)) {
        *damping *= 10.0;
        continue;
      }
      // A full step below the tolerance: (x, α) is stationary, nothing to do.
      if (equations.max_position_step(step) < step_limit && equations.max_alpha_step(step) < settings.step_tolerance) {
        negligible = true;
        break;
      }
      const auto ls_start = Clock::now();
      const double slope = equations.gradient().dot(step);  // half the directional derivative
      double h = line_search(slope, *energy, params, &trial_energy);
      accepted = h > 0.0;
      // A lagged CG step is only a rough solve (cg_tolerance): the fit below
      // assumes a Gauss–Newton direction, and stretching a rough one would
      // amplify its error as well.
      if (accepted && h == 1.0 && step_is_exact && settings.max_step_expansions > 0)
        h = expand_step(slope, energy->total(), params, settings.max_step_expansions, &trial_energy);
      timings->line_search_ms += ms_since(ls_start);
      if (!accepted) {
        *damping *= 10.0;
        continue;
      }
      step_max = h * equations.max_position_step(step);
      // Tenfold down after a full step (Marquardt's rule), not threefold: ν
      // starts at 1e-8 of diag(JᵀJ) while a large mesh's smoothest modes
      // have curvatures near 1e-11, and at a third per step the first six
      // steps barely moved along them (elephant: 18 iterations, now 14;
      // from the hierarchy's start 31, now 23). One-iteration frames use
      // initial_damping only and do not change (docs/DECISIONS.md).
      *damping = h >= 1.0 ? std::max(*damping / 10.0, settings.min_damping) : *damping * 2.0;
    }
    ++*iterations;
    if (negligible) {
      run.converged = true;
      break;
    }
    if (!accepted) {  // no descent even when heavily damped
      run.stalled = true;
      break;
    }
    ++accepted_steps;
    const detail::EnergyBreakdown old_energy = *energy;
    std::swap(x, x_trial);
    std::swap(alpha, alpha_trial);
    *energy = trial_energy;
    if (*iterations <= static_cast<std::int32_t>(trace.size()))
      trace[static_cast<std::size_t>(*iterations - 1)] = energy->total();
    // Stopping tests: the energy barely fell, or the step was tiny.
    if (old_energy.total() - energy->total() < settings.energy_tolerance * old_energy.total() ||
        step_max < step_limit) {
      run.converged = true;
      break;
    }
  }
  // After an accepted step `energy` is already that of (x, α); a run that
  // took no step and did not converge evaluates it (as the line search does).
  if (!run.converged && accepted_steps == 0) *energy = equations.evaluate(x, alpha, params);
  return run;
}

}  // namespace shellik

#include "shellik/solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include <Eigen/Cholesky>
#include <Eigen/SparseCholesky>

#include "block_cholesky.h"
#include "block_ordering.h"
#include "normal_equations.h"
#include "shellik/allocator.h"

namespace shellik {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

bool all_finite(std::span<const Vec3> v) {
  return std::all_of(v.begin(), v.end(), [](const Vec3& p) { return p.allFinite(); });
}
bool all_finite(std::span<const double> v) {
  return std::all_of(v.begin(), v.end(), [](double a) { return std::isfinite(a); });
}

Status check_settings(const SolveSettings& s) {
  const double values[] = {s.stretch_stiffness, s.bend_stiffness, s.alpha_regularization,
                           s.energy_tolerance, s.step_tolerance, s.initial_damping, s.min_damping,
                           s.placement_anchor, s.interpolation_anchor, s.blend_ridge};
  for (double v : values)
    if (!std::isfinite(v) || v < 0.0)
      return Status::error(ErrorCode::kInvalidArgument,
                           "solve settings: every stiffness, tolerance and damping must be finite "
                           "and >= 0 (got %g)", v);
  if (s.stretch_stiffness + s.bend_stiffness <= 0.0)
    return Status::error(ErrorCode::kInvalidArgument, "solve settings: λ and μ are both zero");
  if (s.max_iterations < 0 || s.substeps < 1 || s.refactor_interval < 1 || s.max_cg_iterations < 0 ||
      s.max_step_expansions < 0 || !std::isfinite(s.cg_tolerance) || s.cg_tolerance <= 0.0)
    return Status::error(ErrorCode::kInvalidArgument,
                         "solve settings: max_iterations %d must be >= 0, substeps %d and "
                         "refactor_interval %d >= 1, max_cg_iterations %d and max_step_expansions %d "
                         ">= 0, cg_tolerance %g > 0",
                         s.max_iterations, s.substeps, s.refactor_interval, s.max_cg_iterations,
                         s.max_step_expansions, s.cg_tolerance);
  return Status::ok_status();
}

}  // namespace

struct Solver::Impl : AllocatedObject {
  const ShellModel* model = nullptr;
  LinearSolver linear_solver = LinearSolver::kBlockCholesky;
  Vector<std::int32_t> hard, frozen, soft;
  detail::NormalEquations equations;
  detail::BlockCholesky block_cholesky;
  // Reference path: the same system as one scalar sparse matrix (upper triangle).
  // Made only for LinearSolver::kSimplicialLDLT: Eigen's sparse types
  // allocate on Eigen's own heap even when empty (allocator.h).
  struct SparseReference : AllocatedObject {
    Eigen::SparseMatrix<double> scalar_matrix;
    Vector<std::int32_t> scalar_diag_pos;
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Upper> ldlt;
  };
  std::unique_ptr<SparseReference> sparse;

  // x_expanded: the line search's extra trial point (expand_step), and the
  // motion prediction's candidate. x_previous: the positions the last solve
  // started from (the solution before it), valid while has_previous (the last
  // solve asked for the prediction, and no reset came since).
  Vector<Vec3> x, x_trial, x_expanded, x_previous;
  bool has_previous = false;
  Vector<double> alpha, alpha_trial, alpha_expanded, alpha_prev;
  Vector<Vec3> handle_start;
  // What drove the last solve: each hard handle's move and, in fixed-α mode,
  // each weight's change (the motion prediction compares this solve's with them).
  Vector<Vec3> handle_motion;
  Vector<double> alpha_motion;
  detail::DenseVector step, shift;
  // Lagged factorisation: iterations since the factor was made (-1: none yet)
  // and the conjugate-gradient work vectors.
  std::int32_t factor_age = -1;
  // The last step solved the damped system exactly (a fresh factor), not by
  // the lagged CG: only such steps are expanded (expand_step).
  bool step_is_exact = true;
  detail::DenseVector cg_r, cg_z, cg_p, cg_ap;
  // The fitted blend (example-driven mode with hard handles): the linear
  // blend of the examples, in their common frame, whose handle vertices best
  // match the targets (ridge-regularised least squares, k unknowns). Work
  // space allocated in create(), so the per-frame restart test allocates nothing.
  detail::DenseMatrix fit_offsets;  // 3h x k: the examples' handle offsets X_i − rest
  detail::DenseMatrix fit_normal;   // k x k, factored in place by fit_llt
  detail::DenseVector fit_rhs, fit_alpha, fit_residual;
  // In place over fit_normal (allocates nothing). The ridge keeps the normal
  // matrix positive definite, so the LLT needs no pivoting.
  std::optional<Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>>> fit_llt;
  double fit_scale = 0.0;       // ‖fit_offsets‖ / √k, the ridge's unit
  Vector<Vec3> x_blend;
  Vector<double> alpha_blend;
  // The reach bound (kMaxTargetDiagonals): the rest bounding box's centre.
  Vec3 rest_centre = Vec3::Zero();
  double reach_diagonals(const Vec3& p) const { return (p - rest_centre).norm() / model->bbox_diagonal(); }

  // The fit into alpha_blend (and fit_alpha), then its blend into x_blend.
  // fit_misfit: the fit's largest handle miss |A α − b| (no blend needed).
  bool fit_weights(std::span<const Vec3> targets, double ridge);
  bool fit_blend(std::span<const Vec3> targets, double ridge);
  double fit_misfit() const;
  // out = base + Σ w_i (X_i − rest): with base = rest, the examples' linear
  // blend in their common frame; with base = x, x moved by the blend's change.
  void blend_onto(std::span<const Vec3> base, std::span<const double> weights, std::span<Vec3> out) const;
  // Handles on `targets`, frozen vertices where x has them: a candidate start.
  void pin_x_blend(std::span<const Vec3> targets);

  bool factorize(double damping, SolveTimings* timings);
  void solve_step(SolveTimings* timings);
  bool lagged_step(double damping, const SolveSettings& settings, SolveTimings* timings);
  bool compute_step(double damping, const SolveSettings& settings, SolveTimings* timings);
  double expand_step(double slope, double energy, const detail::EnergyParams& params,
                     std::int32_t max_expansions, detail::EnergyBreakdown* trial_energy);
  double motion_agreement(const SolveInput& input, bool alpha_path);
  void predict_motion(double gamma, const detail::EnergyParams& params, SolveTimings* timings);
  SolveResult run(const SolveInput& input, const SolveSettings& settings);
};

Solver::Solver(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Solver::~Solver() = default;

Status Solver::plan_elimination_order(const ShellModel& model, std::span<const std::int32_t> fixed_vertices,
                                      std::vector<std::int32_t>* old_of_new) {
  if (old_of_new == nullptr) return Status::error(ErrorCode::kInvalidArgument, "elimination order: output is null");
  const std::int32_t n = model.vertex_count();
  Vector<std::uint8_t> fixed(static_cast<std::size_t>(n), 0);
  for (std::size_t i = 0; i < fixed_vertices.size(); ++i) {
    const std::int32_t v = fixed_vertices[i];
    if (v < 0 || v >= n)
      return Status::error(ErrorCode::kIndexOutOfRange, "elimination order: fixed vertex %zu is %d, the model has %d",
                           i, v, n);
    fixed[static_cast<std::size_t>(v)] = 1;  // repeats are harmless
  }
  detail::NormalEquations eq;
  eq.build(model, fixed, {}, /*solve_alpha=*/false);
  old_of_new->clear();
  old_of_new->reserve(static_cast<std::size_t>(n));
  if (eq.pattern().block_count > 0) {
    // Blocks back to vertices: the free vertices in block order.
    Vector<std::int32_t> vertex_of_block;
    for (std::int32_t v = 0; v < n; ++v)
      if (eq.free_index()[static_cast<std::size_t>(v)] >= 0) vertex_of_block.push_back(v);
    const detail::OrderingChoice choice = detail::choose_fill_reducing_order(eq.pattern());
    for (std::int32_t b : choice.old_of_new) old_of_new->push_back(vertex_of_block[static_cast<std::size_t>(b)]);
  }
  for (std::int32_t v = 0; v < n; ++v)
    if (fixed[static_cast<std::size_t>(v)] != 0) old_of_new->push_back(v);
  return Status::ok_status();
}

Status Solver::create(const ShellModel& model, const SolverConfig& config,
                      std::unique_ptr<Solver>* out) {
  try {
    return create_checked(model, config, out);
  } catch (const std::bad_alloc&) {
    return Status::error(ErrorCode::kOutOfMemory, "solver: out of memory (the allocator returned no block)");
  }
}

Status Solver::create_checked(const ShellModel& model, const SolverConfig& config,
                              std::unique_ptr<Solver>* out) {
  if (out == nullptr) return Status::error(ErrorCode::kInvalidArgument, "output solver is null");
  if (model.vertex_count() == 0)
    return Status::error(ErrorCode::kEmptyMesh, "the shell model is empty (not built?)");
  const std::int32_t n = model.vertex_count();
  Vector<std::uint8_t> role(static_cast<std::size_t>(n), 0);
  auto mark = [&](std::span<const std::int32_t> list, std::uint8_t value, const char* what) {
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::int32_t v = list[i];
      if (v < 0 || v >= n)
        return Status::error(ErrorCode::kIndexOutOfRange,
                             "%s %zu names vertex %d, but the model has %d vertices", what, i, v, n);
      if (role[static_cast<std::size_t>(v)] != 0)
        return Status::error(ErrorCode::kInvalidArgument,
                             "%s %zu: vertex %d is listed twice among the handles, frozen and "
                             "soft vertices", what, i, v);
      role[static_cast<std::size_t>(v)] = value;
    }
    return Status::ok_status();
  };
  if (Status s = mark(config.hard_handles, 1, "hard handle"); !s.ok()) return s;
  if (Status s = mark(config.frozen, 2, "frozen vertex"); !s.ok()) return s;
  if (Status s = mark(config.soft_handles, 3, "soft handle"); !s.ok()) return s;
  if (config.linear_solver != LinearSolver::kBlockCholesky && config.linear_solver != LinearSolver::kSimplicialLDLT &&
      config.linear_solver != LinearSolver::kBlockCholeskyPortable)
    return Status::error(ErrorCode::kInvalidArgument, "linear solver %d is not one of LinearSolver's values",
                         static_cast<int>(config.linear_solver));
  if (!config.elimination_order.empty()) {
    if (config.elimination_order.size() != static_cast<std::size_t>(n))
      return Status::error(ErrorCode::kInvalidArgument, "elimination order has %zu entries, but the model has %d vertices",
                           config.elimination_order.size(), n);
    Vector<std::uint8_t> seen(static_cast<std::size_t>(n), 0);
    for (std::size_t i = 0; i < config.elimination_order.size(); ++i) {
      const std::int32_t v = config.elimination_order[i];
      if (v < 0 || v >= n || seen[static_cast<std::size_t>(v)] != 0)
        return Status::error(ErrorCode::kInvalidArgument,
                             "elimination order entry %zu names vertex %d: not a permutation of the %d vertices", i, v, n);
      seen[static_cast<std::size_t>(v)] = 1;
    }
  }
  if (config.solve_alpha && model.example_count() == 0)
    return Status::error(ErrorCode::kInvalidArgument,
                         "solve_alpha needs example poses, and the model has none");

  auto impl = std::make_unique<Impl>();
  impl->model = &model;
  impl->linear_solver = config.linear_solver;
  impl->hard.assign(config.hard_handles.begin(), config.hard_handles.end());
  impl->frozen.assign(config.frozen.begin(), config.frozen.end());
  impl->soft.assign(config.soft_handles.begin(), config.soft_handles.end());
  Vector<std::uint8_t> fixed(static_cast<std::size_t>(n), 0);
  for (std::int32_t v : impl->hard) fixed[static_cast<std::size_t>(v)] = 1;
  for (std::int32_t v : impl->frozen) fixed[static_cast<std::size_t>(v)] = 1;
  // kBlockCholeskyPortable: portable kernels in the assembly too, so that
  // nothing the solve computes depends on the CPU.
  const detail::BlockKernels* kernels = detail::find_block_kernels(
      config.linear_solver == LinearSolver::kBlockCholeskyPortable ? detail::KernelIsa::kPortable
                                                                   : detail::KernelIsa::kBest);
  impl->equations.build(model, fixed, impl->soft, config.solve_alpha, kernels);
  if (impl->equations.unknown_count() == 0)
    return Status::error(ErrorCode::kInvalidArgument,
                         "every vertex is a handle or frozen and α is fixed: nothing to solve");

  detail::NormalEquations& eq = impl->equations;
  if (config.linear_solver != LinearSolver::kSimplicialLDLT) {
    // The given order restricted to the free vertices, in block numbers.
    Vector<std::int32_t> order;
    order.reserve(static_cast<std::size_t>(eq.pattern().block_count));
    for (std::int32_t v : config.elimination_order)
      if (const std::int32_t f = eq.free_index()[static_cast<std::size_t>(v)]; f >= 0) order.push_back(f);
    impl->block_cholesky.analyze(eq.pattern(), eq.border_size(), kernels, order);
  } else {
    impl->sparse = std::make_unique<Impl::SparseReference>();
    eq.build_scalar_pattern(&impl->sparse->scalar_matrix, &impl->sparse->scalar_diag_pos);
    impl->sparse->ldlt.analyzePattern(impl->sparse->scalar_matrix);
  }
  const auto k = static_cast<std::size_t>(model.example_count());
  impl->x.assign(model.rest_positions().begin(), model.rest_positions().end());
  impl->x_trial = impl->x;
  impl->x_expanded = impl->x;
  impl->x_previous = impl->x;
  impl->alpha.assign(k, 0.0);
  impl->alpha_trial = impl->alpha;
  impl->alpha_expanded = impl->alpha;
  impl->alpha_prev = impl->alpha;
  impl->handle_start.resize(impl->hard.size());
  impl->handle_motion.assign(impl->hard.size(), Vec3::Zero());
  impl->alpha_motion.assign(k, 0.0);
  impl->step.setZero(eq.unknown_count());
  impl->shift.setZero(eq.unknown_count());
  impl->cg_r.setZero(eq.unknown_count());
  impl->cg_z.setZero(eq.unknown_count());
  impl->cg_p.setZero(eq.unknown_count());
  impl->cg_ap.setZero(eq.unknown_count());
  const auto h = static_cast<Eigen::Index>(impl->hard.size());
  const auto kk = static_cast<Eigen::Index>(k);
  impl->fit_offsets.setZero(3 * h, kk);
  for (Eigen::Index j = 0; j < h; ++j) {
    const auto v = static_cast<std::size_t>(impl->hard[static_cast<std::size_t>(j)]);
    for (Eigen::Index i = 0; i < kk; ++i)
      impl->fit_offsets.block<3, 1>(3 * j, i) =
          model.example_positions(static_cast<std::int32_t>(i))[v] - model.rest_positions()[v];
  }
  impl->fit_scale = kk > 0 ? impl->fit_offsets.norm() / std::sqrt(static_cast<double>(kk)) : 0.0;
  impl->fit_normal.setIdentity(kk, kk);
  impl->fit_rhs.setZero(kk);
  impl->fit_alpha.setZero(kk);
  impl->fit_residual.setZero(3 * h);
  // Made once fit_normal has its storage (an identity: the LLT's status is set).
  impl->fit_llt.emplace(impl->fit_normal);
  impl->x_blend = impl->x;
  impl->alpha_blend = impl->alpha;
  Vec3 lo = impl->x.front(), hi = impl->x.front();
  for (const Vec3& p : impl->x) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  impl->rest_centre = 0.5 * (lo + hi);
  out->reset(new Solver(std::move(impl)));
  return Status::ok_status();
}

void Solver::reset() {
  impl_->x.assign(impl_->model->rest_positions().begin(), impl_->model->rest_positions().end());
  std::fill(impl_->alpha.begin(), impl_->alpha.end(), 0.0);
  impl_->has_previous = false;
}

Status Solver::reset(std::span<const Vec3> positions, std::span<const double> alpha) {
  if (positions.size() != impl_->x.size() || alpha.size() != impl_->alpha.size())
    return Status::error(ErrorCode::kInvalidArgument,
                         "reset: got %zu positions and %zu weights, expected %zu and %zu",
                         positions.size(), alpha.size(), impl_->x.size(), impl_->alpha.size());
  if (!all_finite(positions) || !all_finite(alpha))
    return Status::error(ErrorCode::kNonFiniteInput, "reset: non-finite position or weight");
  std::copy(positions.begin(), positions.end(), impl_->x.begin());
  std::copy(alpha.begin(), alpha.end(), impl_->alpha.begin());
  impl_->has_previous = false;
  return Status::ok_status();
}

Status Solver::reset_to_blend(std::span<const double> alpha) {
  Impl& m = *impl_;
  const ShellModel& model = *m.model;
  if (alpha.size() != m.alpha.size())
    return Status::error(ErrorCode::kInvalidArgument, "reset_to_blend: %zu weights for %zu examples",
                         alpha.size(), m.alpha.size());
  if (!all_finite(alpha)) return Status::error(ErrorCode::kNonFiniteInput, "reset_to_blend: non-finite weight");
  m.blend_onto(model.rest_positions(), alpha, m.x);
  std::copy(alpha.begin(), alpha.end(), m.alpha.begin());
  m.has_previous = false;
  return Status::ok_status();
}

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
  for (std::size_t i = 0; i < alpha_blend.size(); ++i) alpha_blend[i] = fit_alpha[static_cast<Eigen::Index>(i)];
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

Status Solver::reset_to_fitted_blend(std::span<const Vec3> handle_targets, double ridge) {
  Impl& m = *impl_;
  if (handle_targets.size() != m.hard.size())
    return Status::error(ErrorCode::kInvalidArgument, "reset_to_fitted_blend: %zu targets for %zu hard handles",
                         handle_targets.size(), m.hard.size());
  if (!all_finite(handle_targets) || !std::isfinite(ridge) || ridge < 0.0)
    return Status::error(ErrorCode::kNonFiniteInput, "reset_to_fitted_blend: non-finite target or ridge");
  if (m.alpha.empty() || m.hard.empty())
    return Status::error(ErrorCode::kInvalidArgument,
                         "reset_to_fitted_blend needs example poses and hard handles");
  if (!m.fit_blend(handle_targets, ridge))
    return Status::error(ErrorCode::kNumericalFailure, "reset_to_fitted_blend: the least-squares fit failed");
  m.x = m.x_blend;
  m.alpha = m.alpha_blend;
  m.has_previous = false;
  return Status::ok_status();
}

Status Solver::validate_settings(const SolveSettings& settings) { return check_settings(settings); }

double Solver::reach_diagonals(const Vec3& p) const { return impl_->reach_diagonals(p); }

std::span<const Vec3> Solver::positions() const { return impl_->x; }
std::span<const double> Solver::alpha() const { return impl_->alpha; }
const ShellModel& Solver::model() const { return *impl_->model; }

std::size_t Solver::memory_bytes() const {
  const Impl& m = *impl_;
  std::size_t bytes = sizeof(Impl) + m.equations.memory_bytes() + m.block_cholesky.memory_bytes();
  bytes += sizeof(Vec3) * (m.x.size() + m.x_trial.size() + m.x_expanded.size() + m.x_previous.size() +
                           m.handle_start.size() + m.handle_motion.size());
  bytes += sizeof(double) * (m.alpha.size() * 5 + static_cast<std::size_t>(m.step.size() + m.shift.size() + 4 * m.cg_r.size()));
  bytes += sizeof(std::int32_t) * (m.hard.size() + m.frozen.size() + m.soft.size());
  if (m.linear_solver == LinearSolver::kSimplicialLDLT) {
    const Impl::SparseReference& r = *m.sparse;
    bytes += sizeof(std::int32_t) * r.scalar_diag_pos.size();
    bytes += static_cast<std::size_t>(r.scalar_matrix.nonZeros()) * (sizeof(double) + sizeof(int)) +
             static_cast<std::size_t>(r.scalar_matrix.cols() + 1) * sizeof(int);
    bytes += static_cast<std::size_t>(r.ldlt.matrixL().nestedExpression().nonZeros()) *
             (sizeof(double) + sizeof(int));
  }
  return bytes;
}

bool Solver::Impl::factorize(double damping, SolveTimings* timings) {
  const auto start = Clock::now();
  equations.damping_shift(damping, shift);
  bool ok;
  if (linear_solver != LinearSolver::kSimplicialLDLT) {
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
  const bool may_lag = linear_solver != LinearSolver::kSimplicialLDLT && settings.refactor_interval > 1 &&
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
  if (linear_solver != LinearSolver::kSimplicialLDLT) {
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

SolveResult Solver::solve(const SolveInput& input, const SolveSettings& settings) {
  return impl_->run(input, settings);
}

SolveResult Solver::Impl::run(const SolveInput& input, const SolveSettings& settings) {
  SolveResult result;
  const ShellModel& m = *model;
  // Validate everything before touching the state: a rejected solve changes nothing.
  if (Status s = check_settings(settings); !s.ok()) { result.status = s; return result; }
  if (input.handle_targets.size() != hard.size()) {
    result.status = Status::error(ErrorCode::kInvalidArgument,
                                  "%zu handle targets given for %zu hard handles",
                                  input.handle_targets.size(), hard.size());
    return result;
  }
  if (!input.soft_targets.empty() &&
      (input.soft_targets.size() != soft.size() || input.soft_weights.size() != soft.size())) {
    result.status = Status::error(ErrorCode::kInvalidArgument,
                                  "%zu soft targets and %zu weights given for %zu soft handles",
                                  input.soft_targets.size(), input.soft_weights.size(), soft.size());
    return result;
  }
  if (!input.alpha.empty() && input.alpha.size() != alpha.size()) {
    result.status = Status::error(ErrorCode::kInvalidArgument,
                                  "%zu example weights given, the model has %zu examples",
                                  input.alpha.size(), alpha.size());
    return result;
  }
  for (std::size_t i = 0; i < input.handle_targets.size(); ++i)
    if (!input.handle_targets[i].allFinite()) {
      result.status = Status::error(ErrorCode::kNonFiniteInput,
                                    "handle target %zu (vertex %d) is not finite", i, hard[i]);
      return result;
    }
  if (!all_finite(input.soft_targets) || !all_finite(input.soft_weights) || !all_finite(input.alpha)) {
    result.status = Status::error(ErrorCode::kNonFiniteInput,
                                  "a soft target, soft weight or example weight is not finite");
    return result;
  }
  auto out_of_reach = [&](std::span<const Vec3> targets, std::span<const std::int32_t> vertices, const char* what) {
    for (std::size_t i = 0; i < targets.size(); ++i)
      if (const double d = reach_diagonals(targets[i]); !(d <= Solver::kMaxTargetDiagonals)) {
        result.status = Status::error(ErrorCode::kInvalidArgument,
                                      "%s target %zu (vertex %d) is %g bbox diagonals from the rest bounding box's "
                                      "centre; at most %g are allowed",
                                      what, i, vertices[i], d, Solver::kMaxTargetDiagonals);
        return true;
      }
    return false;
  };
  if (out_of_reach(input.handle_targets, hard, "handle") || out_of_reach(input.soft_targets, soft, "soft"))
    return result;
  for (double w : input.soft_weights)
    if (w < 0.0) {
      result.status = Status::error(ErrorCode::kInvalidArgument, "soft weight %g is negative", w);
      return result;
    }

  // Fixed-α mode: α moves to the requested weights along the substeps too.
  const bool alpha_path = !input.alpha.empty() && !equations.solves_alpha();
  if (!input.alpha.empty() && equations.solves_alpha())
    std::copy(input.alpha.begin(), input.alpha.end(), alpha.begin());
  detail::EnergyParams params;
  params.lambda = settings.stretch_stiffness;
  params.mu = settings.bend_stiffness;
  params.soft_targets = input.soft_targets;
  params.soft_weights = input.soft_weights;
  params.anchor = m.example_count() == 0       ? 0.0
                  : equations.solves_alpha() ? settings.placement_anchor
                                             : settings.interpolation_anchor;
  equations.set_stiffness(params);
  // Per-frame restart test (example-driven mode with hard handles): the warm
  // start against the blend fitted to this solve's targets, both with the
  // handles on their targets; the solve starts from the lower energy. A warm
  // start that slid into a valley far from the examples (issue 12) comes back
  // as soon as the fitted blend beats it. The comparison leaves out the α
  // regulariser, whose centre is the warm start's own α.
  alpha_prev = alpha;
  params.alpha_prev = alpha_prev;  // ρ = 0 here: the centre does not matter yet
  result.blend_energy = -1.0;
  if (settings.restart_from_blend && equations.solves_alpha() && !hard.empty()) {
    const auto start = Clock::now();
    x_trial = x;
    for (std::size_t h = 0; h < hard.size(); ++h) x_trial[static_cast<std::size_t>(hard[h])] = input.handle_targets[h];
    double best = equations.evaluate(x_trial, alpha, params).total();
    bool from_warm = true;  // else x_expanded, alpha_expanded hold the chosen start
    auto consider = [&](bool is_blend) {
      pin_x_blend(input.handle_targets);
      const double e = equations.evaluate(x_blend, alpha_blend, params).total();
      if (!std::isfinite(e)) return;
      if (is_blend && (result.blend_energy < 0.0 || e < result.blend_energy)) result.blend_energy = e;
      if (!(best <= e)) {
        best = e;
        std::swap(x_expanded, x_blend);  // every candidate rewrites all of x_blend
        alpha_expanded = alpha_blend;    // same size: no allocation
        from_warm = false;
        result.restarted = is_blend;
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
      if (!settings.carry_warm_start) continue;
      // The warm start carried along by the fitted blend: x + B(α_fit) − B(α),
      // the last solve's nonlinear correction of its blend kept on the new
      // one. The warm start alone has its handles jump while the limbs stay
      // (thin legs then fold on the way, issue 12); the blend alone loses
      // the correction.
      for (std::size_t i = 0; i < alpha.size(); ++i) fit_alpha[static_cast<Eigen::Index>(i)] -= alpha[i];
      blend_onto(x, std::span<const double>(fit_alpha.data(), alpha.size()), x_blend);
      consider(false);
    }
    if (!from_warm) {
      std::swap(x, x_expanded);
      alpha = alpha_expanded;
      has_previous = false;
    }
    result.timings.line_search_ms += ms_since(start);
  } else if (settings.restart_from_blend && alpha_path) {
    // The same test with α given: the warm start against the examples' own
    // blend at the requested weights. At α = e_i that blend is example i
    // (zero energy), so asking for an example gives it from any state; in
    // between, the nonlinear solve starts from whichever is lower.
    const auto start = Clock::now();
    x_trial = x;
    for (std::size_t h = 0; h < hard.size(); ++h) x_trial[static_cast<std::size_t>(hard[h])] = input.handle_targets[h];
    const double warm = equations.evaluate(x_trial, input.alpha, params).total();
    blend_onto(m.rest_positions(), input.alpha, x_blend);
    pin_x_blend(input.handle_targets);
    const double e = equations.evaluate(x_blend, input.alpha, params).total();
    if (std::isfinite(e)) {
      result.blend_energy = e;
      if (!(warm <= e)) {
        std::swap(x, x_blend);
        std::copy(input.alpha.begin(), input.alpha.end(), alpha.begin());
        has_previous = false;
        result.restarted = true;
      }
    }
    result.timings.line_search_ms += ms_since(start);
  }
  alpha_prev = alpha;
  params.rho = settings.alpha_regularization;
  params.alpha_prev = alpha_prev;
  equations.set_stiffness(params);

  for (std::size_t h = 0; h < hard.size(); ++h) handle_start[h] = x[static_cast<std::size_t>(hard[h])];
  // Motion prediction: γ of the last solve's motion, then remember this
  // solve's drivers and start (predict_motion stores the start when it runs).
  // Only solves that ask for the prediction keep that history, so the default
  // frame does no extra work; a solve that turns it on predicts from the next.
  double gamma = 0.0;
  if (settings.predict_motion) {
    if (has_previous && settings.max_iterations > 0) gamma = motion_agreement(input, alpha_path);
    for (std::size_t h = 0; h < hard.size(); ++h) handle_motion[h] = input.handle_targets[h] - handle_start[h];
    for (std::size_t i = 0; i < alpha.size(); ++i) alpha_motion[i] = alpha_path ? input.alpha[i] - alpha[i] : 0.0;
    if (gamma == 0.0) x_previous = x;
  }
  has_previous = settings.predict_motion;
  const bool predict = gamma > 0.0;
  const double step_limit = settings.step_tolerance * m.bbox_diagonal();
  double damping = std::max(settings.initial_damping, settings.min_damping);
  detail::EnergyBreakdown energy{}, trial_energy{};
  bool first = true;

  for (std::int32_t sub = 1; sub <= settings.substeps; ++sub) {
    const double t = static_cast<double>(sub) / settings.substeps;
    for (std::size_t h = 0; h < hard.size(); ++h)
      x[static_cast<std::size_t>(hard[h])] =
          sub == settings.substeps ? input.handle_targets[h]
                                   : Vec3(handle_start[h] + t * (input.handle_targets[h] - handle_start[h]));
    if (alpha_path)
      for (std::size_t i = 0; i < alpha.size(); ++i)
        alpha[i] = sub == settings.substeps ? input.alpha[i]
                                            : alpha_prev[i] + t * (input.alpha[i] - alpha_prev[i]);
    if (sub == 1 && predict) predict_motion(gamma, params, &result.timings);
    x_trial = x;
    alpha_trial = alpha;
    x_expanded = x;
    alpha_expanded = alpha;
    bool converged = false;
    std::int32_t iter = 0;
    for (; iter < settings.max_iterations; ++iter) {
      const auto assembly_start = Clock::now();
      energy = equations.assemble(x, alpha, params);
      result.timings.assembly_ms += ms_since(assembly_start);
      if (first) { result.initial_energy = energy.total(); first = false; }
      if (energy.total() <= 1e-30) { converged = true; break; }

      // Gauss–Newton step with Levenberg–Marquardt damping; on failure (no
      // factorisation, or no decrease along the step) raise the damping.
      bool accepted = false, negligible = false;
      double step_max = 0.0;
      // 16 tenfold raises: from ν = 1e-8 up to 1e7, about the range 1e-3 … 1e8 had.
      for (int attempt = 0; attempt < 16 && !accepted; ++attempt) {
        if (!compute_step(damping, settings, &result.timings)) { damping *= 10.0; continue; }
        // A full step below the tolerance: (x, α) is stationary, nothing to do.
        if (equations.max_position_step(step) < step_limit &&
            equations.max_alpha_step(step) < settings.step_tolerance) {
          negligible = true;
          break;
        }
        const auto ls_start = Clock::now();
        const double slope = equations.gradient().dot(step);  // half the directional derivative
        double h = 1.0;
        for (int halving = 0; halving < 10; ++halving, h *= 0.5) {
          equations.apply_step(step, h, x, alpha, &x_trial, &alpha_trial);
          trial_energy = equations.evaluate(x_trial, alpha_trial, params);
          // Armijo test on E = rᵀr, whose directional derivative is 2·slope.
          if (std::isfinite(trial_energy.total()) &&
              trial_energy.total() <= energy.total() + 1e-4 * 2.0 * h * slope &&
              trial_energy.total() < energy.total()) {
            accepted = true;
            break;
          }
        }
        // A lagged CG step is only a rough solve (cg_tolerance): the fit below
        // assumes a Gauss–Newton direction, and stretching a rough one would
        // amplify its error as well.
        if (accepted && h == 1.0 && step_is_exact && settings.max_step_expansions > 0)
          h = expand_step(slope, energy.total(), params, settings.max_step_expansions, &trial_energy);
        result.timings.line_search_ms += ms_since(ls_start);
        if (!accepted) { damping *= 10.0; continue; }
        step_max = h * equations.max_position_step(step);
        // Tenfold down after a full step (Marquardt's rule), not threefold: ν
        // starts at 1e-8 of diag(JᵀJ) while a large mesh's smoothest modes
        // have curvatures near 1e-11, and at a third per step the first six
        // steps barely moved along them (elephant: 18 iterations, now 14;
        // from the hierarchy's start 31, now 23). One-iteration frames use
        // initial_damping only and do not change (docs/DECISIONS.md).
        damping = h >= 1.0 ? std::max(damping / 10.0, settings.min_damping) : damping * 2.0;
      }
      ++result.iterations;
      if (negligible) { converged = true; break; }
      if (!accepted) { result.stalled = true; break; }  // no descent even when heavily damped
      const detail::EnergyBreakdown old_energy = energy;
      std::swap(x, x_trial);
      std::swap(alpha, alpha_trial);
      energy = trial_energy;
      if (result.iterations <= static_cast<std::int32_t>(input.energy_trace.size()))
        input.energy_trace[static_cast<std::size_t>(result.iterations - 1)] = energy.total();
      if (old_energy.total() - energy.total() < settings.energy_tolerance * old_energy.total() ||
          step_max < step_limit) {
        converged = true;
        ++iter;
        break;
      }
    }
    // After an accepted step `energy` is already that of (x, α); only a solve
    // that made no iteration in this substep must evaluate it.
    if (iter == 0 && !converged) energy = equations.evaluate(x, alpha, params);
    if (first) { result.initial_energy = energy.total(); first = false; }
    result.converged = converged;
  }

  result.energy = energy.total();
  result.stretch_energy = energy.stretch;
  result.bend_energy = energy.bend;
  result.soft_energy = energy.soft;
  result.regularizer_energy = energy.regularizer;
  result.anchor_energy = energy.anchor;
  result.far_above_blend = result.blend_energy >= 0.0 && result.energy > 2.0 * result.blend_energy + 1e-12;
  result.damping = damping;
  double worst = 0.0;
  for (std::size_t h = 0; h < hard.size(); ++h)
    worst = std::max(worst, (x[static_cast<std::size_t>(hard[h])] - input.handle_targets[h]).norm());
  for (std::size_t s = 0; s < input.soft_targets.size(); ++s)
    if (input.soft_weights[s] > 0.0)
      worst = std::max(worst, (x[static_cast<std::size_t>(soft[s])] - input.soft_targets[s]).norm());
  result.max_handle_error = worst;
  return result;
}

}  // namespace shellik

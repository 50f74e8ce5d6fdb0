#include "shellik/solver.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "shellik/allocator.h"
#include "solve/block_ordering.h"
#include "solve/solver_impl.h"

namespace shellik {
namespace {

bool all_finite(std::span<const Vec3> v) {
  return std::all_of(v.begin(), v.end(), [](const Vec3& p) { return p.allFinite(); });
}
bool all_finite(std::span<const double> v) {
  return std::all_of(v.begin(), v.end(), [](double a) { return std::isfinite(a); });
}

// Every setting has a range (issue 22): past these no frame is worth its
// cost (62 hours for substeps = INT_MAX) or the energies overflow (an anchor
// of 1e300 turned every candidate's energy to inf).
struct RealRange {
  const char* name;
  double value, max;
};
struct CountRange {
  const char* name;
  std::int32_t value, min, max;
};

Status check_settings(const SolveSettings& s) {
  const RealRange reals[] = {
      {"stretch_stiffness", s.stretch_stiffness, SolveSettings::kMaxStiffness},
      {"bend_stiffness", s.bend_stiffness, SolveSettings::kMaxStiffness},
      {"alpha_regularization", s.alpha_regularization, SolveSettings::kMaxStiffness},
      {"placement_anchor", s.placement_anchor, SolveSettings::kMaxStiffness},
      {"region_smoothness", s.region_smoothness, SolveSettings::kMaxStiffness},
      {"region_prior", s.region_prior, SolveSettings::kMaxStiffness},
      {"interpolation_anchor", s.interpolation_anchor, SolveSettings::kMaxStiffness},
      {"energy_tolerance", s.energy_tolerance, 1.0},
      {"step_tolerance", s.step_tolerance, 1.0},
      {"initial_damping", s.initial_damping, SolveSettings::kMaxDamping},
      {"min_damping", s.min_damping, SolveSettings::kMaxDamping},
      {"blend_ridge", s.blend_ridge, SolveSettings::kMaxBlendRidge},
      {"cg_tolerance", s.cg_tolerance, 1.0},
      {"time_limit_ms", s.time_limit_ms, SolveSettings::kMaxTimeLimitMs},
      {"dynamics.mass", s.dynamics.mass, SolveSettings::Dynamics::kMaxMass},
      {"dynamics.damping", s.dynamics.damping, SolveSettings::Dynamics::kMaxDampingRate},
      {"dynamics.time_step", s.dynamics.time_step, SolveSettings::Dynamics::kMaxTimeStep},
      {"dynamics.max_step", s.dynamics.max_step, SolveSettings::Dynamics::kMaxTimeStep},
  };
  for (const RealRange& r : reals)
    if (!std::isfinite(r.value) || r.value < 0.0 || r.value > r.max)
      return Status::error(std::isfinite(r.value) ? ErrorCode::kInvalidArgument : ErrorCode::kNonFiniteInput,
                           "solve settings: %s is %g; it must be finite, >= 0 and <= %g", r.name, r.value, r.max);
  if (s.stretch_stiffness + s.bend_stiffness <= 0.0)
    return Status::error(ErrorCode::kInvalidArgument, "solve settings: λ and μ are both zero");
  if (!(s.cg_tolerance > 0.0))
    return Status::error(ErrorCode::kInvalidArgument, "solve settings: cg_tolerance must be > 0");
  if (s.dynamics.mass > 0.0 && !(s.dynamics.time_step > 0.0))
    return Status::error(ErrorCode::kInvalidArgument,
                         "solve settings: dynamics.time_step is %g; the dynamic mode (mass %g) needs a step > 0",
                         s.dynamics.time_step, s.dynamics.mass);
  if (s.dynamics.mass > 0.0 && s.dynamics.max_step > 0.0 &&
      !(s.dynamics.time_step <= SolveSettings::Dynamics::kMaxInternalSteps * s.dynamics.max_step))
    return Status::error(ErrorCode::kInvalidArgument,
                         "solve settings: dynamics.time_step %g over dynamics.max_step %g is more than %d internal steps",
                         s.dynamics.time_step, s.dynamics.max_step, SolveSettings::Dynamics::kMaxInternalSteps);
  for (int c = 0; c < 3; ++c)
    if (!(std::abs(s.dynamics.gravity[c]) <= SolveSettings::Dynamics::kMaxGravity))
      return Status::error(std::isfinite(s.dynamics.gravity[c]) ? ErrorCode::kInvalidArgument : ErrorCode::kNonFiniteInput,
                           "solve settings: dynamics.gravity[%d] is %g; it must be finite and at most %g in magnitude",
                           c, s.dynamics.gravity[c], SolveSettings::Dynamics::kMaxGravity);
  const CountRange counts[] = {
      {"max_iterations", s.max_iterations, 0, SolveSettings::kMaxIterations},
      {"substeps", s.substeps, 1, SolveSettings::kMaxSubsteps},
      {"refactor_interval", s.refactor_interval, 1, SolveSettings::kMaxIterations},
      {"max_cg_iterations", s.max_cg_iterations, 0, SolveSettings::kMaxIterations},
      {"max_step_expansions", s.max_step_expansions, 0, SolveSettings::kMaxStepExpansions},
      {"shadow_interval", s.shadow_interval, 0, SolveSettings::kMaxShadowInterval},
      {"shadow_phase", s.shadow_phase, 0, SolveSettings::kMaxShadowInterval},
      {"shadow_iterations", s.shadow_iterations, 1, SolveSettings::kMaxIterations},
      {"shadow_lifetime", s.shadow_lifetime, 1, SolveSettings::kMaxIterations},
      {"shadow_rest", s.shadow_rest, 0, SolveSettings::kMaxIterations},
  };
  for (const CountRange& c : counts)
    if (c.value < c.min || c.value > c.max)
      return Status::error(ErrorCode::kInvalidArgument, "solve settings: %s is %d; it must be in [%d, %d]", c.name,
                           c.value, c.min, c.max);
  return Status::ok_status();
}

}  // namespace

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
  if (!has_linear_solver(config.linear_solver))
    return Status::error(ErrorCode::kInvalidArgument,
                         config.linear_solver == LinearSolver::kCholmod
                             ? "linear solver %d (kCholmod): this build has no CHOLMOD (SHELLIK_WITH_CHOLMOD)"
                             : "linear solver %d is not one of LinearSolver's values",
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
  if (!config.inertia.empty()) {
    if (config.inertia.size() != static_cast<std::size_t>(n))
      return Status::error(ErrorCode::kInvalidArgument, "inertia has %zu entries, but the model has %d vertices",
                           config.inertia.size(), n);
    for (std::size_t i = 0; i < config.inertia.size(); ++i)
      if (!(config.inertia[i] >= 0.0f && config.inertia[i] <= 1.0f))
        return Status::error(std::isfinite(config.inertia[i]) ? ErrorCode::kInvalidArgument : ErrorCode::kNonFiniteInput,
                             "inertia of vertex %zu is %g; it must be in [0, 1]", i,
                             static_cast<double>(config.inertia[i]));
  }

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
  impl->equations.set_inertia(config.inertia);
  impl->has_inertia = config.inertia.empty() ||
                      std::any_of(config.inertia.begin(), config.inertia.end(), [](float w) { return w > 0.0f; });
  if (impl->equations.unknown_count() == 0)
    return Status::error(ErrorCode::kInvalidArgument,
                         "every vertex is a handle or frozen and α is fixed: nothing to solve");

  detail::NormalEquations& eq = impl->equations;
  if (config.linear_solver == LinearSolver::kCholmod) {
    impl->cholmod = std::make_unique<detail::CholmodSolver>();  // its own order (cholmod_solver.h)
    if (Status s = impl->cholmod->analyze(eq); !s.ok()) return s;
  } else if (config.linear_solver != LinearSolver::kSimplicialLDLT) {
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
  impl->velocity.assign(impl->x.size(), Vec3::Zero());
  impl->x_step_start = impl->x;
  impl->x_inertial = impl->x;
  impl->alpha.assign(static_cast<std::size_t>(std::max(model.weight_count(), model.example_count())), 0.0);
  impl->alpha_mean.assign(k, 0.0);
  impl->alpha_input = impl->alpha;
  impl->alpha_scratch = impl->alpha;
  impl->vertex_alpha.assign(k, 0.0);
  impl->alpha_trial = impl->alpha;
  impl->alpha_expanded = impl->alpha;
  impl->alpha_prev = impl->alpha;
  impl->handle_start.resize(impl->hard.size());
  impl->handle_motion.assign(impl->hard.size(), Vec3::Zero());
  impl->alpha_motion.assign(impl->alpha.size(), 0.0);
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
  impl->x_shadow = impl->x;
  impl->alpha_shadow = impl->alpha;
  impl->alpha_shadow_centre = impl->alpha;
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
  impl_->forget_history();
}

Status Solver::reset(std::span<const Vec3> positions, std::span<const double> given_alpha) {
  if (positions.size() != impl_->x.size() ||
      (given_alpha.size() != impl_->alpha.size() && given_alpha.size() != impl_->alpha_mean.size()))
    return Status::error(ErrorCode::kInvalidArgument,
                         "reset: got %zu positions and %zu weights, expected %zu and %zu (or %zu, one per region and example)",
                         positions.size(), given_alpha.size(), impl_->x.size(), impl_->alpha_mean.size(),
                         impl_->alpha.size());
  if (!all_finite(positions) || !all_finite(given_alpha))
    return Status::error(ErrorCode::kNonFiniteInput, "reset: non-finite position or weight");
  const auto alpha = impl_->expand_alpha(given_alpha);
  std::copy(positions.begin(), positions.end(), impl_->x.begin());
  std::copy(alpha.begin(), alpha.end(), impl_->alpha.begin());
  impl_->forget_history();
  return Status::ok_status();
}

Status Solver::reset_to_blend(std::span<const double> given_alpha) {
  Impl& m = *impl_;
  const ShellModel& model = *m.model;
  if (given_alpha.size() != m.alpha.size() && given_alpha.size() != m.alpha_mean.size())
    return Status::error(ErrorCode::kInvalidArgument, "reset_to_blend: %zu weights for %zu examples",
                         given_alpha.size(), m.alpha_mean.size());
  if (!all_finite(given_alpha)) return Status::error(ErrorCode::kNonFiniteInput, "reset_to_blend: non-finite weight");
  const auto alpha = m.expand_alpha(given_alpha);
  m.blend_onto(model.rest_positions(), alpha, m.x);
  std::copy(alpha.begin(), alpha.end(), m.alpha.begin());
  m.forget_history();
  return Status::ok_status();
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
  m.forget_history();
  return Status::ok_status();
}

Status Solver::validate_settings(const SolveSettings& settings) { return check_settings(settings); }

double Solver::reach_diagonals(const Vec3& p) const { return impl_->reach_diagonals(p); }

std::span<const Vec3> Solver::positions() const { return impl_->x; }
std::span<const double> Solver::alpha() const {
  return impl_->model->region_count() == 1 ? std::span<const double>(impl_->alpha) : impl_->alpha_mean;
}
std::span<const double> Solver::region_alpha() const { return impl_->alpha; }
std::span<const Vec3> Solver::velocities() const { return impl_->velocity; }

Status Solver::set_frame_motion(const Eigen::Matrix3d& rotation, const Vec3& translation) {
  if (!rotation.allFinite() || !translation.allFinite())
    return Status::error(ErrorCode::kNonFiniteInput, "frame motion: not finite");
  if (!(rotation.transpose() * rotation).isIdentity(1e-6) || !(rotation.determinant() > 0.0))
    return Status::error(ErrorCode::kInvalidArgument, "frame motion: not a rotation and a translation");
  Impl& m = *impl_;
  const double turn = Eigen::AngleAxisd(rotation).angle();
  const double diagonal = m.model->bbox_diagonal();
  // The translation the frame's origin moved, and a body point's at most
  // (the rotation about the origin sweeps the rest box's far side).
  const double sweep = translation.norm() + turn * (m.rest_centre.norm() + diagonal);
  // Kept for the next solve, which applies it after its own checks (a
  // refused solve changes nothing); a teleport of the frame drops the
  // momentum there.
  m.frame_teleport = turn > kTeleportRadians || sweep > SolveSettings::Dynamics::kTeleportDiagonals * diagonal;
  m.frame_rotation = rotation;
  m.frame_shift = translation;
  m.frame_moving = !m.frame_teleport && !(rotation.isIdentity(0.0) && translation.isZero(0.0));
  return Status::ok_status();
}
const ShellModel& Solver::model() const { return *impl_->model; }

bool Solver::has_linear_solver(LinearSolver linear) {
  return linear == LinearSolver::kBlockCholesky || linear == LinearSolver::kSimplicialLDLT ||
         linear == LinearSolver::kBlockCholeskyPortable ||
         (linear == LinearSolver::kCholmod && detail::CholmodSolver::available());
}

std::size_t Solver::memory_bytes() const {
  const Impl& m = *impl_;
  std::size_t bytes = sizeof(Impl) + m.equations.memory_bytes() + m.block_cholesky.memory_bytes();
  bytes += sizeof(Vec3) * (m.x.size() + m.x_trial.size() + m.x_expanded.size() + m.x_previous.size() +
                           m.x_blend.size() + m.x_shadow.size() + m.handle_start.size() + m.handle_motion.size() +
                           m.velocity.size() + m.x_step_start.size() + m.x_inertial.size());
  // α, its trial, expanded and previous copies, the motion, the blend's and the shadow's two.
  bytes += sizeof(double) * (m.alpha.size() * 8 + static_cast<std::size_t>(m.step.size() + m.shift.size() + 4 * m.cg_r.size()));
  bytes += sizeof(std::int32_t) * (m.hard.size() + m.frozen.size() + m.soft.size());
  if (m.cholmod) bytes += m.cholmod->memory_bytes();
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

SolveResult Solver::solve(const SolveInput& input, const SolveSettings& settings) {
  return impl_->run(input, settings);
}


std::span<const double> Solver::Impl::expand_alpha(std::span<const double> given) {
  if (given.size() == alpha.size()) return given;
  const std::size_t k = given.size();
  for (std::size_t p = 0; p < alpha_input.size(); ++p) alpha_input[p] = given[p % k];
  return alpha_input;
}

void Solver::Impl::sync_alpha_mean() {
  if (model->region_count() > 1) model->mean_alpha(alpha, alpha_mean.data());
}

void Solver::Impl::forget_history() {
  sync_alpha_mean();
  has_previous = false;
  std::fill(velocity.begin(), velocity.end(), Vec3::Zero());
  in_motion = false;
  placed = false;
  frame_moving = frame_teleport = false;
  shadow_age = -1;
  shadow_resting = 0;
}

Status Solver::Impl::check_input(const SolveInput& input) const {
  if (input.handle_targets.size() != hard.size())
    return Status::error(ErrorCode::kInvalidArgument, "%zu handle targets given for %zu hard handles",
                         input.handle_targets.size(), hard.size());
  if (!input.soft_targets.empty() &&
      (input.soft_targets.size() != soft.size() || input.soft_weights.size() != soft.size()))
    return Status::error(ErrorCode::kInvalidArgument, "%zu soft targets and %zu weights given for %zu soft handles",
                         input.soft_targets.size(), input.soft_weights.size(), soft.size());
  if (!input.alpha.empty() && input.alpha.size() != alpha.size() && input.alpha.size() != alpha_mean.size())
    return Status::error(ErrorCode::kInvalidArgument,
                         "%zu example weights given, the model has %zu examples (or %zu weights, one per region and "
                         "example)",
                         input.alpha.size(), alpha_mean.size(), alpha.size());
  for (std::size_t i = 0; i < input.handle_targets.size(); ++i)
    if (!input.handle_targets[i].allFinite())
      return Status::error(ErrorCode::kNonFiniteInput, "handle target %zu (vertex %d) is not finite", i, hard[i]);
  if (!all_finite(input.soft_targets) || !all_finite(input.soft_weights) || !all_finite(input.alpha))
    return Status::error(ErrorCode::kNonFiniteInput, "a soft target, soft weight or example weight is not finite");
  auto reach = [&](std::span<const Vec3> targets, std::span<const std::int32_t> vertices, const char* what) {
    for (std::size_t i = 0; i < targets.size(); ++i)
      if (const double d = reach_diagonals(targets[i]); !(d <= Solver::kMaxTargetDiagonals))
        return Status::error(ErrorCode::kOutOfReach,
                             "%s target %zu (vertex %d) is %g bbox diagonals from the rest bounding box's centre; at "
                             "most %g are allowed",
                             what, i, vertices[i], d, Solver::kMaxTargetDiagonals);
    return Status::ok_status();
  };
  if (Status s = reach(input.handle_targets, hard, "handle"); !s.ok()) return s;
  if (Status s = reach(input.soft_targets, soft, "soft"); !s.ok()) return s;
  // Soft weights are per vertex in 1/length² (the energy w |x − t|²): the
  // bound is on the dimensionless w · diag².
  const double diagonal = model->bbox_diagonal();
  for (std::size_t i = 0; i < input.soft_weights.size(); ++i) {
    const double w = input.soft_weights[i];
    if (w < 0.0)
      return Status::error(ErrorCode::kInvalidArgument, "soft weight %zu (vertex %d) is %g; it must be >= 0", i,
                           soft[i], w);
    if (w * diagonal * diagonal > Solver::kMaxSoftWeight)
      return Status::error(ErrorCode::kOutOfReach,
                           "soft weight %zu (vertex %d) is %g bbox diagonals^-2; at most %g are allowed", i, soft[i],
                           w * diagonal * diagonal, Solver::kMaxSoftWeight);
  }
  for (std::size_t i = 0; i < input.alpha.size(); ++i)
    if (!(std::abs(input.alpha[i]) <= Solver::kMaxExampleWeight))
      return Status::error(ErrorCode::kOutOfReach, "example weight %zu is %g; at most %g in magnitude are allowed", i,
                           input.alpha[i], Solver::kMaxExampleWeight);
  return Status::ok_status();
}

SolveResult Solver::Impl::run(const SolveInput& given, const SolveSettings& settings) {
  const auto solve_start = detail::Clock::now();
  SolveResult result;
  const ShellModel& m = *model;
  // Validate everything before touching the state: a rejected solve changes nothing.
  if (Status s = check_settings(settings); !s.ok()) {
    result.status = s;
    return result;
  }
  if (Status s = check_input(given); !s.ok()) {
    result.status = s;
    return result;
  }
  // With regions, k given weights are every region's.
  SolveInput expanded = given;
  if (!given.alpha.empty()) expanded.alpha = expand_alpha(given.alpha);
  const SolveInput& input = expanded;

  // Fixed-α mode: α moves to the requested weights along the substeps too.
  const bool alpha_path = !input.alpha.empty() && !equations.solves_alpha();
  if (!input.alpha.empty() && equations.solves_alpha()) std::copy(input.alpha.begin(), input.alpha.end(), alpha.begin());
  detail::EnergyParams params;
  params.lambda = settings.stretch_stiffness;
  params.mu = settings.bend_stiffness;
  params.soft_targets = input.soft_targets;
  params.soft_weights = input.soft_weights;
  params.anchor = m.example_count() == 0       ? 0.0
                  : equations.solves_alpha() ? settings.placement_anchor
                                             : settings.interpolation_anchor;
  params.region_smoothness = settings.region_smoothness;
  params.region_prior = settings.region_prior;
  // The dynamic mode's mass term (solver_dynamics.cpp): part of every energy
  // this solve compares, the restart test's and the shadow's included.
  const std::int32_t steps = solve_steps(settings);
  const double step_length = settings.dynamics.time_step / steps;
  const bool dynamic = begin_dynamics(input, settings, steps, step_length, &params, &result.teleported);
  equations.set_stiffness(params);

  // 1. Where to start: the warm start or a blend (solver_start.cpp), ρ = 0.
  alpha_prev = alpha;
  params.alpha_prev = alpha_prev;
  const auto start_start = detail::Clock::now();
  choose_start(input, settings, alpha_path, params, &result);
  result.timings.start_ms = detail::ms_since(start_start);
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

  // 2. The warm trajectory: continuation over the substeps, each a run of
  // Gauss–Newton iterations (solver_step.cpp).
  double damping = std::max(settings.initial_damping, settings.min_damping);
  detail::EnergyBreakdown energy{};
  has_deadline = settings.time_limit_ms > 0.0;
  hit_deadline = false;
  if (has_deadline)
    deadline = solve_start + std::chrono::duration_cast<detail::Clock::duration>(
                                 std::chrono::duration<double, std::milli>(settings.time_limit_ms));
  for (std::int32_t sub = 1; sub <= steps; ++sub) {
    const double t = static_cast<double>(sub) / steps;
    // The dynamic mode's internal steps: the last one's velocity, and where
    // each vertex coasts to in this one.
    if (dynamic && sub > 1) {
      advance_dynamics(settings, step_length, result.teleported || placing);
      // Each internal step starts as a frame of its length does (its own
      // Levenberg–Marquardt ν, the α regulariser centred on where α is), so
      // that a frame of N steps is N frames of one.
      damping = std::max(settings.initial_damping, settings.min_damping);
      if (!alpha_path) {  // with α given, alpha_prev is where α's own path starts
        alpha_prev = alpha;
        params.alpha_prev = alpha_prev;
      }
    }
    for (std::size_t h = 0; h < hard.size(); ++h)
      x[static_cast<std::size_t>(hard[h])] =
          sub == steps ? input.handle_targets[h]
                       : Vec3(handle_start[h] + t * (input.handle_targets[h] - handle_start[h]));
    if (alpha_path)
      for (std::size_t i = 0; i < alpha.size(); ++i)
        alpha[i] = sub == steps ? input.alpha[i] : alpha_prev[i] + t * (input.alpha[i] - alpha_prev[i]);
    if (sub == 1 && gamma > 0.0) predict_motion(gamma, params, &result.timings);
    x_trial = x;
    alpha_trial = alpha;
    x_expanded = x;
    alpha_expanded = alpha;
    const detail::IterationRun run = iterate(params, settings, settings.max_iterations, &damping, &energy,
                                             &result.iterations, &result.timings, input.energy_trace);
    if (sub == 1) result.initial_energy = run.first_energy >= 0.0 ? run.first_energy : energy.total();
    result.stalled = result.stalled || run.stalled;
    result.converged = run.converged;
  }

  has_deadline = false;  // the shadow's iterations always run
  result.time_limited = hit_deadline;
  // 3. The shadow: a fresh trajectory beside this one (solver_shadow.cpp),
  // in example-driven mode with hard handles, on frames that iterate.
  if (settings.shadow_interval > 0 && equations.solves_alpha() && !hard.empty() && settings.max_iterations > 0) {
    // shadow_ms: what the shadow costs beyond its iterations, whose phases
    // are counted with the warm ones.
    const auto shadow_start = detail::Clock::now();
    const SolveTimings& t = result.timings;
    const double phases_before = t.assembly_ms + t.factorization_ms + t.back_substitution_ms + t.line_search_ms;
    advance_shadow(input, settings, params, &energy, &result);
    const double phases_after = t.assembly_ms + t.factorization_ms + t.back_substitution_ms + t.line_search_ms;
    result.timings.shadow_ms = std::max(0.0, detail::ms_since(shadow_start) - (phases_after - phases_before));
  }

  // A restart or a taken shadow corrects a wrong pose: a jump, not motion;
  // so is the handles' move from the rest pose on the first solve after a
  // create or a reset (a spawn places the body).
  if (dynamic) {
    end_dynamics(settings, step_length, result.teleported || placing || result.took_shadow || result.restarted);
    in_motion = true;
    frame_moving = frame_teleport = false;  // the frame's motion is consumed
  }

  placed = true;
  sync_alpha_mean();

  // 4. What the frame reports.
  result.energy = energy.total();
  result.inertia_energy = energy.inertia;
  result.stretch_energy = energy.stretch;
  result.bend_energy = energy.bend;
  result.soft_energy = energy.soft;
  result.regularizer_energy = energy.regularizer;
  result.anchor_energy = energy.anchor;
  result.region_energy = energy.regions;
  result.far_above_blend = result.blend_energy >= 0.0 && result.energy > 2.0 * result.blend_energy + 1e-12;
  result.damping = damping;
  double worst = 0.0;
  for (std::size_t h = 0; h < hard.size(); ++h)
    worst = std::max(worst, (x[static_cast<std::size_t>(hard[h])] - input.handle_targets[h]).norm());
  for (std::size_t s = 0; s < input.soft_targets.size(); ++s)
    if (input.soft_weights[s] > 0.0)
      worst = std::max(worst, (x[static_cast<std::size_t>(soft[s])] - input.soft_targets[s]).norm());
  result.max_handle_error = worst;
  result.timings.solve_ms = detail::ms_since(solve_start);
  return result;
}

}  // namespace shellik

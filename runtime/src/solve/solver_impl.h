// Solver::Impl: one character's solver state, and a solve split by job, one
// file each:
//   solver.cpp         create, the resets, the checks, and run(): the jobs in order
//   solver_start.cpp   where a solve starts: the fitted blends, the restart
//                      test among them, the motion prediction
//   solver_step.cpp    Gauss–Newton iterations: the damped step, the line
//                      search and its expansion, the convergence tests
//   solver_shadow.cpp  the shadow: a fresh solve advanced beside the warm one,
//                      taken when it ends lower (issue 22)
//   solver_dynamics.cpp the dynamic mode: where each vertex coasts to, and
//                      the velocity after the step (issue 25)
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>

#include <Eigen/Cholesky>
#include <Eigen/SparseCholesky>

#include "shellik/allocator.h"
#include "shellik/solver.h"
#include "solve/block_cholesky.h"
#include "solve/cholmod_solver.h"
#include "solve/normal_equations.h"

namespace shellik {
namespace detail {

using Clock = std::chrono::steady_clock;
inline double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// The energy a solve is judged by: everything but the α regulariser, whose
// centre is each trajectory's own last α (a warm and a fresh trajectory of
// one frame are compared on the same function). The dynamic mode's mass term
// is in it: both trajectories coast toward the same x̂.
inline double shape_energy(const EnergyBreakdown& e) {
  return e.stretch + e.bend + e.soft + e.anchor + e.inertia + e.regions;
}

// What a run of Gauss–Newton iterations on (x, α) did (Impl::iterate).
struct IterationRun {
  double first_energy = -1.0;  // at the first assembly (−1: none, max_iterations was 0)
  bool converged = false;  // a stopping test was met
  bool stalled = false;    // no step lowered the energy even when heavily damped
};

}  // namespace detail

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
  std::unique_ptr<detail::CholmodSolver> cholmod;  // LinearSolver::kCholmod only

  // x_expanded: the line search's extra trial point (expand_step), and the
  // motion prediction's candidate. x_previous: the positions the last solve
  // started from (the solution before it), valid while has_previous (the last
  // solve asked for the prediction, and no reset came since).
  Vector<Vec3> x, x_trial, x_expanded, x_previous;
  bool has_previous = false;
  // α: the example weights the energy takes, R · k of them (region-major,
  // shell_model.h; k with one region). alpha_mean: their area-weighted mix,
  // what Solver::alpha() shows (kept in step by sync_alpha_mean). alpha_input:
  // a caller's k weights given to every region.
  Vector<double> alpha, alpha_trial, alpha_expanded, alpha_prev;
  Vector<double> alpha_mean, alpha_input, alpha_scratch;
  mutable Vector<double> vertex_alpha;  // k: blend_onto's per-vertex mix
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
  // The shadow (SolveSettings::shadow_interval): a second trajectory, begun
  // at a freshly fitted blend and advanced beside the warm one. Its own α
  // centre keeps the regulariser of its steps its own.
  Vector<Vec3> x_shadow;
  Vector<double> alpha_shadow, alpha_shadow_centre;
  std::int32_t shadow_age = -1;     // iterations the running shadow has made; −1: none running
  double shadow_damping = 0.0;      // its Levenberg–Marquardt ν, carried from solve to solve
  bool shadow_lower = false;        // it ended below the warm solution last time it stepped
  std::uint32_t shadow_clock = 0;   // solves that could have advanced it, for the interval
  std::int32_t shadow_resting = 0;  // due solves left to rest after a join (SolveSettings::shadow_rest)
  double shadow_join_energy = 0.0;  // the warm shape energy at that join
  bool shadow_rest_held = false;    // that join was on held targets (else in motion)
  // The dynamic mode (SolveSettings::dynamics): the velocity per vertex, the
  // positions the step began at (x_t) and where each vertex coasts to (x̂).
  Vector<Vec3> velocity, x_step_start, x_inertial;
  bool has_inertia = true;  // some vertex carries mass (no paint, or a paint above 0 somewhere)
  // The last solve was dynamic and left its velocity (a quasi-static solve
  // or a reset stops the body).
  bool in_motion = false;
  // Some solve ran since the create or the last reset; until then the body
  // sits at rest, and the first dynamic solve that moves a handle places it
  // there (`placing`): it ends at rest, a spawn and not a throw.
  bool placed = false;
  bool placing = false;
  // The frame's motion since the last solve (set_frame_motion): applied to
  // x_t and v_t a fraction per internal step (frame_step_*), then dropped.
  bool frame_moving = false;
  bool frame_teleport = false;  // the frame jumped: the next dynamic solve starts at rest
  Eigen::Matrix3d frame_step_rotation = Eigen::Matrix3d::Identity();
  Vec3 frame_step_shift = Vec3::Zero();
  Eigen::Matrix3d frame_rotation = Eigen::Matrix3d::Identity();
  Vec3 frame_shift = Vec3::Zero();
  // SolveSettings::time_limit_ms: the warm iterations begin none after this
  // (has_deadline false: no limit, or the shadow's iterations, which always run).
  detail::Clock::time_point deadline{};
  bool has_deadline = false;
  bool hit_deadline = false;  // the limit stopped an iterate() of this solve
  // The reach bound (kMaxTargetDiagonals): the rest bounding box's centre.
  Vec3 rest_centre = Vec3::Zero();
  double reach_diagonals(const Vec3& p) const { return (p - rest_centre).norm() / model->bbox_diagonal(); }

  // solver.cpp: the order of the jobs, and the checks before any of them.
  SolveResult run(const SolveInput& input, const SolveSettings& settings);
  Status check_input(const SolveInput& input) const;
  void forget_history();  // after any reset: no motion to predict, no shadow running
  // k weights (every region the same) or R · k into alpha_input, as a span of alpha's size.
  std::span<const double> expand_alpha(std::span<const double> given);
  void sync_alpha_mean();

  // solver_start.cpp. The fit into alpha_blend (and fit_alpha), then its
  // blend into x_blend. fit_misfit: the fit's largest handle miss |A α − b|.
  bool fit_weights(std::span<const Vec3> targets, double ridge);
  bool fit_blend(std::span<const Vec3> targets, double ridge);
  double fit_misfit() const;
  // out = base + Σ w_i (X_i − rest): with base = rest, the examples' linear
  // blend in their common frame; with base = x, x moved by the blend's change.
  void blend_onto(std::span<const Vec3> base, std::span<const double> weights, std::span<Vec3> out) const;
  // Handles on `targets`, frozen vertices where x has them: a candidate start.
  void pin_x_blend(std::span<const Vec3> targets);
  // The restart test: (x, α) becomes the lowest of the warm start and the
  // fitted (or, α given, the examples') blends; fills blend_energy, restarted.
  void choose_start(const SolveInput& input, const SolveSettings& settings, bool alpha_path,
                    const detail::EnergyParams& params, SolveResult* result);
  double motion_agreement(const SolveInput& input, bool alpha_path);
  void predict_motion(double gamma, const detail::EnergyParams& params, SolveTimings* timings);

  // solver_step.cpp.
  bool factorize(double damping, SolveTimings* timings);
  void solve_step(SolveTimings* timings);
  bool lagged_step(double damping, const SolveSettings& settings, SolveTimings* timings);
  bool compute_step(double damping, const SolveSettings& settings, SolveTimings* timings);
  // Armijo backtracking along `step` from (x, α); the accepted point in
  // (x_trial, α_trial) and its energy in *trial_energy. Returns h, or 0.
  double line_search(double slope, const detail::EnergyBreakdown& energy, const detail::EnergyParams& params,
                     detail::EnergyBreakdown* trial_energy);
  double expand_step(double slope, double energy, const detail::EnergyParams& params,
                     std::int32_t max_expansions, detail::EnergyBreakdown* trial_energy);
  // Up to max_iterations damped Gauss–Newton iterations on (x, α), which
  // end at the last accepted point, its energy in *energy. *iterations counts
  // them (across calls: the trace index); *damping carries ν over.
  detail::IterationRun iterate(const detail::EnergyParams& params, const SolveSettings& settings,
                               std::int32_t max_iterations, double* damping, detail::EnergyBreakdown* energy,
                               std::int32_t* iterations, SolveTimings* timings, std::span<double> trace);

  // solver_dynamics.cpp. begin: x_t and x̂ of this step and the mass term
  // into params (false: the mode is off, params untouched); teleported: a
  // hard handle jumped, the velocity was zeroed. end: the velocity from the
  // accepted step (zero after a teleport or a switch to the shadow).
  // steps: the solve's substeps, the dynamic mode's internal steps included
  // (Dynamics::max_step); step_length: the time_step over them.
  static std::int32_t solve_steps(const SolveSettings& settings);
  bool begin_dynamics(const SolveInput& input, const SolveSettings& settings, std::int32_t steps, double step_length,
                      detail::EnergyParams* params, bool* teleported);
  // x_t = x and x̂ = x + h v + h² g, for a step of `step_length`.
  void coast(const SolveSettings& settings, double step_length);
  // The frame's motion as `steps` equal screw motions (frame_step_*).
  void split_frame_motion(std::int32_t steps);
  // Between two internal steps: the velocity of the last, x_t and x̂ of the next.
  void advance_dynamics(const SolveSettings& settings, double step_length, bool zero_velocity);
  void end_dynamics(const SolveSettings& settings, double step_length, bool zero_velocity);

  // solver_shadow.cpp: one shadow iteration (when due), and the switch to it
  // when it ends lower than the warm solution (energy: the warm one's).
  void advance_shadow(const SolveInput& input, const SolveSettings& settings, detail::EnergyParams params,
                      detail::EnergyBreakdown* energy, SolveResult* result);
  // The shadow's rest (SolveSettings::shadow_rest): the largest hard-handle
  // move of this solve (diagonals); whether the joined shadow's pose is the
  // warm one; whether a resting shadow must wake (solver_shadow.cpp).
  double largest_handle_move(const SolveInput& input) const;
  bool shadow_pose_agrees() const;
  bool shadow_should_wake(const SolveInput& input, double warm_energy, bool converged) const;
};

}  // namespace shellik

// The per-character discrete-shell solver (DESIGN.md §4): Gauss–Newton with
// Levenberg–Marquardt damping and a backtracking line search, for the free
// vertex positions and — in example-driven mode — the example weights α.
//
// Three modes share one code path:
//   deformation     model without examples: the shell keeps its rest shape;
//   interpolation   α given per solve (outside [0,1] extrapolates), no handles needed;
//   example-driven  α unknown (SolverConfig::solve_alpha), positions driven by handles.
//
// A Solver is one character's mutable state. Everything is allocated in
// create(); solve() does not allocate (with LinearSolver::kBlockCholesky), takes
// no locks and starts no threads. Many solvers may share one ShellModel.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "shellik/allocator.h"
#include "shellik/export.h"
#include "shellik/shell_model.h"
#include "shellik/status.h"
#include "shellik/types.h"

namespace shellik {

enum class LinearSolver : std::uint8_t {
  // 3x3-block sparse Cholesky with the α border (fast path). Its inner loops
  // use AVX2 + FMA where the CPU has them (picked at run time), which rounds
  // differently from CPUs without them.
  kBlockCholesky = 0,
  kSimplicialLDLT = 1,  // Eigen's SimplicialLDLT on the scalar matrix (reference path)
  // The block Cholesky with its portable kernels only: the same results, bit
  // for bit, on every CPU the library runs on (replays, lockstep networking),
  // and the same as earlier builds gave (tests/data/compat: its assembly keeps
  // their per-term scatter), at about half the factorisation speed of the
  // AVX2 kernels and a third of their assembly speed.
  kBlockCholeskyPortable = 2,
  // CHOLMOD's supernodal LLᵀ (SuiteSparse) of the scalar matrix, for
  // full-resolution levels, where the block Cholesky's fill is large
  // (BENCHMARKS.md, "The paper's timing tables").
  // Only in builds with SHELLIK_WITH_CHOLMOD (Solver::has_linear_solver);
  // elsewhere create() refuses it (kInvalidArgument). Allocates outside the
  // allocator hook, and one work block in each factorisation
  // (runtime/src/solve/cholmod_solver.h); lagged factors
  // (SolveSettings::refactor_interval) do not apply to it.
  kCholmod = 3,
};

// Fixed for the solver's life: it decides the unknowns and the sparsity pattern.
struct SolverConfig {
  // Vertices whose positions the caller sets on every solve (removed from the unknowns).
  std::span<const std::int32_t> hard_handles;
  // Vertices held where they are (at rest after create()/reset(); removed from the unknowns).
  std::span<const std::int32_t> frozen;
  // Vertices that may carry a soft target (penalty √w (x_v − t_v)); weight 0 disables one.
  std::span<const std::int32_t> soft_handles;
  // Example-driven mode: α is an unknown. Otherwise α is data (SolveInput::alpha).
  bool solve_alpha = false;
  LinearSolver linear_solver = LinearSolver::kBlockCholesky;
  // Optional: a fill-reducing elimination order of all the model's vertices
  // (old_of_new, a permutation of 0 … n−1), normally the one the baker stored
  // with the level (Solver::plan_elimination_order). The solver keeps it
  // restricted to its free vertices. Empty: create() chooses one itself, with
  // Eigen's AMD, which allocates outside the allocator hook (allocator.h).
  std::span<const std::int32_t> elimination_order;
  // Optional: the painted inertia per vertex in [0, 1] (the asset's
  // AssetLevel::inertia): the share of the dynamic mode's mass each vertex
  // has (SolveSettings::dynamics; 0 quasi-static, 1 fully dynamic). Empty:
  // every vertex 1.
  std::span<const float> inertia;
};

// May change on every solve. Every field has a range, checked before a solve
// changes anything (Solver::validate_settings): values outside it are refused.
struct SolveSettings {
  // The upper bounds (issue 22: an unbounded substeps took 62 hours a frame,
  // an anchor of 1e300 overflowed every energy).
  static constexpr double kMaxStiffness = 1e8;     // λ, μ, ρ, both anchors
  static constexpr double kMaxDamping = 1e8;       // initial_damping, min_damping
  static constexpr double kMaxBlendRidge = 1e3;    // blend_ridge; tolerances are <= 1
  static constexpr std::int32_t kMaxIterations = 10000;    // iterations, CG iterations, refactor interval
  static constexpr std::int32_t kMaxSubsteps = 1000;
  static constexpr std::int32_t kMaxStepExpansions = 16;
  static constexpr std::int32_t kMaxShadowInterval = 1000;

  double stretch_stiffness = 1.0;       // λ
  double bend_stiffness = 1.0;          // μ
  // ρ of the regulariser ρ‖α − α_prev‖² (example-driven mode): larger values
  // keep α from jumping between frames at the cost of a slower response.
  double alpha_regularization = 1e-4;
  // η of the placement anchor η Σ_v a_v |x_v − B_v(α)|²/diag², B(α) the linear
  // blend of the examples in their common frame (a_v: area weights that sum
  // to the vertex count). The shell energy is blind to rigid motion; the
  // examples are not (they share one frame: body level, feet on the ground).
  // With a few point handles the body could tilt or swing at no cost, which
  // alone put it farther from the true pose than a linear blend (issue 12).
  // The anchor gives the rigid gauge, and α, what the examples' frame says.
  // It needs the targets in the examples' frame (Instance: model space, see
  // Instance::set_root_transform). 0 turns it off; models without examples
  // have none. 10 won over 0, 0.1, 1, 3 and 100 on the truth sets
  // (docs/DECISIONS.md): weaker lets the body swing (Fox walk, held-out mean
  // error 3.6% at 0 against 1.5%), stronger copies the blend's distortions.
  double placement_anchor = 10.0;
  // The same anchor with α given (interpolation, extrapolation). Off by
  // default: there the nonlinear blend is the point, and η = 10 pulled the
  // 180° bar bend to its collapsing linear blend (aligned error 0.84 of the
  // diagonal). Far from rest, with substeps, it keeps the path of minimisers
  // near the blend; it was not enough for Sumner's lion to reach α = e_i from
  // rest within 1e-3 by iterating (restart_from_blend does it). At α = e_i the anchor's
  // target is the example itself, so it does not bias the end of such a solve.
  double interpolation_anchor = 0.0;
  // Regions (issue 31; models whose asset has more than one region, in
  // example-driven mode): the examples are mixed per region, A_r for region
  // r, each edge and hinge taking its targets from its own vertices' mix.
  // region_smoothness ρ_s: (n/R) Σ over touching regions |A_r − A_s|², so that a
  // region no handle reaches follows its neighbours. region_prior ρ_p:
  // n Σ_r m_r |A_r − Ā|², each region pulled toward the body's area-weighted
  // mix Ā (the global α), so that regions the handles cannot tell apart stay
  // with the global fit. Both are 0 wherever all regions agree; with one
  // region they do nothing. Chosen on the validation clips Fox Walk and
  // the flag's validation run (BENCHMARKS.md, "Regions"): weaker lets the
  // regions no handle reaches wander (1e-3 / 1e-2: Fox Walk cold 1.351%
  // against 1.367%, but CesiumMan and Sydney lose 5-12% to one region),
  // stronger gives back the global solve (0.01 / 0.1).
  double region_smoothness = 0.003;
  double region_prior = 0.03;
  // Per-frame restart test (example-driven mode with hard handles): before
  // iterating, the warm start's energy at the new targets is compared with
  // those of the linear blend fitted to them (reset_to_fitted_blend) with
  // blend_ridge and with 1e-4 of it (exact at an example's own
  // handles), and the solve starts from the lowest. Three energy evaluations
  // and two k x k fits per solve; warm frames no longer drift into valleys
  // far from the examples, and come back after bad targets. With α given
  // (interpolation), the warm start is compared with the examples' blend at
  // that α (two energy evaluations): α = e_i then gives example i from any
  // state, which Gauss–Newton from rest alone does not (the lion and the cat
  // stall at energies of 10² to 10³, docs/DECISIONS.md).
  bool restart_from_blend = true;
  // With restart_from_blend, in example-driven mode: also weigh the warm start
  // carried along by each fitted blend, x + B(α_fit) − B(α) (the last
  // solution's correction of its own blend, kept on the new one). Two more
  // energy evaluations per solve. A warm start whose handles jump while the
  // limbs stay can fold a thin leg; the carried one moves the limbs as the
  // examples do (docs/DECISIONS.md).
  bool carry_warm_start = true;
  double blend_ridge = 0.1;  // the fit's ridge (reset_to_fitted_blend)
  // The shadow (example-driven mode with hard handles; issue 22). The
  // restart test ranks starts before any step, and a warm start can win it
  // and still descend into a wrong pose for good (the baked gallop held an
  // energy of 97 where a fresh solve reaches 0.10). So a second trajectory,
  // begun at the blend fitted to the targets, takes `shadow_iterations`
  // Gauss–Newton iterations every `shadow_interval` solves on the same
  // targets, beside the warm one. When it ends 10% lower and adopt_shadow is
  // set, the solve returns it (SolveResult::took_shadow) and a new shadow
  // begins; its energy is SolveResult::reference_energy either way. A shadow
  // that has made `shadow_lifetime` iterations, or joined the warm solution,
  // begins afresh too, so it is also a periodic cold check. 0 turns it off
  // (the solve is then bit for bit the one without it). It costs one more
  // iteration per due solve (docs/DECISIONS.md, "Playback that recovers").
  std::int32_t shadow_interval = 1;
  // Which of every shadow_interval due solves the shadow steps on: those
  // where (due solves so far + shadow_phase) % shadow_interval == 0. A
  // CrowdJob staggers its members by their index (member m: shadow_phase + m),
  // so that with an interval of S a crowd's frame holds 1/S of its shadows
  // instead of all of them every S-th frame (issue 32).
  std::int32_t shadow_phase = 0;
  std::int32_t shadow_iterations = 1;
  std::int32_t shadow_lifetime = 30;
  // Rest after a join: a shadow that joined the warm solution found nothing
  // lower, so the next fresh one waits this many due solves. Only where a
  // rest is safe: the warm solve converged, or the targets are moving and
  // the two poses are one (no vertex 1% of the diagonal apart). A rest ends
  // early when the targets stop before the warm solve has converged (a warm
  // solve settles in a wrong valley on held targets, issue 22), when a hard
  // handle moves more than kShadowWakeMove diagonals in one solve (a cut, a
  // teleport), or when the warm energy rises above kShadowWakeRise times its
  // value at the join. A resting solve has no reference energy
  // (SolveResult::reference_energy −1, far_above_reference false). 0: a
  // fresh shadow at once (issue 22's rule). For crowds and idle characters:
  // BENCHMARKS.md, "Crowds: frame fit in lanes, the shadow at rest".
  std::int32_t shadow_rest = 0;
  static constexpr double kShadowWakeMove = 0.02;
  static constexpr double kShadowWakeRise = 2.0;
  bool adopt_shadow = true;  // false: the shadow only measures (reference_energy, far_above_reference)
  std::int32_t max_iterations = 50;     // Gauss–Newton iterations per substep
  // A wall-clock budget for the warm trajectory's iterations, in ms from the
  // start of the solve (0: none). Once it is spent no further iteration
  // begins; the first always runs, and so do the shadow's (recovery does not
  // wait for a fast machine). NOT deterministic: the same frames on a busier
  // machine stop earlier, so replays and lockstep networking must leave it 0
  // and budget by max_iterations and energy_tolerance alone (frame_settings).
  double time_limit_ms = 0.0;
  static constexpr double kMaxTimeLimitMs = 1e6;
  // Continuation: the handle targets (and, with α given, the example weights)
  // move from their current values to the requested ones in this many equal
  // substeps, each solved in turn. Large jumps (a first frame, a cut) need it:
  // Gauss–Newton from far away can stall in a poor local minimum.
  std::int32_t substeps = 1;
  double energy_tolerance = 1e-7;       // stop when (E_old − E_new) < tol · max(E_old, tiny)
  double step_tolerance = 1e-8;         // stop when max |Δx| < tol · bbox diagonal
  // Levenberg–Marquardt ν at the start of a solve, relative to diag(JᵀJ);
  // divided by 10 after a full step, doubled after a shortened one, raised
  // 10x after a failed one. Small on purpose: 1e-3 held the lion's
  // full-resolution solve to 24 iterations where 1e-8 needs 8 to the same
  // minimum, and kept example-driven solves near their starting α (held-out
  // lion error 7.3% against 6.4% now).
  double initial_damping = 1e-8;
  // ν never goes below this: it keeps rigid motions (no handles) regular.
  // Tiny on purpose. The smoothest modes of a large mesh have curvatures near
  // 1e-11 of diag(JᵀJ); a floor of 1e-10 damped them and held the elephant's
  // (42k vertices) solve to 0.4% per iteration, not converged after 100,
  // where 1e-15 converges in 24 (docs/DECISIONS.md).
  double min_damping = 1e-15;
  // Line-search expansion: when a full Gauss–Newton step lowers the energy by
  // much more than the Gauss–Newton model predicts, JᵀJ overestimates the
  // curvature along the step (the residuals' own curvature cancels part of
  // it) and the minimum along the step lies further out. The step is then
  // stretched to the minimum of the parabola through E(0), E'(0) and the best
  // point so far, at most 4x each time and up to this many times: one energy
  // evaluation each, no factorisation. 0 turns it off. The elephant's solve
  // takes 14 iterations with it, 19 without.
  std::int32_t max_step_expansions = 3;
  // Motion prediction (off by default): the solve starts every free vertex
  // where it would be if it kept moving as in the last solve,
  // x + γ (x − x_before_last_solve), where γ in [0, 1] is how much of the
  // last solve's handle moves (and, with α given, weight changes) this one
  // continues: ≈ 1 in steady motion, 0 at a stop or a reversal. The
  // prediction is kept only if its energy at the new targets is lower than
  // the last solution's (two energy evaluations, ~0.05 ms at 250 vertices).
  // Any reset() forgets the motion, and so does a solve without it (the next
  // solve that asks starts predicting one solve later); max_iterations = 0
  // never predicts.
  // Measured with one iteration per frame (docs/DECISIONS.md,
  // tests/test_frame_tracking.cpp): it keeps the baker's 250-vertex lion, whose
  // feet are single vertices at sharp tips, on track (worst end energy of a
  // frame 14.9 → 0.16; with a lagged factor a fold, 331, → 0.21). On the
  // smooth benchmark bars it makes one iteration per frame worse (mean end
  // energy 0.27 → 0.34 at 252 vertices, 0.31 → 0.67 at 504), hence off.
  bool predict_motion = false;
  // Lagged factorisation (the block Cholesky paths only): the factor is refreshed every
  // `refactor_interval` Gauss–Newton iterations (counted across solves, so
  // frames share it) and in between serves as the preconditioner of a conjugate
  // gradient solve of the current system. 1 = a fresh factor every iteration
  // (exact Gauss–Newton steps). A lagged step that needs more than
  // `max_cg_iterations` to reach `cg_tolerance` refreshes the factor instead.
  std::int32_t refactor_interval = 1;
  std::int32_t max_cg_iterations = 8;
  // Relative residual of the lagged solve. Loose on purpose: the line search
  // only needs a descent direction; on the coarse bar 3e-2 tracks as well as an
  // exact step (energy 0.1823 against 0.1824 after 400 frames) at 2/3 the CG cost.
  double cg_tolerance = 3e-2;
  // The dynamic mode (issue 25, solver_dynamics.cpp). Off (mass 0, the
  // default) every solve is quasi-static, bit for bit the solve without
  // it. On, a solve is one implicit-Euler step of the shell as an elastic
  // body:
  //   min over (x, α) of  (1/(2h²)) Σ_v m_v |x_v − x̂_v|² + E_shell(x, α) + the anchor terms,
  //   x̂ = x_t + h v_t + h² g,   m_v = mass · a_v,
  // a_v the vertex's share of the rest area (they sum to the vertex count,
  // over diag², as the placement anchor's), h = time_step. The velocity is
  // then v = (x_{t+1} − x_t) / h · exp(−damping · h), so damping is a rate
  // per second and the decay does not depend on the frame rate. The mass
  // term is diagonal in the x block: no fill. Implicit, so stable for any h.
  // Ears, tails and bellies lag, overshoot and swing; with one iteration a
  // frame the step is the first Gauss–Newton iterate of the implicit step.
  // The velocity is zeroed, so that the body is not thrown, by any reset,
  // by a frame that took the shadow or restarted from the fitted blend (a
  // jump that corrects a wrong pose, not motion), by a teleport (a hard
  // handle moving more than kTeleportDiagonals in one solve), by the first
  // solve after a create or a reset (a spawn: the move from the rest pose
  // places the body, which ends that frame at rest), and by a quasi-static
  // solve (mass 0 stops the body). On a model with mass the warm start is not
  // carried along the fitted blend (carry_warm_start): where the body coasts
  // to is the start. Positions, x̂ and gravity are in the model's space
  // (Instance: after the root transform); the model's frame may move
  // (set_frame_motion: an Instance's root transform), and the body is then
  // carried through that motion, the world being the inertial frame.
  struct Dynamics {
    static constexpr double kMaxMass = 1e8;
    static constexpr double kMaxTimeStep = 1.0;      // seconds
    static constexpr double kMaxDampingRate = 1e4;   // per second
    static constexpr double kMaxGravity = 1e8;       // model units per second², each axis
    static constexpr double kTeleportDiagonals = 0.25;
    static constexpr std::int32_t kMaxInternalSteps = 64;
    double mass = 0.0;               // 0: quasi-static
    double time_step = 1.0 / 60.0;   // h, seconds: the game's frame time (> 0 when mass > 0)
    double damping = 0.0;            // per second: 0 keeps the motion, 10 loses 15% of it a 60 Hz frame
    Vec3 gravity = Vec3::Zero();     // model units per second², in the model's space
    // A fixed internal step: a frame longer than max_step is made of
    // ceil(time_step / max_step) implicit steps of equal length (at most
    // kMaxInternalSteps), the handles moving across them as in `substeps`,
    // each at least one Gauss–Newton iteration. Implicit Euler leaves a mode
    // of frequency ω about exp(−π ω h) of its amplitude a period, so the motion depends on
    // the frame rate unless ω h is small: with the same internal step, 30,
    // 60 and 120 Hz frames give the same motion (tests/test_dynamics.cpp,
    // tests/test_dynamic_playback.cpp; each internal step starts as a frame
    // does: its own Levenberg–Marquardt ν and α regulariser centre).
    // It costs one step a substep. 0: one step a frame.
    double max_step = 0.0;
  };
  Dynamics dynamics;
};

// The settings of one game frame (DESIGN.md §4): warm started from the last
// frame, a budget of Gauss–Newton iterations instead of a solve to
// convergence, plus the shadow's iterations (shadow_interval,
// shadow_iterations). The budget is deterministic: at most `iterations`
// warm iterations, ending early once one lowers the energy by less than
// `tolerance` of it (SolveResult::iterations says how many ran, converged
// whether the test was met); SolveSettings::time_limit_ms adds a wall-clock
// cap that is not. The default is one iteration: on the truth sets more warm
// iterations a frame converge deeper into the warm trajectory's own valley
// and are mostly no nearer the truth (2, 4 and 8 a frame: 0.90–1.17× one's
// held-out error on six sets and levels, worse on four), while more shadow
// iterations are (3 a frame: 0.87–0.98×, 6: 0.81–0.97×, on all six), at the
// cost of an iteration each (BENCHMARKS.md,
// "A frame's cost by phase, and its budget"). A game that can spend more
// per character raises shadow_iterations first.
inline SolveSettings frame_settings(std::int32_t iterations = 1, double tolerance = SolveSettings{}.energy_tolerance) {
  SolveSettings s;
  s.max_iterations = iterations;
  s.energy_tolerance = tolerance;
  return s;
}

struct SolveInput {
  std::span<const Vec3> handle_targets;  // one per hard handle, in SolverConfig order
  std::span<const Vec3> soft_targets;    // one per soft handle (or empty: none active)
  std::span<const double> soft_weights;  // one per soft handle (or empty)
  // One per example (empty: keep current). Fixed-α mode: the weights to reach.
  // Example-driven mode: the starting guess for this solve.
  std::span<const double> alpha;
  // Optional, caller-owned: the energy after each accepted iteration is written
  // here (as many as fit; SolveResult::iterations says how many were made).
  std::span<double> energy_trace;
};

// A frame's cost by phase (issue 32), wall-clock milliseconds, each counted
// once. The first four are the Gauss–Newton iterations', the warm
// trajectory's and the shadow's together; line_search_ms is every energy
// evaluation of an iteration outside its assembly (the line search, its
// expansion) and the motion prediction's check. start_ms: the restart test
// (its fits, blends and energy evaluations). shadow_ms: the shadow beyond its
// iterations (its fit and start). solve_ms: the whole Solver::solve, the
// others' sum plus the checks and bookkeeping. frame_fit_ms (Instance::solve:
// the coarse frames and the upsamplers' weights) and upsample_ms (FrameJob:
// the CPU upsampler or its phase 1) are the playback layer's; a bare Solver
// leaves them 0.
struct SolveTimings {
  double assembly_ms = 0, factorization_ms = 0, back_substitution_ms = 0, line_search_ms = 0;
  double start_ms = 0, shadow_ms = 0, solve_ms = 0;
  double frame_fit_ms = 0, upsample_ms = 0;
  std::int32_t factorizations = 0;   // numeric factorisations made
  std::int32_t cg_iterations = 0;    // conjugate-gradient iterations of lagged steps
};

struct SolveResult {
  Status status;
  bool converged = false;      // a stopping test was met (energy decrease or step size)
  bool time_limited = false;   // SolveSettings::time_limit_ms stopped the warm iterations
  // No step lowered the energy even under heavy damping: the solve is stuck
  // (a poor local minimum or a crushed triangle); converged is false then.
  bool stalled = false;
  std::int32_t iterations = 0;
  double initial_energy = 0;   // at the start of the solve (after the handles moved)
  double energy = 0;           // total, = stretch + bend + soft + regulariser + anchor + inertia + region
  double stretch_energy = 0, bend_energy = 0, soft_energy = 0, regularizer_energy = 0, anchor_energy = 0;
  double region_energy = 0;    // the region smoothness and prior (0 with one region)
  double inertia_energy = 0;   // the dynamic mode's mass term (SolveSettings::dynamics), 0 when off
  bool teleported = false;     // dynamic mode: a hard handle jumped, the velocity was zeroed
  double max_handle_error = 0; // largest |x_v − target| over hard and active soft handles
  double damping = 0;          // final Levenberg–Marquardt ν
  // Quality at run time. blend_energy: the energy (without the α
  // regulariser) of the linear blend fitted to this solve's targets (with α
  // given: the blend at that α), or -1 when it was not computed
  // (restart_from_blend off, or no handles and no α). restarted: the solve
  // started from that blend, not from the warm start (plain or carried).
  // far_above_blend: the solve ended above twice that energy; it cannot
  // happen while the restart test is on and substeps is 1, and it misses a
  // warm solve stuck below the blend's start (issue 22): the shadow's flag
  // below is the one to watch.
  double blend_energy = -1.0;
  bool restarted = false;
  bool far_above_blend = false;
  // The shadow (SolveSettings::shadow_interval), on solves where it stepped:
  // reference_energy is its energy after its iterations (stretch + bend +
  // soft + anchor, what a fresh solve of these targets reaches so far; −1 on
  // solves where it did not step). far_above_reference: the warm solution
  // ended above twenty times that, so it was a wrong pose (one iteration a
  // frame lags a converging shadow by up to 10x on clean playback of the
  // truth sets, a stuck pose sits 100 to 1000x above it); with adopt_shadow the
  // solve then returned the shadow's instead (took_shadow), and the pose may
  // jump. An engine that turns adoption off can reset() on this flag.
  double reference_energy = -1.0;
  bool far_above_reference = false;
  bool took_shadow = false;
  std::int32_t shadow_iterations = 0;
  SolveTimings timings;
};

class SHELLIK_API Solver : public AllocatedObject {
 public:
  static Status create(const ShellModel& model, const SolverConfig& config,
                       std::unique_ptr<Solver>* out);
  // The elimination order create() would choose for this model with
  // `fixed_vertices` (hard handles and frozen vertices) out of the unknowns:
  // the free vertices in the better of AMD's and reverse Cuthill–McKee's
  // order of their graph, then the fixed ones. For a baker to store
  // (SolverConfig::elimination_order); a solver fixing the same vertices then
  // factors exactly as if it had chosen itself, and one fixing others keeps
  // the order restricted to its free vertices. An offline call: it allocates
  // outside the allocator hook.
  static Status plan_elimination_order(const ShellModel& model, std::span<const std::int32_t> fixed_vertices,
                                       std::vector<std::int32_t>* old_of_new);
  // Whether this build has `linear` (kCholmod needs SHELLIK_WITH_CHOLMOD).
  static bool has_linear_solver(LinearSolver linear);
  ~Solver();
  Solver(const Solver&) = delete;
  Solver& operator=(const Solver&) = delete;

  // Handle targets (hard and soft) may lie at most this many bbox diagonals
  // from the centre of the model's rest bounding box; solve() refuses
  // farther ones (kOutOfReach, nothing changed). Beyond that, poses
  // lose float precision in the upsampler's output and blow up the state.
  static constexpr double kMaxTargetDiagonals = 1000.0;
  // The same reach for the example weights: |α_i| at most this (an example's
  // offsets are at most about a diagonal, so the blend stays within the
  // targets' reach), and for soft weights: w · diag² at most kMaxSoftWeight.
  // Refused with ErrorCode::kOutOfReach before anything changes.
  static constexpr double kMaxExampleWeight = 1000.0;
  static constexpr double kMaxSoftWeight = 1e12;
  // How far p is from the centre of the model's rest bounding box, in bbox
  // diagonals: what solve() compares with kMaxTargetDiagonals.
  double reach_diagonals(const Vec3& p) const;

  SolveResult solve(const SolveInput& input, const SolveSettings& settings = {});
  // The checks solve() makes of its settings (ranges, finite values).
  static Status validate_settings(const SolveSettings& settings);

  // Back to rest with α = 0 (teleports, cuts), or to a given pose and α.
  void reset();
  Status reset(std::span<const Vec3> positions, std::span<const double> alpha);
  // Cold start for example-driven posing: picks α by fitting a linear blend of
  // the example poses (in their common frame) to the handle targets (in the
  // same frame) in least squares, with a ridge (relative to the examples'
  // handle motion) so that examples the handles cannot tell apart stay small
  // (0.1 beat 1e-3 and 0.3 on the lion's leave-one-out test), and sets the
  // positions to that blend, x = rest + Σ α_i (X_i − rest). The next solve()
  // then only has to correct the blend's distortions instead of discovering α
  // from rest, where Gauss–Newton keeps α near 0 (DESIGN.md §4). No rigid
  // pre-alignment: when the targets are a pose's handles, a rigid map of the
  // rest handles onto them is wrong (issue 12). Allocation-free.
  Status reset_to_fitted_blend(std::span<const Vec3> handle_targets, double ridge = 0.1);
  // Positions to the linear blend of the examples with the given
  // weights, x = rest + Σ α_i (X_i − rest), and α to them: the start for an
  // interpolation solve far from rest (the blend is exact at α = e_i).
  Status reset_to_blend(std::span<const double> alpha);

  // The dynamic mode in a moving frame: the model's frame moved since the
  // last solve, x_new = rotation · x_old + translation (new_from_old; an
  // Instance passes its root transform's change). The next dynamic solve
  // carries the body's last positions and velocity into the new frame,
  // spread evenly over its internal steps, so that the frame's acceleration
  // is felt (a character that stops swings its ears forward) and a frame in
  // steady motion is not. Replaces an earlier call; a quasi-static solve or
  // a reset drops it. A move of more than kTeleportDiagonals or a turn of
  // more than kTeleportRadians is a teleport of the frame: the body starts
  // the next solve at rest. Refused, changing nothing: non-finite values or
  // a rotation that is not one (kNonFiniteInput, kInvalidArgument).
  static constexpr double kTeleportRadians = 1.0;
  Status set_frame_motion(const Eigen::Matrix3d& rotation, const Vec3& translation);

  std::span<const Vec3> positions() const;
  // The example weights, k of them: with regions, their area-weighted mix
  // over the body (ShellModel::mean_alpha).
  std::span<const double> alpha() const;
  // Per region (R · k, region-major: region_alpha()[r · k + i]); alpha() with one region.
  std::span<const double> region_alpha() const;
  // The dynamic mode's velocity per vertex (SolveSettings::dynamics), model
  // units per second; zero after a reset, a teleport, and while it is off.
  std::span<const Vec3> velocities() const;
  const ShellModel& model() const;

  // Bytes held by this solver (pattern, factor, work space), excluding the model.
  std::size_t memory_bytes() const;

  struct SHELLIK_HIDDEN Impl;  // internal, also in a shared runtime (export.h)

 private:
  explicit Solver(std::unique_ptr<Impl> impl);
  static Status create_checked(const ShellModel& model, const SolverConfig& config, std::unique_ptr<Solver>* out);
  std::unique_ptr<Impl> impl_;
};

}  // namespace shellik

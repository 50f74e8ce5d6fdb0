// One character playing an Asset (DESIGN.md §8): all mutable per-character
// state, allocated in create(). Many instances share one Asset; instances on
// different threads need no locks. A frame is
//
//   set targets  →  solve (coarse Gauss–Newton, warm started)  →  fit frames  →  upsample
//
// and FrameJob (frame_job.h) packs the whole frame into one job for an
// engine's scheduler.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "shellik/asset.h"
#include "shellik/export.h"
#include "shellik/fast_upsample.h"
#include "shellik/solver.h"
#include "shellik/status.h"
#include "shellik/upsample.h"

namespace shellik {

// Which CPU upsampler Instance::upsample (and FrameJob) runs. kFast: the
// SIMD path of fast_upsample.h, within a tested tolerance of the reference
// (positions 1e-5 of the diagonal, normals 0.25 degrees; docs/DECISIONS.md,
// "Fast CPU upsampler"), about 6x faster on a large mesh; its layout is built
// once per asset level by the first such Instance (AssetLevel::fast_upsample).
// kReference: upsample.h's UpsampleJob, the definition, for tests and
// debugging; nothing is built for it.
enum class CpuUpsampler : std::uint8_t { kFast = 0, kReference = 1 };

struct InstanceConfig {
  std::uint32_t level = 0;        // level of detail (Asset::level_count() levels, 0 = finest)
  // Example-driven (MeshIK-style): α is solved from the targets. Otherwise α is
  // given per frame (interpolation and extrapolation of the examples).
  bool solve_alpha = true;
  LinearSolver linear_solver = LinearSolver::kBlockCholesky;
  CpuUpsampler upsampler = CpuUpsampler::kFast;
  // Handles (Asset::find_handle) whose targets are soft: their vertices stay
  // unknowns, pulled toward the target with the weight the target carries
  // (HandleTarget::weight), instead of being placed exactly. For what an
  // engine knows only roughly: the hips or the root from its character
  // transform, a hand near a prop. Every other target handle is hard. A soft
  // handle starts off (weight 0) until a target gives it a weight. Frozen
  // handles cannot be soft; a vertex in a soft and a hard handle is refused.
  // Read during create() only.
  std::span<const std::int32_t> soft_handles{};
};

// A target for one handle (a named vertex set of the asset).
struct HandleTarget {
  enum class Kind : std::uint8_t {
    kPoint = 0,      // translate the handle so that its rest centroid lands on `point`
    kTransform = 1,  // place each handle vertex at `transform` · (its rest position)
  };
  // [R | t] without Eigen's alignment (DontAlign): 12 doubles is a multiple
  // of 32 bytes, which Eigen aligns to 32 under AVX and to 16 without, so an
  // engine built with -mavx (or -march=native) against a library built
  // without would see another HandleTarget. Unaligned, its layout is one on
  // every build (the static_asserts below; tests/abi checks under AVX2).
  using Transform = Eigen::Matrix<double, 3, 4, Eigen::DontAlign>;
  std::int32_t handle = -1;  // Asset::find_handle(name)
  Kind kind = Kind::kPoint;
  Vec3 point = Vec3::Zero();
  Transform transform = Transform::Identity();  // [R | t]
  // How hard the target pulls. kHard (the default): the handle is placed
  // exactly, which only a hard handle can be. On a soft handle
  // (InstanceConfig::soft_handles) a finite weight w >= 0 adds
  //   w · mean over the handle's vertices of |x_v − t_v|² / diag²
  // to the shell energy (diag: the level's rest bounding-box diagonal), the
  // units of the placement anchor's η per vertex; 0 turns it off. Refused
  // before anything changes: NaN, negative, w above Solver::kMaxSoftWeight,
  // a finite weight on a hard handle, kHard on a soft one.
  static constexpr double kHard = std::numeric_limits<double>::infinity();
  double weight = kHard;
};
// One layout whatever the vectorisation flags (an engine's spans of targets
// cross into the library).
static_assert(alignof(HandleTarget) == 8 && sizeof(HandleTarget) == 136,
              "HandleTarget's layout must not depend on the build's SIMD flags");

class SHELLIK_API Instance : public AllocatedObject {
 public:
  static Status create(const Asset& asset, const InstanceConfig& config, std::unique_ptr<Instance>* out);
  ~Instance();
  Instance(const Instance&) = delete;
  Instance& operator=(const Instance&) = delete;

  // The character's placement in the game's world (world_from_model, a
  // rotation and a translation; identity at creation): what an engine knows
  // as the root motion. Targets given afterwards are in world space and are
  // brought into model space, the frame the examples share, where the solve
  // happens: the placement anchor (SolveSettings::placement_anchor) and the
  // fitted blend need the targets there. Every output (coarse_positions,
  // frames, upsample) stays in model space; draw it with this transform.
  // Targets already set keep their model-space positions. In the dynamic
  // mode (SolveSettings::dynamics) the world is the inertial frame: the
  // root's change since the last solve is the frame's motion the body is
  // carried through (Solver::set_frame_motion), so a character that starts,
  // stops or turns swings its painted parts; a root that jumps more than a
  // quarter diagonal (or turns more than a radian) in one solve is a
  // teleport, and the body starts at rest.
  Status set_root_transform(const Eigen::Isometry3d& world_from_model);
  // By value: an Isometry3d (a 4x4 of doubles) is 32-byte aligned under
  // AVX and 16-byte without, so a reference into the library's Instance
  // could be misaligned for an engine built with other SIMD flags.
  Eigen::Isometry3d root_transform() const;
  // The engine's character transform as a soft rigid target (issue 22): a
  // kTransform target that holds handle `handle` (the hips or the pelvis,
  // listed in InstanceConfig::soft_handles) where root_transform() carries
  // its rest pose, with `weight` (HandleTarget::weight). It joins the
  // placement anchor where the engine knows the root only roughly; a hard
  // rigid patch is worse, because no patch of a body is rigid (issue 12).
  // Pass it to set_targets() or a FrameJob like any target (checked there).
  HandleTarget root_target(std::int32_t handle, double weight) const;

  // Moves some handles' targets (world space, see set_root_transform); the
  // others keep theirs (at first: rest). Frozen handles cannot be moved.
  // Checks everything before changing anything: a refused call leaves the
  // instance bit-identical. Refused: unknown or frozen handles, non-finite
  // values, and targets that would put a handle vertex farther than
  // Solver::kMaxTargetDiagonals (1000) bbox diagonals from the centre of the
  // rest bounding box (model space), where float outputs lose all precision.
  Status set_targets(std::span<const HandleTarget> targets);
  // The checks set_targets() makes, without changing anything.
  Status validate_targets(std::span<const HandleTarget> targets) const;

  // Solves one frame and fits the coarse frames. `alpha` (fixed-α instances
  // only, one per example) is the blend to show. The first solve after
  // create() or reset() is a cold start: the pose starts from the linear
  // blend of the examples fitted to the targets (α given: that blend); later
  // solves start from the previous frame or, when it is lower in energy, from
  // a freshly fitted blend (SolveSettings::restart_from_blend). The result's
  // energy, blend_energy and far_above_blend tell how good the frame is.
  // Allocation-free.
  SolveResult solve(const SolveSettings& settings, std::span<const double> alpha = {});
  // The checks solve() makes of its arguments before it changes anything.
  Status validate_solve(const SolveSettings& settings, std::span<const double> alpha = {}) const;
  void reset();  // the next solve is a cold start (a teleport, a cut)
  // Shows example `example` exactly, in the examples' frame: the coarse pose
  // and α = e_i, the handle targets where the example has them, the frames
  // fitted; upsample() then gives the example on the render mesh. For tools
  // (previews, the demo's linear-blend baseline) and as a warm start.
  Status pose_example(std::uint32_t example);

  // Refinement, the paper's hierarchical optimisation carried one step
  // further: the next solve() starts from `coarser`'s last solution instead of
  // a cold start. That solution is carried to this level's vertices by the
  // coarser level's frames and the examples' detail (the upsampler's first
  // pass), and its α and handle targets are copied. For a full-resolution
  // pose (a still, an offline pass), bake with a level count of at least the
  // mesh's vertex count, which keeps the whole shell as level 0; solve the
  // coarsest level, then start_from() and solve() one level finer at a time.
  // The start is much closer than a cold start (the lion at full resolution:
  // energy 5 against 940) and exact at α = e_i; the iterations it saves are
  // few, since the solve's tail costs most of them (BENCHMARKS.md,
  // FullRes/*/hierarchical). `coarser` must play the same asset at a coarser
  // level (a larger level index) and have solved since its last reset() or
  // start_from(); no other thread may modify it meanwhile. Until the next
  // solve(), this instance's frames() and upsample() still show its previous
  // pose. Allocation-free; a refused call changes nothing.
  Status start_from(const Instance& coarser);

  // The CPU upsampler of the config (CpuUpsampler): render-mesh positions
  // and (optionally) normals, render_vertex_count() each, into caller-owned
  // spans. It uses the instance's scratch: one call at a time per instance
  // (like solve()). Refused without changing anything: wrong span sizes.
  // Write-only: no element of either span is read (reference or fast).
  // A non-finite output (a pose near float range) is kNumericalFailure, the
  // spans then partly written. Allocation-free.
  Status upsample(std::span<Float3> positions, std::span<Float3> normals) const;

  // The fast upsampler split into ranges, for an engine that spreads one
  // character over its threads (kFast instances; fast_upsample.h):
  //
  //   instance.prepare_upsample();                        phase 1, once per frame, after solve()
  //                                                       (or FrameJob::prepare_ranges)
  //   instance.upsample_positions_job(b, e, pos).run();   phase 2, disjoint ranges, any threads
  //   -- every range of phase 2 done --
  //   instance.upsample_normals_job(b, e, nrm).run();     phase 3, disjoint ranges, any threads
  //
  // Any split gives the bits of upsample(). No call reads the spans it
  // writes (positions, normals): they may be an engine's write-only mapping;
  // phase 3 reads the positions the instance kept in phase 2. The jobs read the instance's
  // prepared state: no solve(), reset() or prepare_upsample() of this
  // instance until its ranges are done. On a kReference instance
  // prepare_upsample() is refused and the jobs have no layout (their
  // validate() refuses them).
  Status prepare_upsample() const;
  UpsamplePositionsJob upsample_positions_job(std::uint32_t begin, std::uint32_t end,
                                              std::span<Float3> positions) const;
  UpsampleNormalsJob upsample_normals_job(std::uint32_t begin, std::uint32_t end, std::span<Float3> normals) const;
  CpuUpsampler upsampler() const;
  // The level's shared fast layout (kFast), else nullptr.
  const UpsampleLayout* upsample_layout() const;

  const Asset& asset() const;
  std::uint32_t level() const;
  const SolverConfig& solver_config() const;
  std::span<const Vec3> coarse_positions() const;
  // The dynamic mode's velocity per coarse vertex (SolveSettings::dynamics):
  // zero until a dynamic frame moves it, and after a reset or a teleport.
  std::span<const Vec3> velocities() const;
  // The example weights: with regions (issue 31), their area-weighted mix over the body.
  std::span<const double> alpha() const;
  std::span<const float> alpha_float() const;   // what the upsamplers take
  // Regions (issue 31): how many this level has (1: one global α), the
  // weights per region (region_count() × examples, region-major), and per
  // coarse vertex (coarse vertices × examples, vertex-major, float: what the
  // upsamplers and the GPU pass take; empty with one region).
  std::int32_t region_count() const;
  std::span<const double> region_alpha() const;
  std::span<const float> coarse_alpha_float() const;
  std::span<const CoarseFrame> frames() const;  // what the upsamplers take
  std::size_t memory_bytes() const;             // all of this instance's state

  struct SHELLIK_HIDDEN Impl;  // internal, also in a shared runtime (export.h)

 private:
  explicit Instance(std::unique_ptr<Impl> impl);
  static Status create_checked(const Asset& asset, const InstanceConfig& config, std::unique_ptr<Instance>* out);
  std::unique_ptr<Impl> impl_;
};

}  // namespace shellik

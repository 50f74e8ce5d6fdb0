#include "shellik/instance.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string_view>

#include "shellik/frame_job.h"
#include "shellik/frames.h"
#include "shellik/allocator.h"

namespace shellik {

struct Instance::Impl : AllocatedObject {
  const Asset* asset = nullptr;
  const AssetLevel* level = nullptr;
  std::uint32_t level_index = 0;
  SolverConfig config;
  Vector<std::int32_t> hard;             // coarse vertices, the solver's hard handles
  Vector<std::int32_t> soft;             // coarse vertices, the solver's soft handles
  Vector<std::uint8_t> handle_soft;      // per handle: its targets are soft (InstanceConfig::soft_handles)
  // Per handle-vertex entry: index into `hard`, or into `soft` for a soft handle's entries.
  Vector<std::uint32_t> entry_hard;
  Vector<Vec3> handle_centroid;          // per handle: rest centroid of its coarse vertices
  Vector<Vec3> targets;                  // per hard handle
  Vector<Vec3> soft_targets;             // per soft vertex, model space
  Vector<double> soft_weights;           // per soft vertex, the solver's (1/length²); 0: off
  Vector<Vec3> scratch_targets, scratch_positions;
  Vector<Vec3> handle_rest;              // per hard handle: its rest position
  Eigen::Isometry3d model_from_world = Eigen::Isometry3d::Identity();  // inverse of the root transform
  Eigen::Isometry3d world_from_model = Eigen::Isometry3d::Identity();
  // The root transform at the last solve: its change is the frame's motion
  // that the dynamic mode carries the body through (Solver::set_frame_motion).
  Eigen::Isometry3d world_from_model_solved = Eigen::Isometry3d::Identity();
  Vector<double> zero_alpha;
  Vector<float> alpha_f;
  // Regions: each coarse vertex's own mix (vertex-major), and one vertex's in double.
  Vector<float> coarse_alpha_f;
  Vector<double> vertex_mix;
  Vector<CoarseFrame> frames;
  mutable Vector<Float3> shell_scratch;  // the reference upsampler's, and start_from's
  CpuUpsampler upsampler = CpuUpsampler::kFast;
  const UpsampleLayout* fast_layout = nullptr;  // kFast: the level's, shared
  mutable UpsampleFrame fast_frame;             // kFast: phase 1's output, this character's
  std::unique_ptr<Solver> solver;
  bool cold = true;         // the next solve starts from a fitted blend
  bool frames_cold = true;  // the next frame fit starts from the exact polar decomposition

  // Where target `t` of handle `h` puts the handle vertex with rest position `r`, in model space.
  Vec3 model_target(const HandleTarget& t, std::uint32_t h, const Vec3& r, const Eigen::Matrix3d& to_model_linear,
                    const Vec3& to_model_shift) const {
    return t.kind == HandleTarget::Kind::kPoint
               ? Vec3(r + (to_model_linear * t.point + to_model_shift - handle_centroid[h]))
               : Vec3(to_model_linear * (t.transform.leftCols<3>() * r + t.transform.col(3)) + to_model_shift);
  }

  // The solver's α for the upsamplers, and the coarse frames of its pose.
  Status fit_frames() {
    const auto a = solver->alpha();
    for (std::size_t i = 0; i < alpha_f.size(); ++i) {
      alpha_f[i] = static_cast<float>(a[i]);
      // What the upsamplers (CPU and GPU) take must be finite: never an ok
      // frame with an infinite weight (issue 22).
      if (!std::isfinite(alpha_f[i]))
        return Status::error(ErrorCode::kNumericalFailure, "instance: example weight %zu (%g) is beyond float range",
                             i, a[i]);
    }
    if (!coarse_alpha_f.empty()) {
      const std::size_t k = alpha_f.size();
      const auto region_alpha = solver->region_alpha();
      for (std::int32_t j = 0; j < level->model.vertex_count(); ++j) {
        level->model.vertex_alpha(j, region_alpha, vertex_mix.data());
        for (std::size_t i = 0; i < k; ++i) {
          float& out = coarse_alpha_f[static_cast<std::size_t>(j) * k + i];
          out = static_cast<float>(vertex_mix[i]);
          if (!std::isfinite(out))
            return Status::error(ErrorCode::kNumericalFailure,
                                 "instance: example weight %zu of coarse vertex %d (%g) is beyond float range", i, j,
                                 vertex_mix[i]);
        }
      }
    }
    FrameFitJob fit;
    fit.rest = level->model.rest_positions();
    fit.ring_offsets = level->ring_offsets;
    fit.ring_vertices = level->ring_vertices;
    fit.deformed = solver->positions();
    fit.frames = frames;
    fit.max_iterations = frames_cold ? 16 : 8;
    fit.cold_start = frames_cold;  // far from rest: start from the exact polar decomposition
    frames_cold = false;
    return fit.run();
  }
};

Instance::Instance(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Instance::~Instance() = default;

Status Instance::create(const Asset& asset, const InstanceConfig& config, std::unique_ptr<Instance>* out) {
  try {
    return create_checked(asset, config, out);
  } catch (const std::bad_alloc&) {
    return Status::error(ErrorCode::kOutOfMemory, "instance: out of memory (the allocator returned no block)");
  }
}

Status Instance::create_checked(const Asset& asset, const InstanceConfig& config, std::unique_ptr<Instance>* out) {
  if (out == nullptr) return Status::error(ErrorCode::kInvalidArgument, "instance: output is null");
  if (config.level >= asset.level_count())
    return Status::error(ErrorCode::kInvalidArgument, "instance: level %u of an asset with %u levels", config.level,
                         asset.level_count());
  if (config.upsampler != CpuUpsampler::kFast && config.upsampler != CpuUpsampler::kReference)
    return Status::error(ErrorCode::kInvalidArgument, "instance: unknown CPU upsampler %u",
                         static_cast<unsigned>(config.upsampler));
  auto impl = std::make_unique<Impl>();
  Impl& m = *impl;
  m.asset = &asset;
  m.level = &asset.level(config.level);
  m.level_index = config.level;
  const ShellModel& model = m.level->model;
  const auto rest = model.rest_positions();

  // Every handle vertex (target or frozen) is a hard handle of the solver,
  // but those of soft handles (config.soft_handles), which are its soft
  // handles; a frozen one simply keeps its rest target. A vertex in two
  // target handles of one kind is one handle: the target set most recently
  // wins. A vertex in a frozen and a target handle, or in a soft and a hard
  // one, is refused (it could not be both).
  m.handle_soft.assign(asset.handle_count(), 0);
  for (std::size_t i = 0; i < config.soft_handles.size(); ++i) {
    const std::int32_t h = config.soft_handles[i];
    if (h < 0 || static_cast<std::uint32_t>(h) >= asset.handle_count())
      return Status::error(ErrorCode::kInvalidArgument, "instance: soft handle %zu is %d; the asset has %u handles", i,
                           h, asset.handle_count());
    if (asset.handle_kind(static_cast<std::uint32_t>(h)) == asset::HandleKind::kFrozen) {
      const std::string_view name = asset.handle_name(static_cast<std::uint32_t>(h));
      return Status::error(ErrorCode::kInvalidArgument, "instance: soft handle %zu ('%.*s') is frozen", i,
                           static_cast<int>(name.size()), name.data());
    }
    m.handle_soft[static_cast<std::size_t>(h)] = 1;
  }
  // Per vertex: its slot in `hard` or `soft`, and its role (1 hard target, 2 frozen, 3 soft).
  Vector<std::int32_t> slot_of(static_cast<std::size_t>(model.vertex_count()), -1);
  Vector<std::uint8_t> role_of(slot_of.size(), 0);
  m.entry_hard.resize(m.level->handle_vertices.size());
  m.handle_centroid.assign(asset.handle_count(), Vec3::Zero());
  for (std::uint32_t h = 0; h < asset.handle_count(); ++h) {
    const std::uint32_t first = asset.handle_first_vertex(h);
    const std::size_t count = asset.handle_shell_vertices(h).size();
    const std::uint8_t role = asset.handle_kind(h) == asset::HandleKind::kFrozen ? 2 : m.handle_soft[h] ? 3 : 1;
    for (std::size_t e = first; e < first + count; ++e) {
      const std::uint32_t c = m.level->handle_vertices[e];
      if (slot_of[c] < 0) {
        Vector<std::int32_t>& list = role == 3 ? m.soft : m.hard;
        slot_of[c] = static_cast<std::int32_t>(list.size());
        list.push_back(static_cast<std::int32_t>(c));
        role_of[c] = role;
      } else if (role_of[c] != role) {
        return Status::error(ErrorCode::kInvalidArgument,
                             "instance: shell vertex %u is in handles of two kinds (%s)",
                             asset.handle_shell_vertices(h)[e - first],
                             role_of[c] == 2 || role == 2 ? "frozen and target" : "soft and hard");
      }
      m.entry_hard[e] = static_cast<std::uint32_t>(slot_of[c]);
      m.handle_centroid[h] += rest[c];
    }
    m.handle_centroid[h] /= static_cast<double>(count);
  }
  for (std::int32_t v : m.soft) m.soft_targets.push_back(rest[static_cast<std::size_t>(v)]);
  m.soft_weights.assign(m.soft.size(), 0.0);
  for (std::int32_t v : m.hard) m.handle_rest.push_back(rest[static_cast<std::size_t>(v)]);
  m.targets = m.handle_rest;
  m.scratch_targets.resize(m.hard.size());
  m.scratch_positions.resize(rest.size());
  m.zero_alpha.assign(static_cast<std::size_t>(model.example_count()), 0.0);
  m.alpha_f.assign(m.zero_alpha.size(), 0.0f);
  if (model.region_count() > 1) {
    m.coarse_alpha_f.assign(static_cast<std::size_t>(model.vertex_count()) * m.zero_alpha.size(), 0.0f);
    m.vertex_mix.assign(m.zero_alpha.size(), 0.0);
  }
  m.frames.resize(rest.size());
  reset_frames(rest, m.frames);
  m.shell_scratch.resize(asset.shell_vertex_count());
  m.upsampler = config.upsampler;
  if (m.upsampler == CpuUpsampler::kFast) {
    // The first fast instance of the level builds its layout (the level's
    // binding was checked at open, so only the allocator can refuse).
    if (Status s = m.level->fast_upsample.get(m.level->upsample, &m.fast_layout); !s.ok()) return s;
    if (Status s = m.fast_frame.create(*m.fast_layout); !s.ok()) return s;
  }

  m.config.hard_handles = m.hard;
  m.config.soft_handles = m.soft;
  m.config.solve_alpha = config.solve_alpha && model.example_count() > 0;
  m.config.linear_solver = config.linear_solver;
  m.config.elimination_order = m.level->elimination_order;
  m.config.inertia = m.level->inertia;
  if (Status s = Solver::create(model, m.config, &m.solver); !s.ok()) return s;
  out->reset(new Instance(std::move(impl)));
  return Status::ok_status();
}

Status Instance::validate_targets(std::span<const HandleTarget> targets) const {
  const Impl& m = *impl_;
  const auto rest = m.level->model.rest_positions();
  const Eigen::Matrix3d to_model_linear = m.model_from_world.linear();
  const Vec3 to_model_shift = m.model_from_world.translation();
  for (std::size_t i = 0; i < targets.size(); ++i) {
    const HandleTarget& t = targets[i];
    if (t.handle < 0 || static_cast<std::uint32_t>(t.handle) >= m.asset->handle_count())
      return Status::error(ErrorCode::kInvalidArgument, "target %zu: no handle %d (the asset has %u)", i, t.handle,
                           m.asset->handle_count());
    const auto h = static_cast<std::uint32_t>(t.handle);
    const std::string_view name = m.asset->handle_name(h);
    if (m.asset->handle_kind(h) == asset::HandleKind::kFrozen)
      return Status::error(ErrorCode::kInvalidArgument, "target %zu: handle '%.*s' is frozen", i,
                           static_cast<int>(name.size()), name.data());
    if (t.kind != HandleTarget::Kind::kPoint && t.kind != HandleTarget::Kind::kTransform)
      return Status::error(ErrorCode::kInvalidArgument, "target %zu: unknown kind", i);
    if (!t.point.allFinite() || !t.transform.allFinite())
      return Status::error(ErrorCode::kNonFiniteInput, "target %zu (handle %d) is not finite", i, t.handle);
    if (std::isnan(t.weight))
      return Status::error(ErrorCode::kNonFiniteInput, "target %zu (handle '%.*s'): the weight is NaN", i,
                           static_cast<int>(name.size()), name.data());
    if (m.handle_soft[h] == 0 && t.weight != HandleTarget::kHard)
      return Status::error(ErrorCode::kInvalidArgument,
                           "target %zu (handle '%.*s'): weight %g on a hard handle (only soft handles, "
                           "InstanceConfig::soft_handles, take a weight)",
                           i, static_cast<int>(name.size()), name.data(), t.weight);
    if (m.handle_soft[h] != 0) {
      if (t.weight == HandleTarget::kHard || t.weight < 0.0)
        return Status::error(ErrorCode::kInvalidArgument,
                             "target %zu (handle '%.*s'): weight %g on a soft handle; it must be finite and >= 0", i,
                             static_cast<int>(name.size()), name.data(), t.weight);
      if (t.weight > Solver::kMaxSoftWeight)
        return Status::error(ErrorCode::kOutOfReach, "target %zu (handle '%.*s'): weight %g; at most %g are allowed",
                             i, static_cast<int>(name.size()), name.data(), t.weight, Solver::kMaxSoftWeight);
    }
    // The reach bound (Solver::kMaxTargetDiagonals), on every vertex the
    // target would place, in model space: the same test the solver makes.
    const std::uint32_t first = m.asset->handle_first_vertex(h);
    const std::size_t count = m.asset->handle_shell_vertices(h).size();
    for (std::size_t e = first; e < first + count; ++e) {
      const Vec3 p = m.model_target(t, h, rest[m.level->handle_vertices[e]], to_model_linear, to_model_shift);
      const double d = m.solver->reach_diagonals(p);
      if (!(d <= Solver::kMaxTargetDiagonals))
        return Status::error(ErrorCode::kOutOfReach,
                             "target %zu (handle '%.*s'): it puts a handle vertex %g bbox diagonals from the rest "
                             "bounding box's centre (model space); at most %g are allowed",
                             i, static_cast<int>(name.size()), name.data(), d, Solver::kMaxTargetDiagonals);
    }
  }
  return Status::ok_status();
}

Status Instance::set_targets(std::span<const HandleTarget> targets) {
  // Everything is checked before anything changes: a refused call leaves the targets as they were.
  if (Status s = validate_targets(targets); !s.ok()) return s;
  Impl& m = *impl_;
  const auto rest = m.level->model.rest_positions();
  const Eigen::Matrix3d to_model_linear = m.model_from_world.linear();
  const Vec3 to_model_shift = m.model_from_world.translation();
  for (const HandleTarget& t : targets) {
    const auto h = static_cast<std::uint32_t>(t.handle);
    const std::uint32_t first = m.asset->handle_first_vertex(h);
    const std::size_t count = m.asset->handle_shell_vertices(h).size();
    // Targets arrive in world space and are kept in model space.
    const bool soft = m.handle_soft[h] != 0;
    // A soft handle's weight per vertex, in the solver's units: the mean over
    // its vertices, over diag² (HandleTarget::weight).
    const double diagonal = m.level->model.bbox_diagonal();
    const double per_vertex = soft ? t.weight / (static_cast<double>(count) * diagonal * diagonal) : 0.0;
    for (std::size_t e = first; e < first + count; ++e) {
      const Vec3 p = m.model_target(t, h, rest[m.level->handle_vertices[e]], to_model_linear, to_model_shift);
      if (soft) {
        m.soft_targets[m.entry_hard[e]] = p;
        m.soft_weights[m.entry_hard[e]] = per_vertex;
      } else {
        m.targets[m.entry_hard[e]] = p;
      }
    }
  }
  return Status::ok_status();
}

Status Instance::validate_solve(const SolveSettings& settings, std::span<const double> alpha) const {
  const Impl& m = *impl_;
  const bool fixed_alpha = !m.config.solve_alpha;
  const std::size_t k = m.zero_alpha.size();
  const auto per_region = static_cast<std::size_t>(m.level->model.weight_count());
  // Fixed α: one weight per example (every region the same), or with
  // regions one per region and example.
  if (fixed_alpha && !(alpha.size() == k || (alpha.empty() && k == 0) || (per_region > k && alpha.size() == per_region)))
    return Status::error(ErrorCode::kInvalidArgument, "instance: %zu weights for %zu examples (%zu with regions)",
                         alpha.size(), k, per_region);
  if (!fixed_alpha && !alpha.empty())
    return Status::error(ErrorCode::kInvalidArgument,
                         "instance: an example-driven instance solves α itself; pass no weights");
  for (std::size_t i = 0; i < alpha.size(); ++i) {
    if (!std::isfinite(alpha[i]))
      return Status::error(ErrorCode::kNonFiniteInput, "instance: example weight %zu is not finite", i);
    // The reach of the weights (Solver::kMaxExampleWeight), here as well as
    // in the solve: the cold start moves the pose to the blend before it.
    if (!(std::abs(alpha[i]) <= Solver::kMaxExampleWeight))
      return Status::error(ErrorCode::kOutOfReach, "instance: example weight %zu is %g; at most %g in magnitude", i,
                           alpha[i], Solver::kMaxExampleWeight);
  }
  return Solver::validate_settings(settings);
}

SolveResult Instance::solve(const SolveSettings& settings, std::span<const double> alpha) {
  Impl& m = *impl_;
  SolveResult result;
  const bool fixed_alpha = !m.config.solve_alpha;
  const std::size_t k = m.zero_alpha.size();
  // Everything is checked before the cold start touches the pose.
  if (Status s = validate_solve(settings, alpha); !s.ok()) {
    result.status = s;
    return result;
  }
  if (m.cold && m.config.solve_alpha && !m.hard.empty()) {
    // Cold start: the blend of the examples fitted to the targets. The
    // targets are in model space (set_root_transform), the examples' own
    // frame, so no rigid pre-alignment: when the targets are a pose's
    // handles, a rigid map of the rest handles onto them is wrong (issue 12).
    if (Status s = m.solver->reset_to_fitted_blend(m.targets, settings.blend_ridge); !s.ok()) {
      result.status = s;
      return result;
    }
  } else if (m.cold && fixed_alpha && k > 0) {
    if (Status s = m.solver->reset_to_blend(alpha); !s.ok()) {
      result.status = s;
      return result;
    }
  }
  SolveInput input;
  input.handle_targets = m.targets;
  if (!m.soft.empty()) {
    input.soft_targets = m.soft_targets;
    input.soft_weights = m.soft_weights;
  }
  input.alpha = fixed_alpha ? alpha : std::span<const double>();
  if (settings.dynamics.mass > 0.0) {
    // The world is the inertial frame: the root's motion since the last
    // solve, as the model's frame seen from its new place (new_from_old).
    const Eigen::Isometry3d moved = m.model_from_world * m.world_from_model_solved;
    if (Status s = m.solver->set_frame_motion(moved.linear(), moved.translation()); !s.ok()) {
      result.status = s;
      return result;
    }
  }
  result = m.solver->solve(input, settings);
  if (!result.status.ok()) return result;
  m.world_from_model_solved = m.world_from_model;
  m.cold = false;
  // A restarted solve may land far from the last pose (an example's own
  // targets give that example exactly): the frames then start from the exact
  // polar decomposition, or the warm iteration lags and the example frame is
  // missed by up to 0.1% of the diagonal (issue 12).
  // The same after a switch to the shadow (issue 22), which can be as far.
  if (result.restarted || result.took_shadow) m.frames_cold = true;
  const auto fit_start = std::chrono::steady_clock::now();
  if (Status s = m.fit_frames(); !s.ok()) result.status = s;
  result.timings.frame_fit_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - fit_start).count();
  return result;
}

Status Instance::pose_example(std::uint32_t example) {
  Impl& m = *impl_;
  if (example >= m.zero_alpha.size())
    return Status::error(ErrorCode::kInvalidArgument, "pose_example: example %u of %zu", example, m.zero_alpha.size());
  Vector<double>& unit = m.zero_alpha;  // borrowed, restored below: no allocation
  unit[example] = 1.0;
  const Status s = m.solver->reset_to_blend(unit);
  unit[example] = 0.0;
  if (!s.ok()) return s;
  for (std::size_t j = 0; j < m.hard.size(); ++j) m.targets[j] = m.solver->positions()[static_cast<std::size_t>(m.hard[j])];
  m.world_from_model_solved = m.world_from_model;
  m.cold = false;
  m.frames_cold = true;  // the example may be far from the last pose
  return m.fit_frames();
}

Status Instance::set_root_transform(const Eigen::Isometry3d& world_from_model) {
  const Eigen::Matrix3d r = world_from_model.linear();
  if (!r.allFinite() || !world_from_model.translation().allFinite())
    return Status::error(ErrorCode::kNonFiniteInput, "root transform: not finite");
  if (!(r.transpose() * r).isIdentity(1e-6) || !(r.determinant() > 0.0))
    return Status::error(ErrorCode::kInvalidArgument,
                         "root transform: not a rotation and a translation (scale or shear is not allowed)");
  impl_->world_from_model = world_from_model;
  impl_->model_from_world = world_from_model.inverse(Eigen::Isometry);
  return Status::ok_status();
}

Eigen::Isometry3d Instance::root_transform() const { return impl_->world_from_model; }

HandleTarget Instance::root_target(std::int32_t handle, double weight) const {
  HandleTarget t;
  t.handle = handle;
  t.kind = HandleTarget::Kind::kTransform;
  t.transform = impl_->world_from_model.matrix().topRows<3>();
  t.weight = weight;
  return t;
}

void Instance::reset() {
  Impl& m = *impl_;
  m.world_from_model_solved = m.world_from_model;
  m.cold = true;
  m.frames_cold = true;
  m.solver->reset();
  reset_frames(m.level->model.rest_positions(), m.frames);
}

Status Instance::start_from(const Instance& coarser) {
  Impl& m = *impl_;
  const Impl& c = *coarser.impl_;
  if (c.asset != m.asset)
    return Status::error(ErrorCode::kInvalidArgument, "start_from: the coarser instance plays another asset");
  if (c.level_index <= m.level_index)
    return Status::error(ErrorCode::kInvalidArgument,
                         "start_from: level %u is not coarser than this instance's level %u", c.level_index,
                         m.level_index);
  // frames_cold is set until a solve after create(), reset() or start_from():
  // only then do the coarser instance's frames and α describe a solution.
  if (c.frames_cold)
    return Status::error(ErrorCode::kInvalidArgument,
                         "start_from: the level-%u instance has not solved since its last reset or start_from",
                         c.level_index);
  // The coarser solution on every shell vertex (first upsampling pass), then
  // on this level's vertices, which are shell vertices too.
  UpsampleJob job;
  job.data = &c.level->upsample;
  job.frames = c.frames;
  job.alpha = c.alpha_f;
  job.coarse_alpha = c.coarse_alpha_f;
  job.shell_scratch = m.shell_scratch;
  if (Status s = job.run_shell_pass(); !s.ok()) return s;
  const std::span<const std::uint32_t> shell_of = m.level->shell_vertex;
  for (std::size_t v = 0; v < m.scratch_positions.size(); ++v) {
    const Float3& p = m.shell_scratch[shell_of[v]];
    m.scratch_positions[v] = Vec3(p.x, p.y, p.z);
  }
  if (Status s = m.solver->reset(m.scratch_positions, c.solver->alpha()); !s.ok()) return s;
  m.world_from_model_solved = m.world_from_model;
  // Handle targets: every level holds every handle vertex, in the same entry
  // order, at the same rest position, so the targets carry over entry by entry.
  // Soft handles too, where both instances have the same handle soft.
  for (std::uint32_t h = 0; h < m.asset->handle_count(); ++h) {
    const std::uint32_t first = m.asset->handle_first_vertex(h);
    const std::size_t count = m.asset->handle_shell_vertices(h).size();
    for (std::size_t e = first; e < first + count; ++e) {
      if (m.handle_soft[h] == 0 && c.handle_soft[h] == 0) {
        m.targets[m.entry_hard[e]] = c.targets[c.entry_hard[e]];
      } else if (m.handle_soft[h] != 0 && c.handle_soft[h] != 0) {
        m.soft_targets[m.entry_hard[e]] = c.soft_targets[c.entry_hard[e]];
        m.soft_weights[m.entry_hard[e]] = c.soft_weights[c.entry_hard[e]];
      }
    }
  }
  m.cold = false;
  m.frames_cold = true;
  return Status::ok_status();
}

Status Instance::upsample(std::span<Float3> positions, std::span<Float3> normals) const {
  const Impl& m = *impl_;
  if (m.upsampler == CpuUpsampler::kReference) {
    UpsampleJob job;
    job.data = &m.level->upsample;
    job.frames = m.frames;
    job.alpha = m.alpha_f;
    job.coarse_alpha = m.coarse_alpha_f;
    job.shell_scratch = m.shell_scratch;
    job.positions = positions;
    job.normals = normals;
    return job.run();
  }
  // The sizes before phase 1, so that a refused call writes nothing.
  const std::size_t n = m.fast_layout->render_vertex_count();
  if (positions.size() != n || (!normals.empty() && normals.size() != n))
    return Status::error(ErrorCode::kInvalidArgument,
                         "upsample: %zu positions and %zu normals for %zu render vertices (normals may be empty)",
                         positions.size(), normals.size(), n);
  if (Status s = prepare_upsample(); !s.ok()) return s;
  const auto count = static_cast<std::uint32_t>(n);
  if (Status s = upsample_positions_job(0, count, positions).run(); !s.ok()) return s;
  if (normals.empty()) return Status::ok_status();
  return upsample_normals_job(0, count, normals).run();
}

Status Instance::prepare_upsample() const {
  const Impl& m = *impl_;
  if (m.upsampler != CpuUpsampler::kFast)
    return Status::error(ErrorCode::kInvalidArgument,
                         "prepare_upsample: the instance runs the reference upsampler (InstanceConfig::upsampler)");
  UpsampleFrameJob job;
  job.layout = m.fast_layout;
  job.frames = m.frames;
  job.output = &m.fast_frame;
  return job.run();
}

UpsamplePositionsJob Instance::upsample_positions_job(std::uint32_t begin, std::uint32_t end,
                                                      std::span<Float3> positions) const {
  const Impl& m = *impl_;
  UpsamplePositionsJob job;
  if (m.upsampler == CpuUpsampler::kFast) {
    job.layout = m.fast_layout;
    job.frame = &m.fast_frame;
  }
  job.alpha = m.alpha_f;
  job.coarse_alpha = m.coarse_alpha_f;
  job.begin = begin;
  job.end = end;
  job.positions = positions;
  return job;
}

UpsampleNormalsJob Instance::upsample_normals_job(std::uint32_t begin, std::uint32_t end,
                                                  std::span<Float3> normals) const {
  const Impl& m = *impl_;
  UpsampleNormalsJob job;
  if (m.upsampler == CpuUpsampler::kFast) {  // else no layout: refused by validate()
    job.layout = m.fast_layout;
    job.frame = &m.fast_frame;
  }
  job.begin = begin;
  job.end = end;
  job.normals = normals;
  return job;
}

CpuUpsampler Instance::upsampler() const { return impl_->upsampler; }
const UpsampleLayout* Instance::upsample_layout() const { return impl_->fast_layout; }

const Asset& Instance::asset() const { return *impl_->asset; }
std::uint32_t Instance::level() const { return impl_->level_index; }
const SolverConfig& Instance::solver_config() const { return impl_->config; }
std::span<const Vec3> Instance::coarse_positions() const { return impl_->solver->positions(); }
std::span<const Vec3> Instance::velocities() const { return impl_->solver->velocities(); }
std::span<const double> Instance::alpha() const { return impl_->solver->alpha(); }
std::span<const float> Instance::alpha_float() const { return impl_->alpha_f; }
std::int32_t Instance::region_count() const { return impl_->level->model.region_count(); }
std::span<const double> Instance::region_alpha() const { return impl_->solver->region_alpha(); }
std::span<const float> Instance::coarse_alpha_float() const { return impl_->coarse_alpha_f; }
std::span<const CoarseFrame> Instance::frames() const { return impl_->frames; }

std::size_t Instance::memory_bytes() const {
  const Impl& m = *impl_;
  return sizeof(Impl) + m.solver->memory_bytes() +
         sizeof(Vec3) * (m.handle_centroid.size() + m.targets.size() + m.scratch_targets.size() +
                         m.scratch_positions.size() + m.handle_rest.size()) +
         sizeof(std::int32_t) * (m.hard.size() + m.soft.size()) + sizeof(std::uint32_t) * m.entry_hard.size() +
         sizeof(Vec3) * m.soft_targets.size() + sizeof(double) * m.soft_weights.size() + m.handle_soft.size() +
         sizeof(double) * (m.zero_alpha.size() + m.vertex_mix.size()) +
         sizeof(float) * (m.alpha_f.size() + m.coarse_alpha_f.size()) +
         sizeof(CoarseFrame) * m.frames.size() + sizeof(Float3) * m.shell_scratch.size() +
         (m.fast_layout != nullptr ? m.fast_frame.memory_bytes() - sizeof(UpsampleFrame) : 0);  // the layout is the level's
}

Status FrameJob::validate() const {
  if (instance == nullptr) return Status::error(ErrorCode::kInvalidArgument, "frame job: no instance");
  const std::size_t n = instance->asset().render_vertex_count();
  if (!positions.empty() && positions.size() != n)
    return Status::error(ErrorCode::kInvalidArgument, "frame job: %zu positions for %zu render vertices",
                         positions.size(), n);
  if (!normals.empty() && normals.size() != n)
    return Status::error(ErrorCode::kInvalidArgument, "frame job: %zu normals for %zu render vertices", normals.size(), n);
  if (positions.empty() && !normals.empty())
    return Status::error(ErrorCode::kInvalidArgument, "frame job: normals without positions");
  if (prepare_ranges && instance->upsampler() != CpuUpsampler::kFast)
    return Status::error(ErrorCode::kInvalidArgument,
                         "frame job: prepare_ranges on an instance that runs the reference upsampler");
  const std::size_t k = instance->asset().example_count();
  const std::size_t per_region = k * static_cast<std::size_t>(instance->region_count());
  if (instance->solver_config().solve_alpha ? !alpha.empty()
                                            : alpha.size() != k && !(per_region > k && alpha.size() == per_region))
    return Status::error(ErrorCode::kInvalidArgument,
                         "frame job: %zu example weights; this instance takes %zu (%s)", alpha.size(),
                         instance->solver_config().solve_alpha ? std::size_t{0} : k,
                         instance->solver_config().solve_alpha ? "it solves α itself" : "one per example, or per region and example");
  return Status::ok_status();
}

Status FrameJob::run() {
  result = SolveResult{};
  // Every check before the first change: a refused job leaves the instance as it was.
  if (Status s = validate(); !s.ok()) return result.status = s;
  if (Status s = instance->validate_targets(targets); !s.ok()) return result.status = s;
  if (Status s = instance->validate_solve(settings, alpha); !s.ok()) return result.status = s;
  if (Status s = instance->set_targets(targets); !s.ok()) return result.status = s;
  result = instance->solve(settings, alpha);
  if (!result.status.ok()) return result.status;
  const auto upsample_start = std::chrono::steady_clock::now();
  if (!positions.empty()) {
    if (Status s = instance->upsample(positions, normals); !s.ok()) return result.status = s;
  } else if (prepare_ranges) {
    if (Status s = instance->prepare_upsample(); !s.ok()) return result.status = s;
  }
  result.timings.upsample_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - upsample_start).count();
  return result.status;
}

}  // namespace shellik

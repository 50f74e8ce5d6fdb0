#include "shellik/baker/fidelity.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>

#include <Eigen/Cholesky>

#include "shellik/asset.h"
#include "shellik/baker/import.h"
#include "shellik/baker/import_skinned.h"
#include "shellik/features.h"
#include "shellik/frame_job.h"
#include "shellik/rigid_fit.h"

namespace shellik::baker {
namespace {

// What one measured method produced for every frame of one pass.
struct Pass {
  std::vector<std::int32_t> frame;  // per played frame: the clip's frame it shows (-1: the rest pose)
  std::vector<PoseError> plain, aligned;
  std::vector<double> energy;  // per frame, stretch + bend + anchor (solved rows only; NaN: carried)
  double iterations = 0;
  std::int32_t restarts = 0, shadow_takes = 0, alarms = 0;
};

// A played frame counts as held out when it shows a clip frame that is not an example.
bool held_out(const Pass& pass, std::size_t i, const std::vector<std::uint8_t>& is_example) {
  return pass.frame[i] >= 0 && !is_example[static_cast<std::size_t>(pass.frame[i])];
}
bool shows_example(const Pass& pass, std::size_t i, const std::vector<std::uint8_t>& is_example) {
  return pass.frame[i] >= 0 && is_example[static_cast<std::size_t>(pass.frame[i])];
}

// The energy a solve ended at, less the α regulariser (whose centre differs
// between a cold and a warm solve of the same frame).
double shape_energy(const SolveResult& r) { return r.stretch_energy + r.bend_energy + r.soft_energy + r.anchor_energy; }

ErrorStats held_out_stats(const Pass& pass, const std::vector<std::uint8_t>& is_example) {
  ErrorStats s;
  std::int32_t count = 0;
  for (std::size_t f = 0; f < pass.plain.size(); ++f) {
    if (!held_out(pass, f, is_example)) continue;
    s.mean += pass.plain[f].mean;
    s.aligned_mean += pass.aligned[f].mean;
    if (s.max_frame < 0 || pass.plain[f].max > s.max) {
      s.max = pass.plain[f].max;
      s.max_frame = pass.frame[f];
      s.max_vertex = pass.plain[f].max_vertex;
    }
    s.aligned_max = std::max(s.aligned_max, pass.aligned[f].max);
    ++count;
  }
  if (count > 0) {
    s.mean /= count;
    s.aligned_mean /= count;
  }
  return s;
}

FidelityRow make_row(const std::string& method, const std::string& start, const std::string& handles, std::int32_t loop,
                     std::int32_t level, std::int32_t level_vertices, const Pass& pass,
                     const std::vector<std::uint8_t>& is_example) {
  FidelityRow row;
  row.method = method;
  row.start = start;
  row.handles = handles;
  row.loop = loop;
  row.level = level;
  row.level_vertices = level_vertices;
  row.held_out = held_out_stats(pass, is_example);
  for (std::size_t f = 0; f < pass.plain.size(); ++f) {
    if (shows_example(pass, f, is_example)) row.example_max = std::max(row.example_max, pass.plain[f].max);
    row.frame_mean.push_back(pass.plain[f].mean);
  }
  row.mean_iterations = pass.plain.empty() ? 0.0 : pass.iterations / static_cast<double>(pass.plain.size());
  row.restarts = pass.restarts;
  row.shadow_takes = pass.shadow_takes;
  row.alarms = pass.alarms;
  if (pass.energy.size() == pass.plain.size() && !pass.energy.empty()) {
    double sum = 0;
    std::int32_t count = 0;
    for (std::size_t f = 0; f < pass.energy.size(); ++f)
      if (held_out(pass, f, is_example) && !std::isnan(pass.energy[f])) {  // NaN: a carried frame
        sum += pass.energy[f];
        ++count;
      }
    if (count > 0) row.held_out_energy = sum / count;
  }
  return row;
}

std::vector<Vec3> to_vec3(std::span<const Float3> p) {
  std::vector<Vec3> out(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) out[i] = Vec3(p[i].x, p[i].y, p[i].z);
  return out;
}

// The targets of one pose (a true frame, or the rest pose): a point per foot,
// then the extra handles' (points, and the patch's best rigid motion).
std::vector<HandleTarget> frame_targets(const TruthClip& truth, const FidelitySetup& setup, const Asset& asset,
                                        std::span<const Vec3> pose, const ExtraHandles* extra) {
  std::vector<HandleTarget> targets;
  for (std::size_t i = 0; i < setup.feet.size(); ++i) {
    HandleTarget t;
    t.handle = asset.find_handle("foot_" + std::to_string(i));
    t.point = pose[static_cast<std::size_t>(setup.feet[i])];
    targets.push_back(t);
  }
  if (extra == nullptr) return targets;
  for (std::size_t i = 0; i < extra->points.size(); ++i) {
    HandleTarget t;
    t.handle = asset.find_handle("extra_" + std::to_string(i));
    t.point = pose[static_cast<std::size_t>(extra->points[i])];
    t.weight = extra->weight;
    targets.push_back(t);
  }
  if (!extra->rigid_patch.empty()) {
    std::vector<Vec3> from, to;
    for (std::int32_t v : extra->rigid_patch) {
      from.push_back(truth.mesh.rest[static_cast<std::size_t>(v)]);
      to.push_back(pose[static_cast<std::size_t>(v)]);
    }
    HandleTarget t;
    t.handle = asset.find_handle("patch");
    t.kind = HandleTarget::Kind::kTransform;
    t.transform = best_rigid_motion(from, to).matrix().topRows<3>();
    t.weight = extra->weight;
    targets.push_back(t);
  }
  return targets;
}

// The α whose edge lengths and dihedral angles best fit the true frame's on
// this level's mesh, weighted as the energy weighs them (λ = μ = 1).
// regional: one α per region (R · k, region-major), each term's delta row
// spread over its edge's regions as the energy spreads it; otherwise one α.
// The regional fit carries the solver's own region terms (smoothness and
// prior, SolveSettings), in the energy's units: what the energy could reach.
std::vector<double> oracle_alpha(const ShellModel& model, std::span<const Vec3> truth_coarse, bool regional = false,
                                 double smoothness = 0.0, double prior = 0.0) {
  const std::int32_t k = model.example_count();
  const std::int32_t R = regional ? model.region_count() : 1;
  const std::int32_t W = R * k;
  Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(W, W);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(W);
  Eigen::VectorXd row(W);
  const auto edges = model.topology().edges();
  auto add = [&](std::int32_t edge, double w, std::span<const double> delta, double misfit) {
    const Eigen::Map<const Eigen::VectorXd> d(delta.data(), k);
    if (R == 1) {
      row = d;
    } else {
      row.setZero();
      for (const RegionWeight& r : model.edge_regions(edge)) row.segment(r.region * k, k) += r.weight * d;
    }
    normal.noalias() += w * row * row.transpose();
    rhs += w * misfit * row;
  };
  for (std::int32_t e = 0; e < model.edge_count(); ++e) {
    const EdgeStencil& s = edges[static_cast<std::size_t>(e)];
    const double l = edge_length(truth_coarse[static_cast<std::size_t>(s.p1)], truth_coarse[static_cast<std::size_t>(s.p2)]);
    add(e, model.stretch_weight()[static_cast<std::size_t>(e)], model.length_delta(e),
        l - model.rest_length()[static_cast<std::size_t>(e)]);
  }
  for (std::int32_t t = 0; t < static_cast<std::int32_t>(model.bend_edges().size()); ++t) {
    const std::int32_t e = model.bend_edges()[static_cast<std::size_t>(t)];
    const EdgeStencil& s = edges[static_cast<std::size_t>(e)];
    auto at = [&](std::int32_t v) -> const Vec3& { return truth_coarse[static_cast<std::size_t>(v)]; };
    const double theta = dihedral_angle(at(s.p0), at(s.p1), at(s.p2), at(s.p3));
    add(e, model.bend_weight()[static_cast<std::size_t>(t)], model.angle_delta(t),
        wrap_angle(theta - model.rest_angle()[static_cast<std::size_t>(t)]));
  }
  if (R > 1) {
    const double n = model.vertex_count();
    for (const VertexPair& p : model.region_adjacency())
      for (std::int32_t i = 0; i < k; ++i) {
        const std::int32_t a = p[0] * k + i, b = p[1] * k + i;
        const double w = smoothness * n / R;
        normal(a, a) += w;
        normal(b, b) += w;
        normal(a, b) -= w;
        normal(b, a) -= w;
      }
    const auto area = model.region_area();
    for (std::int32_t r = 0; r < R; ++r)
      for (std::int32_t q = 0; q < R; ++q)
        for (std::int32_t i = 0; i < k; ++i)
          normal(r * k + i, q * k + i) += prior * n *
                                          ((r == q ? area[static_cast<std::size_t>(r)] : 0.0) -
                                           area[static_cast<std::size_t>(r)] * area[static_cast<std::size_t>(q)]);
  }
  normal.diagonal().array() += 1e-9 * std::max(normal.trace(), 1e-300);
  const Eigen::VectorXd a = normal.ldlt().solve(rhs);
  return std::vector<double>(a.data(), a.data() + W);
}

struct Measurement {
  const TruthClip& truth;
  const FidelitySetup& setup;
  const Asset& asset;
  const ExtraHandles* extra;  // nullptr: the feet alone
  double diagonal = 0;
  std::vector<std::uint8_t> is_example;

  std::int32_t frame_count() const { return static_cast<std::int32_t>(truth.mesh.examples.size()); }
  std::span<const Vec3> pose_of(std::int32_t frame) const {
    return frame < 0 ? std::span<const Vec3>(truth.mesh.rest) : std::span<const Vec3>(truth.mesh.examples[static_cast<std::size_t>(frame)]);
  }
  std::vector<HandleTarget> targets(std::int32_t frame, bool with_extra = true) const {
    return frame_targets(truth, setup, asset, pose_of(frame), with_extra ? extra : nullptr);
  }

  void record(Pass* pass, std::span<const Vec3> pose, std::int32_t frame) const {
    const auto t = pose_of(frame);
    pass->frame.push_back(frame);
    pass->plain.push_back(pose_error(pose, t, diagonal));
    pass->aligned.push_back(aligned_pose_error(pose, t, diagonal));
  }

  Status upsampled(const Instance& instance, std::vector<Vec3>* out) const {
    std::vector<Float3> p(asset.render_vertex_count());
    if (Status s = instance.upsample(p, {}); !s.ok()) return s;
    *out = to_vec3(p);
    return Status::ok_status();
  }

  // The extra handles that are soft (all of them, with a finite weight).
  std::vector<std::int32_t> soft_handles() const {
    std::vector<std::int32_t> soft;
    if (extra == nullptr || extra->weight == HandleTarget::kHard) return soft;
    for (std::size_t i = 0; i < extra->points.size(); ++i) soft.push_back(asset.find_handle("extra_" + std::to_string(i)));
    if (!extra->rigid_patch.empty()) soft.push_back(asset.find_handle("patch"));
    return soft;
  }
  Status create(std::uint32_t level, bool solve_alpha, std::unique_ptr<Instance>* out) const {
    const std::vector<std::int32_t> soft = soft_handles();
    InstanceConfig config;
    config.level = level;
    config.solve_alpha = solve_alpha;
    config.soft_handles = soft;
    return Instance::create(asset, config, out);
  }

  // Every frame from a fresh start, solved to convergence.
  Status cold(std::uint32_t level, Pass* pass) const {
    std::unique_ptr<Instance> instance;
    if (Status s = create(level, true, &instance); !s.ok()) return s;
    std::vector<Vec3> pose;
    for (std::int32_t f = 0; f < frame_count(); ++f) {
      instance->reset();
      if (Status s = instance->set_targets(targets(f)); !s.ok()) return s;
      const SolveResult r = instance->solve(setup.cold_settings);
      if (!r.status.ok()) return r.status;
      pass->iterations += r.iterations;
      pass->energy.push_back(shape_energy(r));
      if (Status s = upsampled(*instance, &pose); !s.ok()) return s;
      record(pass, pose, f);
    }
    return Status::ok_status();
  }

  // Game playback of `frames` on `instance`: one FrameJob (its default
  // budget) per played frame, or per `solve_every` played frames (the others
  // carried or extrapolated, PlaybackScript), scored against its own true
  // frame.
  Status play(Instance* instance, std::span<const std::int32_t> frames, Pass* pass, std::int32_t solve_every = 1,
              bool extrapolate = false, const SolveSettings* settings = nullptr) const {
    std::vector<Float3> p(asset.render_vertex_count());
    std::vector<Vec3> last, before_last;  // the last two solved poses
    for (std::size_t played = 0; played < frames.size(); ++played) {
      const std::int32_t f = frames[played];
      const auto phase = static_cast<std::int32_t>(played % static_cast<std::size_t>(std::max(1, solve_every)));
      if (phase != 0) {
        std::vector<Vec3> shown = last;
        if (extrapolate && !before_last.empty()) {
          const double u = static_cast<double>(phase) / solve_every;
          for (std::size_t v = 0; v < shown.size(); ++v) shown[v] += u * (last[v] - before_last[v]);
        }
        pass->energy.push_back(std::numeric_limits<double>::quiet_NaN());  // nothing was solved
        record(pass, shown, f);
        continue;
      }
      const auto t = targets(f);
      FrameJob job;
      job.instance = instance;
      job.targets = t;
      job.positions = p;
      job.settings = settings != nullptr ? *settings : setup.warm_settings;
      if (Status s = job.run(); !s.ok()) return s;
      pass->iterations += job.result.iterations;
      pass->energy.push_back(shape_energy(job.result));
      pass->restarts += job.result.restarted ? 1 : 0;
      pass->shadow_takes += job.result.took_shadow ? 1 : 0;
      pass->alarms += job.result.far_above_reference ? 1 : 0;
      before_last = std::move(last);
      last = to_vec3(p);
      record(pass, last, f);
    }
    return Status::ok_status();
  }

  // Clean playback: reset at frame 0, then the cycle `loops` times; one pass
  // per loop. `settings`: other than warm_settings (the dynamic rows).
  Status warm(std::uint32_t level, std::vector<Pass>* passes, const SolveSettings* settings = nullptr) const {
    std::unique_ptr<Instance> instance;
    if (Status s = create(level, true, &instance); !s.ok()) return s;
    std::vector<std::int32_t> cycle(static_cast<std::size_t>(frame_count()));
    for (std::int32_t f = 0; f < frame_count(); ++f) cycle[static_cast<std::size_t>(f)] = f;
    for (std::int32_t loop = 0; loop < setup.loops; ++loop) {
      Pass pass;
      if (Status s = play(instance.get(), cycle, &pass, 1, false, settings); !s.ok()) return s;
      passes->push_back(std::move(pass));
    }
    return Status::ok_status();
  }

  // A stress script from a fresh instance (its first frames at rest or not).
  Status scripted(std::uint32_t level, const PlaybackScript& script, Pass* pass) const {
    std::unique_ptr<Instance> instance;
    if (Status s = create(level, true, &instance); !s.ok()) return s;
    return play(instance.get(), script.frames, pass, script.solve_every, script.extrapolate);
  }

  // The oracle: α from the true frame's features, then the shell solved with
  // that α fixed and the feet hard, from the blend with that α.
  Status oracle(std::uint32_t level, Pass* pass, bool regional = false) const {
    const AssetLevel& lv = asset.level(level);
    std::unique_ptr<Instance> instance;
    if (Status s = create(level, false, &instance); !s.ok()) return s;
    // A render vertex of every shell vertex (the truth lives on render vertices).
    std::vector<std::uint32_t> render_of(asset.shell_vertex_count(), 0);
    const auto to_shell = asset.render_to_shell();
    for (std::size_t r = to_shell.size(); r-- > 0;) render_of[to_shell[r]] = static_cast<std::uint32_t>(r);
    std::vector<Vec3> coarse(lv.shell_vertex.size()), pose;
    for (std::int32_t f = 0; f < frame_count(); ++f) {
      const auto& t = truth.mesh.examples[static_cast<std::size_t>(f)];
      for (std::size_t c = 0; c < coarse.size(); ++c) coarse[c] = t[render_of[lv.shell_vertex[c]]];
      const std::vector<double> alpha = oracle_alpha(lv.model, coarse, regional, setup.cold_settings.region_smoothness,
                                                     setup.cold_settings.region_prior);
      instance->reset();
      if (Status s = instance->set_targets(targets(f, false)); !s.ok()) return s;
      // The oracle is placed as shellik is: anchored to the blend with its α.
      SolveSettings settings = setup.cold_settings;
      settings.interpolation_anchor = settings.placement_anchor;
      const SolveResult r = instance->solve(settings, alpha);
      if (!r.status.ok()) return r.status;
      pass->iterations += r.iterations;
      pass->energy.push_back(shape_energy(r));
      if (Status s = upsampled(*instance, &pose); !s.ok()) return s;
      record(pass, pose, f);
    }
    return Status::ok_status();
  }

  Pass linear_blend() const {
    PoseSet examples;
    examples.rest = truth.mesh.rest;
    for (std::int32_t e : setup.example_frames) examples.examples.push_back(truth.mesh.examples[static_cast<std::size_t>(e)]);
    Pass pass;
    for (std::int32_t f = 0; f < frame_count(); ++f) {
      std::vector<Vec3> targets;
      for (std::int32_t v : setup.feet) targets.push_back(truth.mesh.examples[static_cast<std::size_t>(f)][static_cast<std::size_t>(v)]);
      record(&pass, fitted_linear_blend(examples, setup.feet, targets), f);
    }
    return pass;
  }
};

Status check_setup(const TruthClip& truth, const FidelitySetup& setup) {
  const auto frames = static_cast<std::int32_t>(truth.mesh.examples.size());
  const auto n = static_cast<std::int32_t>(truth.mesh.rest.size());
  if (frames < 2 || setup.example_frames.empty())
    return Status::error(ErrorCode::kInvalidArgument, "fidelity '%s': %d frames and %zu example frames", truth.name.c_str(),
                         frames, setup.example_frames.size());
  for (std::int32_t f : setup.example_frames)
    if (f < 0 || f >= frames)
      return Status::error(ErrorCode::kIndexOutOfRange, "fidelity '%s': example frame %d of %d", truth.name.c_str(), f, frames);
  if (setup.feet.empty())
    return Status::error(ErrorCode::kInvalidArgument, "fidelity '%s': no feet", truth.name.c_str());
  std::vector<const std::vector<std::int32_t>*> lists = {&setup.feet, &setup.root_patch};
  for (const ExtraHandles& e : setup.extra_handles) {
    lists.push_back(&e.points);
    lists.push_back(&e.rigid_patch);
  }
  for (const auto* list : lists)
    for (std::int32_t v : *list)
      if (v < 0 || v >= n)
        return Status::error(ErrorCode::kIndexOutOfRange, "fidelity '%s': vertex %d of %d", truth.name.c_str(), v, n);
  if (setup.loops < 1) return Status::error(ErrorCode::kInvalidArgument, "fidelity: loops %d < 1", setup.loops);
  if (setup.dynamics.mass > 0.0 && !(truth.fps > 0.0 && std::isfinite(truth.fps)))
    return Status::error(ErrorCode::kInvalidArgument, "fidelity '%s': the dynamic rows need the clip's fps (%g)",
                         truth.name.c_str(), truth.fps);
  return Status::ok_status();
}

}  // namespace

std::vector<std::int32_t> evenly_spaced_frames(std::int32_t frame_count, std::int32_t count) {
  std::vector<std::int32_t> out;
  for (std::int32_t i = 0; i < count; ++i)
    out.push_back(static_cast<std::int32_t>(std::lround(static_cast<double>(i) * frame_count / count)) % frame_count);
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

Status load_truth_skinned(const std::string& path, const std::string& clip, double fps, TruthClip* out) {
  if (!(fps > 0.0) || !std::isfinite(fps))
    return Status::error(ErrorCode::kInvalidArgument, "truth '%s': fps %g", path.c_str(), fps);
  SkinnedGltf gltf;
  if (Status s = SkinnedGltf::load(path, -1, &gltf); !s.ok()) return s;
  const int c = gltf.find_clip(clip);
  if (c < 0) return Status::error(ErrorCode::kInvalidArgument, "truth '%s': no clip '%s'", path.c_str(), clip.c_str());
  const ClipInfo& info = gltf.clips()[static_cast<std::size_t>(c)];
  TruthClip truth;
  truth.name = clip;
  truth.fps = fps;
  truth.mesh.triangles = gltf.triangles();
  if (Status s = gltf.skin(-1, 0.0, &truth.mesh.rest); !s.ok()) return s;
  const auto frames = static_cast<std::int32_t>(std::floor((info.end - info.start) * fps + 1e-6));
  for (std::int32_t f = 0; f < std::max(frames, 1); ++f) {
    std::vector<Vec3> pose;
    if (Status s = gltf.skin(c, info.start + f / fps, &pose); !s.ok()) return s;
    truth.mesh.examples.push_back(std::move(pose));
    truth.mesh.names.push_back(clip + "@" + std::to_string(f));
  }
  *out = std::move(truth);
  return Status::ok_status();
}

Status load_truth_morph(const std::string& path, TruthClip* out) {
  TruthClip truth;
  if (Status s = import_pose_set_gltf(path, &truth.mesh); !s.ok()) return s;
  const auto slash = path.find_last_of('/');
  truth.name = path.substr(slash == std::string::npos ? 0 : slash + 1);
  *out = std::move(truth);
  return Status::ok_status();
}

PoseError pose_error(std::span<const Vec3> pose, std::span<const Vec3> truth, double diagonal) {
  PoseError e;
  for (std::size_t v = 0; v < pose.size(); ++v) {
    const double d = (pose[v] - truth[v]).norm();
    e.mean += d;
    if (d > e.max || e.max_vertex < 0) {
      e.max = d;
      e.max_vertex = static_cast<std::int32_t>(v);
    }
  }
  const double scale = 100.0 / diagonal;
  e.mean *= scale / static_cast<double>(std::max<std::size_t>(pose.size(), 1));
  e.max *= scale;
  return e;
}

PoseError aligned_pose_error(std::span<const Vec3> pose, std::span<const Vec3> truth, double diagonal) {
  const Eigen::Isometry3d t = best_rigid_motion(pose, truth);
  std::vector<Vec3> moved(pose.size());
  for (std::size_t v = 0; v < pose.size(); ++v) moved[v] = t * pose[v];
  return pose_error(moved, truth, diagonal);
}

std::vector<Vec3> fitted_linear_blend(const PoseSet& examples, std::span<const std::int32_t> vertices,
                                      std::span<const Vec3> targets) {
  const auto k = static_cast<Eigen::Index>(examples.examples.size());
  const auto h = static_cast<Eigen::Index>(vertices.size());
  Eigen::MatrixXd a(3 * h, k);
  Eigen::VectorXd b(3 * h);
  for (Eigen::Index j = 0; j < h; ++j) {
    const auto v = static_cast<std::size_t>(vertices[static_cast<std::size_t>(j)]);
    for (Eigen::Index i = 0; i < k; ++i)
      a.block<3, 1>(3 * j, i) = examples.examples[static_cast<std::size_t>(i)][v] - examples.rest[v];
    b.segment<3>(3 * j) = targets[static_cast<std::size_t>(j)] - examples.rest[v];
  }
  Eigen::MatrixXd normal = a.transpose() * a;
  const double ridge = 1e-3 * a.norm() / std::sqrt(static_cast<double>(std::max<Eigen::Index>(k, 1)));
  normal.diagonal().array() += ridge * ridge;
  const Eigen::VectorXd alpha = normal.ldlt().solve(a.transpose() * b);
  std::vector<Vec3> out = examples.rest;
  for (std::size_t v = 0; v < out.size(); ++v)
    for (Eigen::Index i = 0; i < k; ++i)
      out[v] += alpha[i] * (examples.examples[static_cast<std::size_t>(i)][v] - examples.rest[v]);
  return out;
}

std::vector<PlaybackScript> stress_scripts(std::int32_t n) {
  std::vector<PlaybackScript> scripts;
  if (n < 4) return scripts;
  auto add = [&](const char* name) -> std::vector<std::int32_t>& {
    scripts.push_back({name, {}, 1, false});
    return scripts.back().frames;
  };
  auto wrap = [n](std::int64_t f) { return static_cast<std::int32_t>(((f % n) + n) % n); };
  // Idle, then off into the clip at a third of the cycle, for two cycles.
  auto& rest = add("rest+jump");
  for (int i = 0; i < 3; ++i) rest.push_back(-1);
  for (std::int32_t i = 0; i < 2 * n; ++i) rest.push_back(wrap(n / 3 + i));
  // Cuts: eight frames, then a jump of a third of the cycle (alternately
  // forward and back two fifths), over two cycles.
  auto& cuts = add("cuts");
  for (std::int32_t i = 0, f = 0; i < 2 * n; ++i, ++f) {
    if (i > 0 && i % 8 == 0) f += (i / 8) % 2 == 1 ? n / 3 : -(2 * n) / 5;
    cuts.push_back(wrap(f));
  }
  // A cycle forward, then a cycle backward.
  auto& reverse = add("reverse");
  for (std::int32_t i = 0; i < n; ++i) reverse.push_back(i);
  for (std::int32_t i = n - 2; i >= -1; --i) reverse.push_back(wrap(i));
  // Half speed (each frame twice: one cycle) and double speed (every other
  // frame over two cycles, then the frames between over two more).
  auto& slow = add("0.5x");
  for (std::int32_t i = 0; i < 2 * n; ++i) slow.push_back(wrap(i / 2));
  auto& fast = add("2x");
  for (std::int32_t i = 0; i < n; ++i) fast.push_back(wrap(2 * i));
  for (std::int32_t i = 0; i < n; ++i) fast.push_back(wrap(2 * i + 1));
  // Dropped frames: a fixed pattern of skips of 1 to 3 frames (about one
  // frame in four dropped), over two cycles.
  auto& dropped = add("dropped");
  std::uint32_t bits = 0x2545f491u;
  for (std::int32_t played = 0, f = 0; played < 2 * n; ++played) {
    dropped.push_back(wrap(f));
    bits = bits * 1664525u + 1013904223u;
    f += (bits >> 28) < 4 ? 1 + static_cast<std::int32_t>((bits >> 24) % 3) + 1 : 1;
  }
  // The far characters' update rate: the clean cycle twice, solved every
  // other frame, carried or extrapolated between.
  for (const bool extrapolate : {false, true}) {
    auto& half = add(extrapolate ? "1/2 extrap" : "1/2 carry");
    for (std::int32_t i = 0; i < 2 * n; ++i) half.push_back(wrap(i));
    scripts.back().solve_every = 2;
    scripts.back().extrapolate = extrapolate;
  }
  return scripts;
}

Status measure_fidelity(const TruthClip& truth, const FidelitySetup& setup, FidelityReport* out) {
  if (out == nullptr) return Status::error(ErrorCode::kInvalidArgument, "fidelity: output is null");
  if (Status s = check_setup(truth, setup); !s.ok()) return s;
  PoseSet render;
  render.rest = truth.mesh.rest;
  render.triangles = truth.mesh.triangles;
  for (std::int32_t f : setup.example_frames) {
    render.examples.push_back(truth.mesh.examples[static_cast<std::size_t>(f)]);
    render.names.push_back(truth.mesh.names.empty() ? "frame_" + std::to_string(f) : truth.mesh.names[static_cast<std::size_t>(f)]);
  }
  // One asset per handle set: the feet alone, the feet and the hard root
  // (the torso patch, setup.root_patch), the feet and each extra set. Every
  // handle of an asset is kept at every level, so an undriven one would
  // change the feet-only rows.
  std::vector<ExtraHandles> sets;
  if (!setup.root_patch.empty()) sets.push_back({"root", {}, setup.root_patch, HandleTarget::kHard});
  sets.insert(sets.end(), setup.extra_handles.begin(), setup.extra_handles.end());
  std::vector<Asset> assets(sets.size() + 1);
  std::vector<std::vector<std::byte>> bytes(sets.size() + 1);
  for (std::size_t a = 0; a < assets.size(); ++a) {
    BakeDescription description;
    description.levels = setup.levels;
    description.regions = setup.regions;
    description.region_method = setup.region_method;
    description.region_blend_rings = setup.region_blend_rings;
    auto add_handle = [&](std::string name, std::vector<std::int32_t> vertices) {
      HandleSpec h;
      h.name = std::move(name);
      h.vertices = std::move(vertices);
      description.handles.push_back(std::move(h));
    };
    for (std::size_t i = 0; i < setup.feet.size(); ++i) add_handle("foot_" + std::to_string(i), {setup.feet[i]});
    if (a > 0) {
      const ExtraHandles& e = sets[a - 1];
      for (std::size_t i = 0; i < e.points.size(); ++i) add_handle("extra_" + std::to_string(i), {e.points[i]});
      if (!e.rigid_patch.empty()) add_handle("patch", e.rigid_patch);
    }
    if (Status s = bake(render, {}, description, &bytes[a]); !s.ok()) return s;
    if (Status s = Asset::open(bytes[a], &assets[a]); !s.ok()) return s;
  }
  const Asset& asset = assets[0];
  std::vector<std::uint8_t> is_example(truth.mesh.examples.size(), 0);
  for (std::int32_t f : setup.example_frames) is_example[static_cast<std::size_t>(f)] = 1;
  std::vector<Measurement> measurements;
  for (std::size_t a = 0; a < assets.size(); ++a)
    measurements.push_back({truth, setup, assets[a], a == 0 ? nullptr : &sets[a - 1], asset.bbox_diagonal(), is_example});
  const Measurement& m = measurements[0];

  FidelityReport report;
  report.set = truth.name;
  report.frames = m.frame_count();
  report.render_vertices = static_cast<std::int32_t>(asset.render_vertex_count());
  report.example_frames = setup.example_frames;
  const Pass blend = m.linear_blend();
  const std::vector<PlaybackScript> scripts = setup.stress ? stress_scripts(m.frame_count()) : std::vector<PlaybackScript>{};
  for (std::uint32_t level = 0; level < asset.level_count(); ++level) {
    const auto lv = static_cast<std::int32_t>(level);
    const std::int32_t nv = asset.level(level).model.vertex_count();
    report.rows.push_back(make_row("linear blend", "-", "feet", 1, lv, nv, blend, is_example));
    for (const Measurement& mm : measurements) {
      const std::string handles = mm.extra == nullptr ? "feet" : "feet+" + mm.extra->name;
      Pass cold;
      if (Status s = mm.cold(level, &cold); !s.ok()) return s;
      report.rows.push_back(make_row("shellik", "cold", handles, 1, lv, nv, cold, is_example));
      std::vector<Pass> loops;
      if (Status s = mm.warm(level, &loops); !s.ok()) return s;
      for (std::size_t l = 0; l < loops.size(); ++l)
        report.rows.push_back(make_row("shellik", "warm", handles, static_cast<std::int32_t>(l) + 1, lv, nv, loops[l],
                                       is_example));
    }
    if (setup.dynamics.mass > 0.0) {
      SolveSettings dynamic = setup.warm_settings;
      dynamic.dynamics = setup.dynamics;
      dynamic.dynamics.time_step = 1.0 / truth.fps;
      std::vector<Pass> loops;
      if (Status s = m.warm(level, &loops, &dynamic); !s.ok()) return s;
      for (std::size_t l = 0; l < loops.size(); ++l)
        report.rows.push_back(make_row("shellik", "dynamic", "feet", static_cast<std::int32_t>(l) + 1, lv, nv, loops[l],
                                       is_example));
    }
    for (const PlaybackScript& script : scripts) {
      Pass pass;
      if (Status s = m.scripted(level, script, &pass); !s.ok()) return s;
      report.rows.push_back(make_row("shellik", script.name, "feet", 1, lv, nv, pass, is_example));
    }
    if (setup.oracle) {
      Pass oracle;
      if (Status s = m.oracle(level, &oracle); !s.ok()) return s;
      report.rows.push_back(make_row("oracle", "cold", "feet", 1, lv, nv, oracle, is_example));
      if (asset.level(level).model.region_count() > 1) {
        Pass regional;
        if (Status s = m.oracle(level, &regional, true); !s.ok()) return s;
        report.rows.push_back(make_row("oracle regional", "cold", "feet", 1, lv, nv, regional, is_example));
      }
    }
    for (FidelityRow& r : report.rows)
      if (r.level == lv) r.regions = asset.level(level).model.region_count();
  }
  *out = std::move(report);
  return Status::ok_status();
}

std::string fidelity_table(const FidelityReport& report) {
  std::string out;
  char line[256];
  std::snprintf(line, sizeof line, "%s: %d frames, %d render vertices, examples at frames", report.set.c_str(),
                report.frames, report.render_vertices);
  out += line;
  for (std::int32_t f : report.example_frames) out += " " + std::to_string(f);
  out += "\n";
  std::snprintf(line, sizeof line, "%-6s %-15s %-9s %-10s %-4s %8s %8s %8s %8s %9s %6s %9s %5s %5s  %s\n", "level",
                "method", "start", "handles", "loop", "mean%", "max%", "al.mean%", "al.max%", "example%", "iters",
                "energy", "takes", "flags", "max at frame:vertex");
  out += line;
  for (const FidelityRow& r : report.rows) {
    char energy[16] = "-";
    if (r.held_out_energy >= 0.0) std::snprintf(energy, sizeof energy, "%.3g", r.held_out_energy);
    std::snprintf(line, sizeof line,
                  "%-6s %-15s %-9s %-10s %-4d %8.3f %8.3f %8.3f %8.3f %9.2e %6.2f %9s %5d %5d  %d:%d\n",
                  (std::to_string(r.level) + "/" + std::to_string(r.level_vertices)).c_str(), r.method.c_str(),
                  r.start.c_str(), r.handles.c_str(), r.loop, r.held_out.mean, r.held_out.max, r.held_out.aligned_mean,
                  r.held_out.aligned_max, r.example_max, r.mean_iterations, energy, r.shadow_takes, r.alarms,
                  r.held_out.max_frame, r.held_out.max_vertex);
    out += line;
  }
  return out;
}

}  // namespace shellik::baker

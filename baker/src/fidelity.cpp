#include "shellik/baker/fidelity.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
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
  std::vector<PoseError> plain, aligned;
  std::vector<double> energy;  // per frame, stretch + bend + anchor (solved rows only)
  double iterations = 0;
  std::int32_t restarts = 0;
};

// The energy a solve ended at, less the α regulariser (whose centre differs
// between a cold and a warm solve of the same frame).
double shape_energy(const SolveResult& r) { return r.stretch_energy + r.bend_energy + r.soft_energy + r.anchor_energy; }

ErrorStats held_out_stats(const Pass& pass, const std::vector<std::uint8_t>& is_example) {
  ErrorStats s;
  std::int32_t count = 0;
  for (std::size_t f = 0; f < pass.plain.size(); ++f) {
    if (is_example[f]) continue;
    s.mean += pass.plain[f].mean;
    s.aligned_mean += pass.aligned[f].mean;
    if (s.max_frame < 0 || pass.plain[f].max > s.max) {
      s.max = pass.plain[f].max;
      s.max_frame = static_cast<std::int32_t>(f);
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

FidelityRow make_row(const char* method, const char* start, const char* handles, std::int32_t loop,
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
    if (is_example[f]) row.example_max = std::max(row.example_max, pass.plain[f].max);
    row.frame_mean.push_back(pass.plain[f].mean);
  }
  row.mean_iterations = pass.plain.empty() ? 0.0 : pass.iterations / static_cast<double>(pass.plain.size());
  row.restarts = pass.restarts;
  if (pass.energy.size() == pass.plain.size() && !pass.energy.empty()) {
    double sum = 0;
    std::int32_t count = 0;
    for (std::size_t f = 0; f < pass.energy.size(); ++f)
      if (!is_example[f]) {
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

// The targets of one frame: a point per foot, the root patch's best rigid motion.
std::vector<HandleTarget> frame_targets(const TruthClip& truth, const FidelitySetup& setup, const Asset& asset,
                                        std::int32_t frame, bool with_root) {
  const auto& pose = truth.mesh.examples[static_cast<std::size_t>(frame)];
  std::vector<HandleTarget> targets;
  for (std::size_t i = 0; i < setup.feet.size(); ++i) {
    HandleTarget t;
    t.handle = asset.find_handle("foot_" + std::to_string(i));
    t.point = pose[static_cast<std::size_t>(setup.feet[i])];
    targets.push_back(t);
  }
  if (with_root) {
    std::vector<Vec3> from, to;
    for (std::int32_t v : setup.root_patch) {
      from.push_back(truth.mesh.rest[static_cast<std::size_t>(v)]);
      to.push_back(pose[static_cast<std::size_t>(v)]);
    }
    HandleTarget t;
    t.handle = asset.find_handle("root");
    t.kind = HandleTarget::Kind::kTransform;
    t.transform = best_rigid_motion(from, to).matrix().topRows<3>();
    targets.push_back(t);
  }
  return targets;
}

// The α whose edge lengths and dihedral angles best fit the true frame's on
// this level's mesh, weighted as the energy weighs them (λ = μ = 1).
std::vector<double> oracle_alpha(const ShellModel& model, std::span<const Vec3> truth_coarse) {
  const std::int32_t k = model.example_count();
  Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(k, k);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(k);
  const auto edges = model.topology().edges();
  auto add = [&](double w, std::span<const double> delta, double misfit) {
    const Eigen::Map<const Eigen::VectorXd> d(delta.data(), k);
    normal.noalias() += w * d * d.transpose();
    rhs += w * misfit * d;
  };
  for (std::int32_t e = 0; e < model.edge_count(); ++e) {
    const EdgeStencil& s = edges[static_cast<std::size_t>(e)];
    const double l = edge_length(truth_coarse[static_cast<std::size_t>(s.p1)], truth_coarse[static_cast<std::size_t>(s.p2)]);
    add(model.stretch_weight()[static_cast<std::size_t>(e)], model.length_delta(e),
        l - model.rest_length()[static_cast<std::size_t>(e)]);
  }
  for (std::int32_t t = 0; t < static_cast<std::int32_t>(model.bend_edges().size()); ++t) {
    const EdgeStencil& s = edges[static_cast<std::size_t>(model.bend_edges()[static_cast<std::size_t>(t)])];
    auto at = [&](std::int32_t v) -> const Vec3& { return truth_coarse[static_cast<std::size_t>(v)]; };
    const double theta = dihedral_angle(at(s.p0), at(s.p1), at(s.p2), at(s.p3));
    add(model.bend_weight()[static_cast<std::size_t>(t)], model.angle_delta(t),
        wrap_angle(theta - model.rest_angle()[static_cast<std::size_t>(t)]));
  }
  normal.diagonal().array() += 1e-9 * std::max(normal.trace(), 1e-300);
  const Eigen::VectorXd a = normal.ldlt().solve(rhs);
  return std::vector<double>(a.data(), a.data() + k);
}

struct Measurement {
  const TruthClip& truth;
  const FidelitySetup& setup;
  const Asset& asset;
  double diagonal = 0;
  std::vector<std::uint8_t> is_example;

  std::int32_t frame_count() const { return static_cast<std::int32_t>(truth.mesh.examples.size()); }

  void record(Pass* pass, std::span<const Vec3> pose, std::int32_t frame) const {
    const auto& t = truth.mesh.examples[static_cast<std::size_t>(frame)];
    pass->plain.push_back(pose_error(pose, t, diagonal));
    pass->aligned.push_back(aligned_pose_error(pose, t, diagonal));
  }

  Status upsampled(const Instance& instance, std::vector<Vec3>* out) const {
    std::vector<Float3> p(asset.render_vertex_count());
    if (Status s = instance.upsample(p, {}); !s.ok()) return s;
    *out = to_vec3(p);
    return Status::ok_status();
  }

  // Every frame from a fresh start, solved to convergence.
  Status cold(std::uint32_t level, bool with_root, Pass* pass) const {
    std::unique_ptr<Instance> instance;
    if (Status s = Instance::create(asset, {.level = level}, &instance); !s.ok()) return s;
    std::vector<Vec3> pose;
    for (std::int32_t f = 0; f < frame_count(); ++f) {
      instance->reset();
      const auto targets = frame_targets(truth, setup, asset, f, with_root);
      if (Status s = instance->set_targets(targets); !s.ok()) return s;
      const SolveResult r = instance->solve(setup.cold_settings);
      if (!r.status.ok()) return r.status;
      pass->iterations += r.iterations;
      pass->energy.push_back(shape_energy(r));
      if (Status s = upsampled(*instance, &pose); !s.ok()) return s;
      record(pass, pose, f);
    }
    return Status::ok_status();
  }

  // Game playback: reset at frame 0, then one FrameJob (its default budget)
  // per frame, the cycle `loops` times; one pass per loop.
  Status warm(std::uint32_t level, bool with_root, std::vector<Pass>* passes) const {
    std::unique_ptr<Instance> instance;
    if (Status s = Instance::create(asset, {.level = level}, &instance); !s.ok()) return s;
    std::vector<Float3> p(asset.render_vertex_count());
    for (std::int32_t loop = 0; loop < setup.loops; ++loop) {
      Pass pass;
      for (std::int32_t f = 0; f < frame_count(); ++f) {
        const auto targets = frame_targets(truth, setup, asset, f, with_root);
        FrameJob job;
        job.instance = instance.get();
        job.targets = targets;
        job.positions = p;
        job.settings = setup.warm_settings;
        if (Status s = job.run(); !s.ok()) return s;
        pass.iterations += job.result.iterations;
        pass.energy.push_back(shape_energy(job.result));
        pass.restarts += job.result.restarted ? 1 : 0;
        record(&pass, to_vec3(p), f);
      }
      passes->push_back(std::move(pass));
    }
    return Status::ok_status();
  }

  // The oracle: α from the true frame's features, then the shell solved with
  // that α fixed and the feet hard, from the blend with that α.
  Status oracle(std::uint32_t level, Pass* pass) const {
    const AssetLevel& lv = asset.level(level);
    std::unique_ptr<Instance> instance;
    if (Status s = Instance::create(asset, {.level = level, .solve_alpha = false}, &instance); !s.ok()) return s;
    // A render vertex of every shell vertex (the truth lives on render vertices).
    std::vector<std::uint32_t> render_of(asset.shell_vertex_count(), 0);
    const auto to_shell = asset.render_to_shell();
    for (std::size_t r = to_shell.size(); r-- > 0;) render_of[to_shell[r]] = static_cast<std::uint32_t>(r);
    std::vector<Vec3> coarse(lv.shell_vertex.size()), pose;
    for (std::int32_t f = 0; f < frame_count(); ++f) {
      const auto& t = truth.mesh.examples[static_cast<std::size_t>(f)];
      for (std::size_t c = 0; c < coarse.size(); ++c) coarse[c] = t[render_of[lv.shell_vertex[c]]];
      const std::vector<double> alpha = oracle_alpha(lv.model, coarse);
      instance->reset();
      if (Status s = instance->set_targets(frame_targets(truth, setup, asset, f, false)); !s.ok()) return s;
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
  for (const auto* list : {&setup.feet, &setup.root_patch})
    for (std::int32_t v : *list)
      if (v < 0 || v >= n)
        return Status::error(ErrorCode::kIndexOutOfRange, "fidelity '%s': vertex %d of %d", truth.name.c_str(), v, n);
  if (setup.loops < 1) return Status::error(ErrorCode::kInvalidArgument, "fidelity: loops %d < 1", setup.loops);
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
  // Two assets: every handle of an asset is hard, so a root handle that the
  // feet-only rows did not drive would hold the torso where it was.
  Asset assets[2];
  std::vector<std::byte> bytes[2];
  for (int with_root = 0; with_root < (setup.root_patch.empty() ? 1 : 2); ++with_root) {
    BakeDescription description;
    description.levels = setup.levels;
    auto add_handle = [&](std::string name, std::vector<std::int32_t> vertices) {
      HandleSpec h;
      h.name = std::move(name);
      h.vertices = std::move(vertices);
      description.handles.push_back(std::move(h));
    };
    for (std::size_t i = 0; i < setup.feet.size(); ++i) add_handle("foot_" + std::to_string(i), {setup.feet[i]});
    if (with_root) add_handle("root", setup.root_patch);
    if (Status s = bake(render, {}, description, &bytes[with_root]); !s.ok()) return s;
    if (Status s = Asset::open(bytes[with_root], &assets[with_root]); !s.ok()) return s;
  }
  const Asset& asset = assets[0];
  Measurement m{truth, setup, asset, asset.bbox_diagonal(), {}};
  m.is_example.assign(truth.mesh.examples.size(), 0);
  for (std::int32_t f : setup.example_frames) m.is_example[static_cast<std::size_t>(f)] = 1;
  Measurement m_root{truth, setup, assets[1], asset.bbox_diagonal(), m.is_example};

  FidelityReport report;
  report.set = truth.name;
  report.frames = m.frame_count();
  report.render_vertices = static_cast<std::int32_t>(asset.render_vertex_count());
  report.example_frames = setup.example_frames;
  const Pass blend = m.linear_blend();
  for (std::uint32_t level = 0; level < asset.level_count(); ++level) {
    const auto lv = static_cast<std::int32_t>(level);
    const std::int32_t nv = asset.level(level).model.vertex_count();
    report.rows.push_back(make_row("linear blend", "-", "feet", 1, lv, nv, blend, m.is_example));
    for (const bool with_root : {false, true}) {
      if (with_root && setup.root_patch.empty()) continue;
      const char* handles = with_root ? "feet+root" : "feet";
      const Measurement& mm = with_root ? m_root : m;
      Pass cold;
      if (Status s = mm.cold(level, with_root, &cold); !s.ok()) return s;
      report.rows.push_back(make_row("shellik", "cold", handles, 1, lv, nv, cold, m.is_example));
      std::vector<Pass> loops;
      if (Status s = mm.warm(level, with_root, &loops); !s.ok()) return s;
      for (std::size_t l = 0; l < loops.size(); ++l)
        report.rows.push_back(make_row("shellik", "warm", handles, static_cast<std::int32_t>(l) + 1, lv, nv, loops[l],
                                       m.is_example));
    }
    if (setup.oracle) {
      Pass oracle;
      if (Status s = m.oracle(level, &oracle); !s.ok()) return s;
      report.rows.push_back(make_row("oracle", "cold", "feet", 1, lv, nv, oracle, m.is_example));
    }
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
  std::snprintf(line, sizeof line, "%-6s %-13s %-5s %-9s %-4s %8s %8s %8s %8s %9s %6s %9s  %s\n", "level", "method",
                "start", "handles", "loop", "mean%", "max%", "al.mean%", "al.max%", "example%", "iters", "energy",
                "max at frame:vertex");
  out += line;
  for (const FidelityRow& r : report.rows) {
    char energy[16] = "-";
    if (r.held_out_energy >= 0.0) std::snprintf(energy, sizeof energy, "%.3g", r.held_out_energy);
    std::snprintf(line, sizeof line, "%-6s %-13s %-5s %-9s %-4d %8.3f %8.3f %8.3f %8.3f %9.2e %6.2f %9s  %d:%d\n",
                  (std::to_string(r.level) + "/" + std::to_string(r.level_vertices)).c_str(), r.method.c_str(),
                  r.start.c_str(), r.handles.c_str(), r.loop, r.held_out.mean, r.held_out.max, r.held_out.aligned_mean,
                  r.held_out.aligned_max, r.example_max, r.mean_iterations, energy, r.held_out.max_frame,
                  r.held_out.max_vertex);
    out += line;
  }
  return out;
}

}  // namespace shellik::baker

#include "player.h"

#include <chrono>
#include <cmath>
#include <fstream>

namespace shellik::demo {
namespace {

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

std::string Player::open(const std::string& asset_path, const PlayerOptions& options, std::unique_ptr<Player>* out) {
  std::unique_ptr<Player> p(new Player());
  p->options_ = options;
  {
    std::ifstream in(asset_path, std::ios::binary);
    if (!in) return asset_path + ": cannot open the asset file";
    in.seekg(0, std::ios::end);
    const std::streamoff size = in.tellg();
    if (size <= 0) return asset_path + ": empty or unreadable asset file";
    in.seekg(0);
    p->blob_.resize(static_cast<std::size_t>(size));
    if (!in.read(reinterpret_cast<char*>(p->blob_.data()), size)) return asset_path + ": read error";
  }
  if (Status s = Asset::open(p->blob_, &p->asset_); !s.ok())
    return asset_path + ": not a valid shellik asset: " + s.message();
  const Asset& a = p->asset_;
  const std::uint32_t level_index =
      options.level < 0 ? a.level_count() - 1 : static_cast<std::uint32_t>(options.level);
  if (level_index >= a.level_count())
    return asset_path + ": level " + std::to_string(options.level) + " requested, the asset has " +
           std::to_string(a.level_count());
  InstanceConfig config;
  config.level = level_index;
  config.solve_alpha = true;
  if (Status s = Instance::create(a, config, &p->instance_); !s.ok())
    return asset_path + ": cannot create an instance: " + s.message();

  const auto render_to_shell = a.render_to_shell();
  p->shell_to_render_.assign(a.shell_vertex_count(), 0);
  for (std::size_t r = render_to_shell.size(); r-- > 0;) p->shell_to_render_[render_to_shell[r]] = static_cast<std::uint32_t>(r);

  const AssetLevel& level = a.level(level_index);
  const auto rest = level.model.rest_positions();
  p->handle_centroids_.assign(a.handle_count(), Vec3::Zero());
  for (std::uint32_t h = 0; h < a.handle_count(); ++h) {
    const auto shell = a.handle_shell_vertices(h);
    const std::uint32_t first = a.handle_first_vertex(h);
    Vec3 centroid = Vec3::Zero();
    for (std::size_t k = 0; k < shell.size(); ++k) centroid += rest[level.handle_vertices[first + k]];
    if (!shell.empty()) centroid /= static_cast<double>(shell.size());
    p->handle_centroids_[h] = centroid;
    if (a.handle_kind(h) != asset::HandleKind::kTarget) continue;
    for (std::size_t k = 0; k < shell.size(); ++k)
      p->handle_vertices_.push_back({static_cast<std::int32_t>(h), rest[level.handle_vertices[first + k]],
                                     p->shell_to_render_[shell[k]]});
  }
  p->vertex_targets_.resize(p->handle_vertices_.size());
  for (std::size_t e = 0; e < p->handle_vertices_.size(); ++e) p->vertex_targets_[e] = p->handle_vertices_[e].rest;

  const auto render_rest = a.render_rest();
  p->bbox_min_ = Vec3::Constant(1e300);
  p->bbox_max_ = Vec3::Constant(-1e300);
  for (const Float4& v : render_rest) {
    const Vec3 x(v.x, v.y, v.z);
    p->bbox_min_ = p->bbox_min_.cwiseMin(x);
    p->bbox_max_ = p->bbox_max_.cwiseMax(x);
  }
  *out = std::move(p);
  return "";
}

std::string Player::step(double time) {
  const auto start = std::chrono::steady_clock::now();
  track_.evaluate(time, &targets_);
  FrameJob job;
  job.instance = instance_.get();
  job.targets = targets_;
  job.settings.max_iterations = options_.iterations;
  if (options_.mass > 0.0) {
    // The step is the track time since the last frame: 1/fps in playback;
    // a first frame, a loop or a jump back steps 1/60 s.
    const double dt = time - last_time_;
    job.settings.dynamics.mass = options_.mass;
    job.settings.dynamics.damping = options_.damping;
    job.settings.dynamics.time_step = last_time_ >= 0.0 && dt > 0.0 && dt <= 0.25 ? dt : 1.0 / 60.0;
    job.settings.dynamics.max_step = 1.0 / 240.0;
  }
  last_time_ = time;
  const Status s = job.run();
  const double total = ms_since(start);
  if (!s.ok()) return "frame at t = " + std::to_string(time) + " s: " + s.message();
  const SolveTimings& t = job.result.timings;
  stats_ = FrameStats{};
  stats_.time = time;
  stats_.iterations = job.result.iterations;
  stats_.converged = job.result.converged;
  stats_.solve_ms = t.assembly_ms + t.factorization_ms + t.back_substitution_ms + t.line_search_ms;
  stats_.frames_ms = std::max(0.0, total - stats_.solve_ms);
  stats_.coarse_error = job.result.max_handle_error;
  stats_.energy = job.result.energy;
  stats_.inertia_energy = job.result.inertia_energy;
  stats_.blend_energy = job.result.blend_energy;
  stats_.restarted = job.result.restarted;
  stats_.far_above_blend = job.result.far_above_blend;
  stats_.reference_energy = job.result.reference_energy;
  stats_.far_above_reference = job.result.far_above_reference;
  stats_.took_shadow = job.result.took_shadow;

  // Each handle vertex's target, as Instance::set_targets places it.
  for (std::size_t e = 0; e < handle_vertices_.size(); ++e) {
    const HandleVertex& hv = handle_vertices_[e];
    for (const HandleTarget& target : targets_) {
      if (target.handle != hv.handle) continue;
      vertex_targets_[e] = target.kind == HandleTarget::Kind::kPoint
                               ? Vec3(hv.rest + (target.point - handle_centroids_[static_cast<std::size_t>(hv.handle)]))
                               : Vec3(target.transform.leftCols<3>() * hv.rest + target.transform.col(3));
    }
  }
  return "";
}

std::string Player::upsample_cpu(std::span<Float3> positions, std::span<Float3> normals) {
  const auto start = std::chrono::steady_clock::now();
  const Status s = instance_->upsample(positions, normals);
  stats_.upsample_ms = ms_since(start);
  return s.ok() ? "" : std::string("CPU upsampler: ") + s.message();
}

void Player::driven_vertices(std::vector<std::int32_t>* render, std::vector<Vec3>* targets) const {
  render->clear();
  targets->clear();
  for (std::size_t e = 0; e < handle_vertices_.size(); ++e) {
    const HandleVertex& hv = handle_vertices_[e];
    bool driven = false;
    for (const HandleTarget& target : targets_) driven = driven || target.handle == hv.handle;
    if (!driven) continue;
    render->push_back(static_cast<std::int32_t>(hv.render));
    targets->push_back(vertex_targets_[e]);
  }
}

Vec3 Player::target_point(const HandleTarget& target) const {
  if (target.kind == HandleTarget::Kind::kPoint) return target.point;
  const Vec3& c = handle_centroids_[static_cast<std::size_t>(target.handle)];
  return target.transform.leftCols<3>() * c + target.transform.col(3);
}

double Player::render_handle_error(std::span<const Float3> positions) const {
  double worst = 0;
  for (std::size_t e = 0; e < handle_vertices_.size(); ++e) {
    const Float3& x = positions[handle_vertices_[e].render];
    const double d = (Vec3(x.x, x.y, x.z) - vertex_targets_[e]).norm();
    worst = std::isfinite(d) ? std::max(worst, d) : INFINITY;
  }
  return worst;
}

}  // namespace shellik::demo

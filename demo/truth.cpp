#include "truth.h"

#include <cmath>
#include <cstdio>

#include "shellik/baker/fidelity.h"

namespace shellik::demo {
namespace {

// "truth 'PATH': why", once: the loaders' messages may name the file already.
std::string fail(const TruthSource& source, const std::string& why) {
  const std::string named = source.path + ": ";
  return "truth '" + source.path + "': " + (why.starts_with(named) ? why.substr(named.size()) : why);
}

// The asset's examples on the render mesh, each posed exactly and upsampled
// at the level the player plays, so the baseline sees what the runtime can show.
std::string pose_examples(const Player& player, const TruthSource& source, PoseSet* out) {
  const Asset& asset = player.asset();
  std::unique_ptr<Instance> instance;
  const InstanceConfig config{.level = player.instance().level(), .solve_alpha = false};
  if (Status s = Instance::create(asset, config, &instance); !s.ok())
    return fail(source, std::string("cannot create the examples' instance: ") + s.message());
  out->rest.clear();
  for (const Float4& v : asset.render_rest()) out->rest.emplace_back(v.x, v.y, v.z);
  std::vector<Float3> positions(asset.render_vertex_count());
  for (std::uint32_t i = 0; i < asset.example_count(); ++i) {
    Status s = instance->pose_example(i);
    if (s.ok()) s = instance->upsample(positions, {});
    if (!s.ok()) return fail(source, "example " + std::to_string(i) + " on the render mesh: " + s.message());
    std::vector<Vec3> pose;
    pose.reserve(positions.size());
    for (const Float3& p : positions) pose.emplace_back(p.x, p.y, p.z);
    out->examples.push_back(std::move(pose));
  }
  return "";
}

}  // namespace

std::string TruthSummary::line() const {
  char buf[256];
  std::snprintf(buf, sizeof(buf),
                "truth: shellik mean %.2f%% max %.2f%% (aligned %.2f%%) | linear blend mean %.2f%% max %.2f%% "
                "(aligned %.2f%%) over %d frames",
                mean, max, aligned_mean, blend_mean, blend_max, blend_aligned_mean, frames);
  return buf;
}

std::string Truth::open(const TruthSource& source, const Player& player, std::unique_ptr<Truth>* out) {
  std::unique_ptr<Truth> t(new Truth());
  t->source_ = source;
  baker::TruthClip clip;
  const Status s = source.clip.empty() ? baker::load_truth_morph(source.path, &clip)
                                       : baker::load_truth_skinned(source.path, source.clip, source.fps, &clip);
  if (!s.ok()) return fail(source, s.message());
  const Asset& asset = player.asset();
  if (clip.mesh.examples.empty())
    return fail(source, source.clip.empty() ? "no morph targets (one per frame is expected)" : "the clip has no frames");
  if (clip.mesh.rest.size() != asset.render_vertex_count())
    return fail(source, std::to_string(clip.mesh.rest.size()) + " vertices per frame, the asset's render mesh has " +
                            std::to_string(asset.render_vertex_count()));
  t->frames_ = std::move(clip.mesh.examples);
  t->diagonal_ = asset.bbox_diagonal();
  if (std::string e = pose_examples(player, source, &t->examples_); !e.empty()) return e;
  t->blend_ = t->examples_.rest;
  *out = std::move(t);
  return "";
}

void Truth::prepare(const Player& player, double time) {
  // Nearest frame of the truth at this track time, wrapped: the window may
  // play at another speed, headless frame f is at time f / fps.
  const auto n = static_cast<long>(frames_.size());
  frame_ = static_cast<std::int32_t>(((std::lround(time * source_.fps) % n) + n) % n);
  player.driven_vertices(&feet_, &targets_);
  blend_ = feet_.empty() || examples_.examples.empty() ? examples_.rest
                                                       : baker::fitted_linear_blend(examples_, feet_, targets_);
}

TruthFrameError Truth::measure(std::span<const Float3> positions) {
  played_.resize(positions.size());
  for (std::size_t v = 0; v < positions.size(); ++v) played_[v] = Vec3(positions[v].x, positions[v].y, positions[v].z);
  const std::span<const Vec3> truth = truth_pose();
  TruthFrameError e;
  e.truth_frame = frame_;
  const baker::PoseError shellik = baker::pose_error(played_, truth, diagonal_);
  const baker::PoseError blend = baker::pose_error(blend_, truth, diagonal_);
  e.mean = shellik.mean;
  e.max = shellik.max;
  e.aligned_mean = baker::aligned_pose_error(played_, truth, diagonal_).mean;
  e.blend_mean = blend.mean;
  e.blend_max = blend.max;
  e.blend_aligned_mean = baker::aligned_pose_error(blend_, truth, diagonal_).mean;

  sums_.frames += 1;
  sums_.mean += e.mean;
  sums_.aligned_mean += e.aligned_mean;
  sums_.blend_mean += e.blend_mean;
  sums_.blend_aligned_mean += e.blend_aligned_mean;
  // A non-finite frame must show in the max, which std::max would drop.
  sums_.max = std::isfinite(e.max) ? std::max(sums_.max, e.max) : INFINITY;
  sums_.blend_max = std::isfinite(e.blend_max) ? std::max(sums_.blend_max, e.blend_max) : INFINITY;
  const double n = sums_.frames;
  summary_ = sums_;
  summary_.mean /= n;
  summary_.aligned_mean /= n;
  summary_.blend_mean /= n;
  summary_.blend_aligned_mean /= n;
  return e;
}

TruthFrameError Truth::measure(const Player& player) {
  scratch_.resize(player.asset().render_vertex_count());
  if (Status s = player.instance().upsample(scratch_, {}); !s.ok()) scratch_.assign(scratch_.size(), Float3{NAN, NAN, NAN});
  return measure(scratch_);
}

}  // namespace shellik::demo

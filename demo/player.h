// The demo's simulation side, free of Vulkan: a baked asset (.shk), one
// Instance playing it, a Track driving its handles, and per-frame FrameJobs
// with their timings. The renderer (GPU upsampling) or the CPU reference
// upsampler takes it from there.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "shellik/asset.h"
#include "shellik/frame_job.h"
#include "shellik/instance.h"
#include "track.h"

namespace shellik::demo {

struct PlayerOptions {
  // The asset's level of detail (0 = finest coarse shell); -1: the coarsest,
  // what a game would run per character.
  std::int32_t level = -1;
  std::int32_t iterations = 8;    // Gauss–Newton iterations per frame
  // The dynamic mode (SolveSettings::dynamics, issue 25): 0 quasi-static.
  // The painted parts of the asset (the creature's tail) lag and swing;
  // steps of at most 1/240 s inside each frame, so that every --fps gives
  // the same motion.
  double mass = 0.0;
  double damping = 3.0;           // per second
};

struct FrameStats {
  double time = 0;          // track time of the frame (seconds)
  std::int32_t iterations = 0;
  bool converged = false;
  double solve_ms = 0;      // the solver's own timings: assembly, factorisation, back substitution, line search
  double frames_ms = 0;     // the rest of the frame job: targets, cold start, residuals, frame fitting
  double upsample_ms = 0;   // CPU upsampler, the fast one (only with --cpu-upsample)
  double coarse_error = 0;  // the solver's largest handle error on the coarse shell
  // The solve's quality (SolveResult): a hard handle is met by construction,
  // so the foot error says nothing about the pose; these do.
  double energy = 0;
  double blend_energy = -1;  // the fitted linear blend's energy, -1: not computed
  bool restarted = false;    // started from the fitted blend instead of the warm start
  bool far_above_blend = false;
  // The shadow (issue 22): a fresh solve's energy (-1: it did not step),
  // the warm pose far above it, and the frame that took it.
  double reference_energy = -1;
  bool far_above_reference = false;
  bool took_shadow = false;
  double inertia_energy = 0;  // the dynamic mode's mass term (0 when off)
};

class Player {
 public:
  // Reads and opens the asset. Returns "" or the error (naming the file).
  static std::string open(const std::string& asset_path, const PlayerOptions& options, std::unique_ptr<Player>* out);

  void set_track(Track track) { track_ = std::move(track); }
  const Track& track() const { return track_; }

  // Moves the handles to the track at `time` and solves the frame (solve and
  // frame fitting; no upsampling). Returns "" or the error.
  std::string step(double time);
  // The instance's CPU upsampler (the fast one) for the current frame (timed into stats()).
  std::string upsample_cpu(std::span<Float3> positions, std::span<Float3> normals);

  const Asset& asset() const { return asset_; }
  const Instance& instance() const { return *instance_; }
  const FrameStats& stats() const { return stats_; }
  const std::vector<HandleTarget>& targets() const { return targets_; }

  // Where every vertex of the driven handles should be this frame, and the
  // render vertex that shows it (for markers and the foot error).
  const std::vector<Vec3>& handle_vertex_targets() const { return vertex_targets_; }
  // The render vertices of the handles the track drives this frame, one per
  // handle vertex, and their targets (the linear-blend baseline's fit).
  void driven_vertices(std::vector<std::int32_t>* render, std::vector<Vec3>* targets) const;
  // Where the handle's rest centroid goes under `target` (its marker).
  Vec3 target_point(const HandleTarget& target) const;
  // Largest distance between a driven handle vertex on the render mesh and its target.
  double render_handle_error(std::span<const Float3> positions) const;
  // Rest-pose bounding box of the render mesh.
  Vec3 bbox_min() const { return bbox_min_; }
  Vec3 bbox_max() const { return bbox_max_; }

 private:
  Player() = default;
  std::vector<std::byte> blob_;  // the asset points into it
  Asset asset_;
  std::unique_ptr<Instance> instance_;
  PlayerOptions options_;
  double last_time_ = -1.0;  // the last step's track time, for the dynamic mode's step length
  Track track_;
  std::vector<HandleTarget> targets_;
  FrameStats stats_;
  std::vector<std::uint32_t> shell_to_render_;  // a render vertex of each shell vertex
  // Per driven handle vertex entry: its coarse rest position, its render vertex.
  struct HandleVertex {
    std::int32_t handle;
    Vec3 rest;
    std::uint32_t render;
  };
  std::vector<HandleVertex> handle_vertices_;
  std::vector<Vec3> handle_centroids_;  // per handle, coarse rest
  std::vector<Vec3> vertex_targets_;
  Vec3 bbox_min_ = Vec3::Zero(), bbox_max_ = Vec3::Zero();
};

}  // namespace shellik::demo

// --truth: the true pose of every played frame, and how far the played pose
// and a linear-blend baseline land from it (issue 12). A hard handle is met
// by construction, so the foot error says nothing about the pose; this does.
//
//   truth frame f       morph target f of a glTF pose set, or frame f of a
//                       skinned clip sampled at the demo's fps; played frame
//                       f shows truth frame f modulo the truth's frame count
//   shellik             the played render mesh against the truth frame
//   linear blend        the asset's examples on the render mesh, blended with
//                       weights fitted by least squares to this frame's
//                       targets at the driven handles' render vertices: the
//                       plainest thing a user could do instead
//
// Errors are vertex distances in % of the asset's bbox_diagonal(): mean and
// max unaligned, and the mean after the best rigid motion onto the truth.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "player.h"
#include "shellik/pose_set.h"

namespace shellik::demo {

struct TruthSource {
  std::string path;
  std::string clip;  // empty: the file's morph targets are the frames
  double fps = 60;   // a skinned clip is sampled at this rate
};

struct TruthFrameError {
  std::int32_t truth_frame = 0;
  double mean = 0, max = 0, aligned_mean = 0;                    // shellik
  double blend_mean = 0, blend_max = 0, blend_aligned_mean = 0;  // the linear blend
};

// Over the measured frames: mean of the per-frame means, max of the maxima.
struct TruthSummary {
  std::int32_t frames = 0;
  double mean = 0, max = 0, aligned_mean = 0;
  double blend_mean = 0, blend_max = 0, blend_aligned_mean = 0;
  // "truth: shellik mean 1.23% max 4.56% (aligned 0.98%) | linear blend mean
  //  2.34% max 6.78% (aligned 1.11%) over N frames"
  std::string line() const;
};

class Truth {
 public:
  // Loads the truth and checks it against the player's asset, then poses the
  // asset's examples on the render mesh once (a fixed-α Instance at the
  // player's level). Returns "" or the error, naming the file.
  static std::string open(const TruthSource& source, const Player& player, std::unique_ptr<Truth>* out);

  std::int32_t frame_count() const { return static_cast<std::int32_t>(frames_.size()); }
  const TruthSource& source() const { return source_; }

  // After player.step(time): picks the truth frame and fits the linear blend
  // to the player's targets (blend_pose() and truth_pose() are then ready to draw).
  void prepare(const Player& player, double time);
  std::span<const Vec3> truth_pose() const { return frames_[static_cast<std::size_t>(frame_)]; }
  std::span<const Vec3> blend_pose() const { return blend_; }

  // The errors of the prepared frame, `positions` being the played render
  // mesh; adds them to summary().
  TruthFrameError measure(std::span<const Float3> positions);
  // The same from the player's instance (the CPU upsampler): the window,
  // which does not read the GPU pass's output back.
  TruthFrameError measure(const Player& player);
  const TruthSummary& summary() const { return summary_; }

 private:
  Truth() = default;
  TruthSource source_;
  double diagonal_ = 1;
  std::vector<std::vector<Vec3>> frames_;  // [frame][render vertex]
  PoseSet examples_;                       // the asset's examples on the render mesh
  std::int32_t frame_ = 0;
  std::vector<std::int32_t> feet_;
  std::vector<Vec3> targets_, blend_, played_;
  std::vector<Float3> scratch_;
  TruthSummary sums_, summary_;
};

}  // namespace shellik::demo

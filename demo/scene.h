// What the demo draws besides the mesh, as coloured lines: the ground grid
// (under the rest pose, +Y up), a marker per target, optionally the coarse
// shell as a wireframe with its vertices, and the handle vertices. And the
// orbit camera that frames it all.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "player.h"
#include "renderer.h"
#include "truth.h"

namespace shellik::demo {

struct ViewToggles {
  bool grid = true;
  bool targets = true;
  bool handles = false;  // 'h': the handle vertices where the solver put them
  bool coarse = false;   // 'c': the coarse shell's wireframe and vertices
};

struct OrbitCamera {
  Eigen::Vector3f target = Eigen::Vector3f::Zero();
  float yaw = 0, pitch = 0.3f, distance = 1;  // radians, radians, world units
  Eigen::Vector3f eye() const;
  Eigen::Matrix4f view_proj(float aspect) const;
  // Frames the player's rest pose from its long side, a little from above.
  static OrbitCamera framing(const Player& player);
};

// The on-screen text: time, speed, timings (solve, frames, GPU pass or CPU
// upsampler), α per example by name, the frame's error against --truth and
// (window) the keys.
struct HudInfo {
  double upsample_ms = 0;  // GPU pass, or CPU upsampler with cpu = true
  bool cpu = false;
  double speed = 1;
  bool paused = false;
  bool keys = false;
  const TruthFrameError* truth = nullptr;  // this frame's errors, with --truth
};
// "truth frame 3  shellik mean 0.12% max 0.50% aligned 0.10%  |  linear blend ...".
std::string truth_text(const TruthFrameError& e);
void build_hud(const Player& player, const HudInfo& info, VkExtent2D extent, std::vector<LineVertex>* overlay);
// α as "name value  name value ...".
std::string alpha_text(const Player& player);

class Scene {
 public:
  explicit Scene(const Player& player);
  // Lines for the current frame, into `depth` (depth tested) and `top` (always visible).
  void build(const Player& player, const ViewToggles& toggles, std::vector<LineVertex>* depth,
             std::vector<LineVertex>* top) const;

 private:
  std::vector<LineVertex> grid_;
  std::vector<std::pair<int, int>> coarse_edges_;
  float marker_size_ = 0.01f;
};

}  // namespace shellik::demo

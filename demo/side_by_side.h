// --side-by-side (headless, the README's picture): truth | shellik | linear
// blend in one frame. The truth and the blend are host-written vertex
// buffers, drawn as two more copies of the render mesh moved along the
// camera's right axis and tinted; shellik (the GPU pass's output, with the
// grid and the target markers) stays in the middle, where the scene is.
#pragma once

#include <array>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "player.h"
#include "renderer.h"
#include "scene.h"
#include "vk_context.h"

namespace shellik::demo {

class SideBySide {
 public:
  // `camera`: the single-mesh framing, pulled back here so that all three fit
  // an image of `aspect` (width / height).
  SideBySide(const VulkanContext& vk, const Player& player, const OrbitCamera& camera, float aspect);
  ~SideBySide();
  SideBySide(const SideBySide&) = delete;
  SideBySide& operator=(const SideBySide&) = delete;

  const OrbitCamera& camera() const { return camera_; }
  // This frame's truth and blend (render vertices); the previous submission
  // must be finished. Normals: area-weighted, from the render triangles.
  void update(std::span<const Vec3> truth, std::span<const Vec3> blend);
  std::span<const MeshDraw> meshes() const { return meshes_; }
  // "truth", "shellik", "linear blend" under each copy.
  void add_labels(const Eigen::Matrix4f& view_proj, VkExtent2D extent, std::vector<LineVertex>* overlay) const;

 private:
  void write(const Buffer& buffer, std::span<const Vec3> positions);

  const VulkanContext& vk_;
  std::span<const std::uint32_t> triangles_;
  Eigen::Vector3f center_ = Eigen::Vector3f::Zero(), right_ = Eigen::Vector3f::UnitX();
  float spacing_ = 1;
  OrbitCamera camera_;
  Buffer truth_, blend_;
  std::array<MeshDraw, 2> meshes_;
  std::vector<Vec3> normals_;
};

}  // namespace shellik::demo

#include "side_by_side.h"

#include <algorithm>
#include <cmath>
#include <string_view>

#include "text.h"

namespace shellik::demo {

SideBySide::SideBySide(const VulkanContext& vk, const Player& player, const OrbitCamera& camera, float aspect)
    : vk_(vk), triangles_(player.asset().render_triangles()), camera_(camera) {
  const Vec3 lo = player.bbox_min(), hi = player.bbox_max();
  center_ = (0.5 * (lo + hi)).cast<float>();
  const Eigen::Vector3f forward = (camera.target - camera.eye()).normalized();
  right_ = forward.cross(Eigen::Vector3f::UnitY()).normalized();
  // The rest box's width on screen, and a margin between the copies.
  const Eigen::Vector3f size = (hi - lo).cast<float>();
  const float width = right_.cwiseAbs().dot(size);
  spacing_ = 1.15f * width;
  // The single framing is made for about 4:3; widen the view for three copies.
  const float grow = (2 * spacing_ + width) / std::max(width, 1e-6f) * (4.0f / 3.0f) / aspect;
  camera_.distance *= std::max(1.0f, grow);

  const VkDeviceSize bytes = sizeof(RenderVertex) * std::max<std::uint32_t>(player.asset().render_vertex_count(), 1);
  truth_ = vk.create_buffer(bytes, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, true);
  blend_ = vk.create_buffer(bytes, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, true);
  meshes_[0] = {truth_.buffer, -spacing_ * right_, Eigen::Vector3f(0.30f, 0.50f, 0.28f)};
  meshes_[1] = {blend_.buffer, spacing_ * right_, Eigen::Vector3f(0.22f, 0.34f, 0.58f)};
}

SideBySide::~SideBySide() {
  vkDeviceWaitIdle(vk_.device());
  vk_.destroy(truth_);
  vk_.destroy(blend_);
}

void SideBySide::update(std::span<const Vec3> truth, std::span<const Vec3> blend) {
  write(truth_, truth);
  write(blend_, blend);
}

void SideBySide::write(const Buffer& buffer, std::span<const Vec3> positions) {
  normals_.assign(positions.size(), Vec3::Zero());
  for (std::size_t t = 0; t + 2 < triangles_.size(); t += 3) {
    const std::uint32_t a = triangles_[t], b = triangles_[t + 1], c = triangles_[t + 2];
    const Vec3 n = (positions[b] - positions[a]).cross(positions[c] - positions[a]);  // |n| = 2 · area
    normals_[a] += n;
    normals_[b] += n;
    normals_[c] += n;
  }
  auto* out = static_cast<RenderVertex*>(buffer.mapped);
  for (std::size_t v = 0; v < positions.size(); ++v) {
    const Vec3 n = normals_[v].normalized();
    const Eigen::Vector3f p = positions[v].cast<float>(), m = n.cast<float>();
    out[v] = RenderVertex{{p.x(), p.y(), p.z(), 1.0f}, {m.x(), m.y(), m.z(), 0.0f}};
  }
}

void SideBySide::add_labels(const Eigen::Matrix4f& view_proj, VkExtent2D extent,
                            std::vector<LineVertex>* overlay) const {
  const float scale = extent.width >= 1000 ? 2.0f : 1.0f;
  const std::pair<std::string_view, float> labels[] = {{"truth", -spacing_}, {"shellik", 0.0f}, {"linear blend", spacing_}};
  for (const auto& [text, along] : labels) {
    const Eigen::Vector4f clip = view_proj * (center_ + along * right_).homogeneous();
    if (!(clip.w() > 0)) continue;
    const float x = 0.5f * (clip.x() / clip.w() + 1.0f) * static_cast<float>(extent.width);
    const float half = 0.5f * 6.0f * scale * static_cast<float>(text.size());
    add_text(text, x - half, static_cast<float>(extent.height) - 8 - 7 * scale, scale, {0.9f, 0.9f, 0.85f}, extent,
             overlay);
  }
}

}  // namespace shellik::demo

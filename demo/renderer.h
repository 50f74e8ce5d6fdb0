// The demo's drawing (Vulkan 1.0): one render pass with a colour and a depth
// attachment, and four pipelines:
//   mesh     the render mesh, lit, read straight from a RenderVertex buffer
//            (the GPU upsampler's output, or a host copy of the CPU upsampler's);
//   lines    depth-tested world-space lines (the ground grid);
//   on top   lines without depth test (targets, handles, the coarse mesh);
//   overlay  screen-space triangles without depth test (the text).
// Where the frame goes (a swapchain image, an offscreen image) is the
// caller's: it passes the framebuffer and the final layout of the colour
// attachment at creation.
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>
#include <span>

#include <Eigen/Core>

#include "shellik/asset.h"
#include "vk_context.h"

namespace shellik::demo {

struct LineVertex {
  float position[3];
  float color[3];
};

// One more copy of the render mesh (--side-by-side: truth | shellik | blend),
// moved by `offset` in world space and shaded in its own colour.
struct MeshDraw {
  VkBuffer vertices = VK_NULL_HANDLE;  // render_vertex_count RenderVertex
  Eigen::Vector3f offset = Eigen::Vector3f::Zero();
  Eigen::Vector3f color = Eigen::Vector3f::Zero();
};

struct DrawInputs {
  VkBuffer mesh_vertices = VK_NULL_HANDLE;  // render_vertex_count RenderVertex
  std::span<const MeshDraw> extra_meshes;   // drawn beside it
  Eigen::Matrix4f view_proj = Eigen::Matrix4f::Identity();
  Eigen::Vector3f eye = Eigen::Vector3f::Zero();
  std::span<const LineVertex> depth_lines;  // line list
  std::span<const LineVertex> top_lines;    // line list
  std::span<const LineVertex> overlay;      // triangle list, in clip space (x, y in [-1, 1], z = 0)
};

class Renderer {
 public:
  // `final_layout`: the colour attachment's layout after the pass
  // (PRESENT_SRC_KHR for a swapchain, TRANSFER_SRC_OPTIMAL for readback).
  Renderer(const VulkanContext& vk, const Asset& asset, VkFormat color_format, VkImageLayout final_layout);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  VkRenderPass render_pass() const { return render_pass_; }
  // A framebuffer of this render pass over a colour and a depth view (the
  // caller destroys it): the offscreen target and each swapchain image use one.
  VkFramebuffer create_framebuffer(VkImageView color, VkImageView depth, VkExtent2D extent) const;
  VkFormat depth_format() const { return depth_format_; }
  static constexpr float kClearColor[3] = {0.11f, 0.12f, 0.15f};
  static constexpr float kMeshColor[3] = {0.55f, 0.30f, 0.16f};

  // Copies the lines into this renderer's host buffers (the previous frame's
  // commands must be finished) and records the pass into `cmd`.
  void record(VkCommandBuffer cmd, VkFramebuffer framebuffer, VkExtent2D extent, const DrawInputs& in);

 private:
  VkPipeline make_pipeline(bool mesh, VkPrimitiveTopology topology, bool depth);
  std::uint32_t upload(Buffer& buffer, std::uint32_t& capacity, std::span<const LineVertex> lines);

  const VulkanContext& vk_;
  VkFormat depth_format_;
  std::uint32_t index_count_ = 0;
  Buffer indices_;
  Buffer depth_lines_, top_lines_, overlay_;
  std::uint32_t depth_capacity_ = 0, top_capacity_ = 0, overlay_capacity_ = 0;
  VkRenderPass render_pass_ = VK_NULL_HANDLE;
  VkPipelineLayout mesh_layout_ = VK_NULL_HANDLE, line_layout_ = VK_NULL_HANDLE;
  VkShaderModule mesh_vert_ = VK_NULL_HANDLE, mesh_frag_ = VK_NULL_HANDLE;
  VkShaderModule line_vert_ = VK_NULL_HANDLE, line_frag_ = VK_NULL_HANDLE;
  VkPipeline mesh_pipeline_ = VK_NULL_HANDLE, line_pipeline_ = VK_NULL_HANDLE;
  VkPipeline top_pipeline_ = VK_NULL_HANDLE, overlay_pipeline_ = VK_NULL_HANDLE;
};

// A right-handed view looking from `eye` at `target` with +Y up, and a
// Vulkan perspective projection (y down in clip space, depth in [0, 1]).
Eigen::Matrix4f look_at(const Eigen::Vector3f& eye, const Eigen::Vector3f& target);
Eigen::Matrix4f perspective(float fov_y_radians, float aspect, float z_near, float z_far);

}  // namespace shellik::demo

// Where the demo's render-mesh vertices come from: the Vulkan compute pass
// (shellik::gpu, the default) recorded into the frame's command buffer ahead
// of the draw, or, with --cpu-upsample, the fast CPU upsampler written into a
// host-visible vertex buffer. Either way the renderer draws one RenderVertex
// buffer. It also times the GPU pass with timestamp queries and can copy the
// vertices back to the host (headless mode: foot errors, export).
#pragma once

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "player.h"
#include "shellik/gpu/upsample_pass.h"
#include "vk_context.h"

namespace shellik::demo {

class Upsampler {
 public:
  Upsampler(const VulkanContext& vk, const Player& player, bool cpu);
  ~Upsampler();
  Upsampler(const Upsampler&) = delete;
  Upsampler& operator=(const Upsampler&) = delete;

  bool cpu() const { return cpu_; }
  // Before the submission: this frame's coarse frames and α (GPU), or the
  // CPU upsampler's output (CPU). The previous submission must be finished.
  std::string update(Player& player);
  // Records the pass (GPU: timestamps, the two dispatches and the barrier
  // that makes the output readable as vertex input and by transfers).
  void record(VkCommandBuffer cmd);
  // Records a copy of the output into the host readback buffer (GPU mode).
  void record_readback(VkCommandBuffer cmd);

  VkBuffer vertex_buffer() const;
  // After the submission completed: the GPU pass's time (ms; 0 without
  // timestamps or in CPU mode) and the vertices (needs record_readback in GPU mode).
  double gpu_ms() const;
  std::span<const RenderVertex> vertices() const;

 private:
  const VulkanContext& vk_;
  bool cpu_;
  std::uint32_t count_;
  std::unique_ptr<gpu::UpsamplePass> pass_;
  std::unique_ptr<gpu::GpuBinding> binding_;
  std::unique_ptr<gpu::GpuInstance> instance_;
  bool staging_recorded_ = false;
  VkQueryPool queries_ = VK_NULL_HANDLE;
  Buffer host_;  // CPU: the vertex buffer; GPU: the readback buffer
  std::vector<Float3> positions_, normals_;
};

}  // namespace shellik::demo

// The GPU yardstick of bench_upsample (Baseline/lbs_gpu, issue 15): a plain
// linear-blend-skinning compute shader (shaders/bench_lbs_skin.comp), K = 8,
// positions only, on the same binding as the upsampler, run the way the
// Upsample/gpu rows run the pass: the CPU writes this frame's bone matrices
// into mapped memory, records one dispatch per character into one command
// buffer, submits it and waits on a fence.
//
// Its vertex records are in render order (what a game's skinned mesh has), in
// device-local memory uploaded through a staging copy, so the yardstick is as
// fair on a discrete GPU as on lavapipe.
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "shellik/upsample.h"
#include "vk_test_device.h"

namespace shellik::bench {

class LbsGpuBaseline {
 public:
  LbsGpuBaseline() = default;
  ~LbsGpuBaseline();
  LbsGpuBaseline(const LbsGpuBaseline&) = delete;
  LbsGpuBaseline& operator=(const LbsGpuBaseline&) = delete;

  // Pipeline, buffers and `characters` output buffers for `data`. "" or what failed.
  std::string create(testing::VulkanTestDevice* device, const UpsampleData& data, std::uint32_t characters);
  // One frame of every character (all with `frames`). "" or what failed.
  std::string run(std::span<const CoarseFrame> frames);
  // Character c's positions (vec4, w = 1), after run().
  std::string read_positions(std::uint32_t c, std::vector<Float4>* out) const;

 private:
  struct Buffer {
    VkBuffer buffer = VK_NULL_HANDLE;
    VkDeviceMemory memory = VK_NULL_HANDLE;
  };
  std::string make_buffer(VkDeviceSize bytes, VkBufferUsageFlags usage, VkMemoryPropertyFlags flags, Buffer* out);
  void destroy(Buffer* b);

  testing::VulkanTestDevice* device_ = nullptr;
  const UpsampleData* data_ = nullptr;
  VkPhysicalDeviceMemoryProperties memory_{};
  Buffer vertices_, bones_;
  std::vector<Buffer> positions_;
  float* mapped_bones_ = nullptr;
  VkDescriptorSetLayout set_layout_ = VK_NULL_HANDLE;
  VkPipelineLayout pipeline_layout_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
  VkDescriptorPool pool_ = VK_NULL_HANDLE;
  std::vector<VkDescriptorSet> sets_;
  VkCommandPool command_pool_ = VK_NULL_HANDLE;
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
};

}  // namespace shellik::bench

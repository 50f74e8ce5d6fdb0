// The Vulkan device the GPU benchmarks share (bench_upsample, bench_crowd):
// one per process, made on first use without validation (it would dominate
// the timings), with the upsampling pass, one command buffer and a fence.
#pragma once

#include <memory>
#include <string>

#include "shellik/gpu/upsample_pass.h"
#include "vk_test_device.h"

namespace shellik::bench {

struct Gpu {
  std::string error;  // non-empty: no device, and why
  testing::VulkanTestDevice device;
  std::unique_ptr<gpu::UpsamplePass> pass;
  VkCommandPool pool = VK_NULL_HANDLE;
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  VkFence fence = VK_NULL_HANDLE;
  ~Gpu();
};

Gpu& gpu_context();

}  // namespace shellik::bench

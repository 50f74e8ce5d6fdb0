#include "bench_gpu_context.h"

namespace shellik::bench {

Gpu::~Gpu() {
  if (device.device() == VK_NULL_HANDLE) return;
  vkDeviceWaitIdle(device.device());
  if (fence != VK_NULL_HANDLE) vkDestroyFence(device.device(), fence, nullptr);
  if (pool != VK_NULL_HANDLE) vkDestroyCommandPool(device.device(), pool, nullptr);
  pass.reset();
}

Gpu& gpu_context() {
  static Gpu g;
  static bool made = false;
  if (made) return g;
  made = true;
  g.error = g.device.create(/*validation=*/false);
  if (!g.error.empty()) return g;
  gpu::VulkanDeviceInfo info;
  info.physical_device = g.device.physical_device();
  info.device = g.device.device();
  info.queue_family_index = g.device.queue_family();
  if (Status s = gpu::UpsamplePass::create(info, &g.pass); !s.ok()) {
    g.error = s.message();
    return g;
  }
  VkCommandPoolCreateInfo pi{};
  pi.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO;
  pi.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  pi.queueFamilyIndex = g.device.queue_family();
  VkCommandBufferAllocateInfo ai{};
  ai.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO;
  ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ai.commandBufferCount = 1;
  VkFenceCreateInfo fi{};
  fi.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO;
  if (vkCreateCommandPool(g.device.device(), &pi, nullptr, &g.pool) != VK_SUCCESS ||
      (ai.commandPool = g.pool, vkAllocateCommandBuffers(g.device.device(), &ai, &g.cmd)) != VK_SUCCESS ||
      vkCreateFence(g.device.device(), &fi, nullptr, &g.fence) != VK_SUCCESS)
    g.error = "command pool, command buffer or fence creation failed";
  return g;
}

}  // namespace shellik::bench

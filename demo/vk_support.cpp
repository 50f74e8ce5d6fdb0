#include "vk_support.h"

#include <cstdio>
#include <cstring>
#include <vector>

namespace shellik::vk_support {

std::string failure(const char* call, VkResult result) {
  char text[128];
  std::snprintf(text, sizeof(text), "%s failed (VkResult %d)", call, static_cast<int>(result));
  return text;
}

bool has_instance_layer(const char* name) {
  std::uint32_t count = 0;
  if (vkEnumerateInstanceLayerProperties(&count, nullptr) != VK_SUCCESS) return false;
  std::vector<VkLayerProperties> props(count);
  if (vkEnumerateInstanceLayerProperties(&count, props.data()) != VK_SUCCESS) return false;
  for (const VkLayerProperties& p : props)
    if (std::strcmp(p.layerName, name) == 0) return true;
  return false;
}

std::uint32_t find_memory_type(const VkPhysicalDeviceMemoryProperties& memory, std::uint32_t bits,
                               VkMemoryPropertyFlags flags) {
  for (std::uint32_t i = 0; i < memory.memoryTypeCount; ++i)
    if ((bits & (1u << i)) && (memory.memoryTypes[i].propertyFlags & flags) == flags) return i;
  return VK_MAX_MEMORY_TYPES;
}

std::string find_queue_family(VkInstance instance, const QueueFamilyFilter& accept, VkPhysicalDevice* device,
                              std::uint32_t* family) {
  *device = VK_NULL_HANDLE;
  std::uint32_t count = 0;
  vkEnumeratePhysicalDevices(instance, &count, nullptr);
  if (count == 0) return "no Vulkan physical device";
  std::vector<VkPhysicalDevice> devices(count);
  vkEnumeratePhysicalDevices(instance, &count, devices.data());
  for (VkPhysicalDevice d : devices) {
    std::uint32_t families = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(d, &families, nullptr);
    std::vector<VkQueueFamilyProperties> props(families);
    vkGetPhysicalDeviceQueueFamilyProperties(d, &families, props.data());
    for (std::uint32_t f = 0; f < families; ++f)
      if (accept(d, f, props[f])) {
        *device = d;
        *family = f;
        return "";
      }
  }
  return "";
}

std::string create_device(VkPhysicalDevice physical, std::uint32_t family, std::span<const char* const> extensions,
                          VkCommandPoolCreateFlags pool_flags, VkDevice* device, VkQueue* queue, VkCommandPool* pool) {
  const float priority = 1.0f;
  VkDeviceQueueCreateInfo qi{};
  qi.sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO;
  qi.queueFamilyIndex = family;
  qi.queueCount = 1;
  qi.pQueuePriorities = &priority;
  VkDeviceCreateInfo di{};
  di.sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO;
  di.queueCreateInfoCount = 1;
  di.pQueueCreateInfos = &qi;
  di.enabledExtensionCount = static_cast<std::uint32_t>(extensions.size());
  di.ppEnabledExtensionNames = extensions.data();
  if (VkResult r = vkCreateDevice(physical, &di, nullptr, device); r != VK_SUCCESS) {
    *device = VK_NULL_HANDLE;
    return failure("vkCreateDevice", r);
  }
  vkGetDeviceQueue(*device, family, 0, queue);
  VkCommandPoolCreateInfo pi{};
  pi.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO;
  pi.flags = pool_flags;
  pi.queueFamilyIndex = family;
  if (VkResult r = vkCreateCommandPool(*device, &pi, nullptr, pool); r != VK_SUCCESS) {
    *pool = VK_NULL_HANDLE;
    return failure("vkCreateCommandPool", r);
  }
  return "";
}

void destroy_device_and_instance(VkInstance instance, VkDebugUtilsMessengerEXT messenger, VkDevice device,
                                 VkCommandPool pool) {
  if (device != VK_NULL_HANDLE) {
    vkDeviceWaitIdle(device);
    if (pool != VK_NULL_HANDLE) vkDestroyCommandPool(device, pool, nullptr);
    vkDestroyDevice(device, nullptr);
  }
  if (messenger != VK_NULL_HANDLE) {
    auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance, "vkDestroyDebugUtilsMessengerEXT"));
    if (destroy != nullptr) destroy(instance, messenger, nullptr);
  }
  if (instance != VK_NULL_HANDLE) vkDestroyInstance(instance, nullptr);
}

std::string create_buffer(VkDevice device, const VkPhysicalDeviceMemoryProperties& memory, VkDeviceSize size,
                          VkBufferUsageFlags usage, VkMemoryPropertyFlags flags, VkBuffer* buffer,
                          VkDeviceMemory* allocation) {
  *buffer = VK_NULL_HANDLE;
  *allocation = VK_NULL_HANDLE;
  VkBufferCreateInfo bi{};
  bi.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
  bi.size = size;
  bi.usage = usage;
  bi.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  if (VkResult r = vkCreateBuffer(device, &bi, nullptr, buffer); r != VK_SUCCESS) {
    *buffer = VK_NULL_HANDLE;
    return failure("vkCreateBuffer", r);
  }
  VkMemoryRequirements req{};
  vkGetBufferMemoryRequirements(device, *buffer, &req);
  std::string error;
  VkMemoryAllocateInfo ai{};
  ai.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO;
  ai.allocationSize = req.size;
  ai.memoryTypeIndex = find_memory_type(memory, req.memoryTypeBits, flags);
  if (ai.memoryTypeIndex == VK_MAX_MEMORY_TYPES) {
    error = "no suitable Vulkan memory type";
  } else if (VkResult r = vkAllocateMemory(device, &ai, nullptr, allocation); r != VK_SUCCESS) {
    *allocation = VK_NULL_HANDLE;
    error = failure("vkAllocateMemory", r);
  } else if (VkResult b = vkBindBufferMemory(device, *buffer, *allocation, 0); b != VK_SUCCESS) {
    error = failure("vkBindBufferMemory", b);
  }
  if (!error.empty()) {
    vkDestroyBuffer(device, *buffer, nullptr);
    if (*allocation != VK_NULL_HANDLE) vkFreeMemory(device, *allocation, nullptr);
    *buffer = VK_NULL_HANDLE;
    *allocation = VK_NULL_HANDLE;
  }
  return error;
}

std::string allocate_command_buffer(VkDevice device, VkCommandPool pool, VkCommandBuffer* cmd) {
  VkCommandBufferAllocateInfo ai{};
  ai.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO;
  ai.commandPool = pool;
  ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ai.commandBufferCount = 1;
  *cmd = VK_NULL_HANDLE;
  if (VkResult r = vkAllocateCommandBuffers(device, &ai, cmd); r != VK_SUCCESS)
    return failure("vkAllocateCommandBuffers", r);
  return {};
}

std::string submit_and_wait(VkDevice device, VkQueue queue, VkCommandPool pool,
                            const std::function<void(VkCommandBuffer)>& fill) {
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  if (std::string error = allocate_command_buffer(device, pool, &cmd); !error.empty()) return error;
  std::string error;
  VkCommandBufferBeginInfo bi{};
  bi.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO;
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  if (VkResult r = vkBeginCommandBuffer(cmd, &bi); r != VK_SUCCESS) error = failure("vkBeginCommandBuffer", r);
  if (error.empty()) {
    fill(cmd);
    if (VkResult r = vkEndCommandBuffer(cmd); r != VK_SUCCESS) error = failure("vkEndCommandBuffer", r);
  }
  VkFence fence = VK_NULL_HANDLE;
  if (error.empty()) {
    VkFenceCreateInfo fi{};
    fi.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO;
    if (VkResult r = vkCreateFence(device, &fi, nullptr, &fence); r != VK_SUCCESS) error = failure("vkCreateFence", r);
  }
  if (error.empty()) {
    VkSubmitInfo si{};
    si.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO;
    si.commandBufferCount = 1;
    si.pCommandBuffers = &cmd;
    if (VkResult r = vkQueueSubmit(queue, 1, &si, fence); r != VK_SUCCESS) {
      error = failure("vkQueueSubmit", r);
    } else if (VkResult w = vkWaitForFences(device, 1, &fence, VK_TRUE, UINT64_MAX); w != VK_SUCCESS) {
      error = failure("vkWaitForFences", w);
    }
  }
  if (fence != VK_NULL_HANDLE) vkDestroyFence(device, fence, nullptr);
  vkFreeCommandBuffers(device, pool, 1, &cmd);
  return error;
}

void record_transfer_to_host_barrier(VkCommandBuffer cmd) {
  VkMemoryBarrier barrier{};
  barrier.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER;
  barrier.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
  barrier.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &barrier, 0, nullptr, 0,
                       nullptr);
}

}  // namespace shellik::vk_support

// The demo's Vulkan device (it plays the engine's part for shellik::gpu): an
// instance, one physical device with a queue that does graphics and compute
// (and presents, when a surface is given), a command pool, and small buffer
// and image helpers. Failures throw VulkanError with the call and VkResult;
// the demo's main turns them into a message and exit code 1.
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace shellik::demo {

struct VulkanError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

void vk_check(VkResult result, const char* call);

struct Buffer {
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkDeviceSize size = 0;
  void* mapped = nullptr;  // host-visible buffers only
};

struct Image {
  VkImage image = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkImageView view = VK_NULL_HANDLE;
};

class VulkanContext {
 public:
  VulkanContext() = default;
  ~VulkanContext();
  VulkanContext(const VulkanContext&) = delete;
  VulkanContext& operator=(const VulkanContext&) = delete;

  // The instance, with the given extensions (a window's surface extensions) and,
  // when asked and installed, the Khronos validation layer.
  void create_instance(const std::vector<const char*>& extensions, bool validation);
  // Picks a device with one queue family for graphics + compute (+ present to
  // `surface` when it is not null) and creates the device, queue and pool.
  void create_device(VkSurfaceKHR surface);

  VkInstance instance() const { return instance_; }
  VkPhysicalDevice physical_device() const { return physical_; }
  VkDevice device() const { return device_; }
  VkQueue queue() const { return queue_; }
  std::uint32_t queue_family() const { return family_; }
  VkCommandPool command_pool() const { return pool_; }
  const VkPhysicalDeviceProperties& properties() const { return properties_; }
  // Timestamps on the queue (nanoseconds per tick), or 0 where unsupported.
  double timestamp_ns() const { return timestamp_ns_; }
  // Warnings and errors the validation layer reported (printed on stderr as they come).
  int validation_messages() const { return validation_messages_; }

  // A primary command buffer from the context's pool (free it with vkFreeCommandBuffers).
  VkCommandBuffer allocate_command_buffer() const;
  std::uint32_t memory_type(std::uint32_t bits, VkMemoryPropertyFlags flags) const;
  Buffer create_buffer(VkDeviceSize size, VkBufferUsageFlags usage, bool host_visible) const;
  void destroy(Buffer& buffer) const;
  Image create_image(std::uint32_t width, std::uint32_t height, VkFormat format, VkImageUsageFlags usage,
                     VkImageAspectFlags aspect) const;
  void destroy(Image& image) const;
  // A format usable as a depth attachment (D32 float preferred).
  VkFormat depth_format() const;

  // Records with `fill` into a one-shot command buffer, submits and waits.
  void submit_and_wait(const std::function<void(VkCommandBuffer)>& fill) const;

 private:
  VkInstance instance_ = VK_NULL_HANDLE;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  VkCommandPool pool_ = VK_NULL_HANDLE;
  std::uint32_t family_ = 0;
  VkPhysicalDeviceProperties properties_{};
  VkPhysicalDeviceMemoryProperties memory_{};
  double timestamp_ns_ = 0;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  int validation_messages_ = 0;
};

}  // namespace shellik::demo

// A headless Vulkan device for the GPU pass's tests and benchmark: an
// instance (optionally with the Khronos validation layer, synchronisation
// validation and a debug-utils messenger that counts what it reports), the
// first physical device with a compute queue, one queue, a command pool, and
// helpers to submit a one-shot command buffer and read a buffer back.
// No window, no surface. Free of GoogleTest so the benchmark can use it.
// What it does as the demo's device does comes from demo/vk_support.h.
#pragma once

#include <vulkan/vulkan.h>

#include <atomic>
#include <cstddef>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

namespace shellik::testing {

class VulkanTestDevice {
 public:
  VulkanTestDevice() = default;
  ~VulkanTestDevice();
  VulkanTestDevice(const VulkanTestDevice&) = delete;
  VulkanTestDevice& operator=(const VulkanTestDevice&) = delete;

  // Returns "" on success, else why there is no device. `validation` asks for
  // VK_LAYER_KHRONOS_validation (and synchronisation validation where the
  // layer offers VK_EXT_validation_features); `*validation_missing` says
  // whether the layer was absent (the device is created without it then).
  std::string create(bool validation, bool* validation_missing = nullptr);

  VkInstance instance() const { return instance_; }
  VkPhysicalDevice physical_device() const { return physical_; }
  VkDevice device() const { return device_; }
  VkQueue queue() const { return queue_; }
  std::uint32_t queue_family() const { return family_; }
  const std::string& device_name() const { return device_name_; }

  // Records with `fill` into a fresh primary command buffer, submits it and
  // waits for it. Returns "" or what failed.
  std::string submit_and_wait(const std::function<void(VkCommandBuffer)>& fill);

  // Copies `bytes` of a device buffer (TRANSFER_SRC usage, last written by a
  // compute shader) into `out`, through a host-visible buffer.
  std::string read_buffer(VkBuffer buffer, std::size_t bytes, void* out);

  // Validation messages of severity warning or error seen so far (and their text).
  int reported() const { return reported_.load(); }
  std::string reports() const;
  void clear_reports();

 private:
  static VKAPI_ATTR VkBool32 VKAPI_CALL on_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                   VkDebugUtilsMessageTypeFlagsEXT types,
                                                   const VkDebugUtilsMessengerCallbackDataEXT* data, void* user);

  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  VkCommandPool pool_ = VK_NULL_HANDLE;
  std::uint32_t family_ = 0;
  std::string device_name_;
  VkPhysicalDeviceMemoryProperties memory_{};

  std::atomic<int> reported_{0};
  mutable std::mutex mutex_;
  std::vector<std::string> messages_;
};

}  // namespace shellik::testing

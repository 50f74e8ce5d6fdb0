#include "vk_test_device.h"

#include <cstring>

#include "vk_support.h"

namespace shellik::testing {
namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

bool has_extension(const char* layer, const char* name) {
  std::uint32_t count = 0;
  if (vkEnumerateInstanceExtensionProperties(layer, &count, nullptr) != VK_SUCCESS) return false;
  std::vector<VkExtensionProperties> props(count);
  if (vkEnumerateInstanceExtensionProperties(layer, &count, props.data()) != VK_SUCCESS) return false;
  for (const VkExtensionProperties& p : props)
    if (std::strcmp(p.extensionName, name) == 0) return true;
  return false;
}

using vk_support::failure;

}  // namespace

VKAPI_ATTR VkBool32 VKAPI_CALL VulkanTestDevice::on_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                            VkDebugUtilsMessageTypeFlagsEXT /*types*/,
                                                            const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                            void* user) {
  auto* self = static_cast<VulkanTestDevice*>(user);
  if (severity & (VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT)) {
    self->reported_.fetch_add(1);
    std::lock_guard<std::mutex> lock(self->mutex_);
    self->messages_.emplace_back(data != nullptr && data->pMessage != nullptr ? data->pMessage : "(no message)");
  }
  return VK_FALSE;
}

std::string VulkanTestDevice::reports() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::string all;
  for (const std::string& m : messages_) all += m + "\n";
  return all;
}

void VulkanTestDevice::clear_reports() {
  std::lock_guard<std::mutex> lock(mutex_);
  messages_.clear();
  reported_.store(0);
}

std::string VulkanTestDevice::create(bool validation, bool* validation_missing) {
  const bool layer = validation && vk_support::has_instance_layer(kValidationLayer);
  if (validation_missing != nullptr) *validation_missing = validation && !layer;
  const bool debug_utils = has_extension(nullptr, VK_EXT_DEBUG_UTILS_EXTENSION_NAME) ||
                           (layer && has_extension(kValidationLayer, VK_EXT_DEBUG_UTILS_EXTENSION_NAME));
  const bool features = layer && has_extension(kValidationLayer, VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME);

  std::vector<const char*> extensions;
  if (layer && debug_utils) extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  if (features) extensions.push_back(VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME);

  VkApplicationInfo app{};
  app.sType = VK_STRUCTURE_TYPE_APPLICATION_INFO;
  app.pApplicationName = "shellik gpu tests";
  app.apiVersion = VK_API_VERSION_1_0;

  VkDebugUtilsMessengerCreateInfoEXT messenger{};
  messenger.sType = VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT;
  messenger.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  messenger.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                          VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  messenger.pfnUserCallback = &VulkanTestDevice::on_message;
  messenger.pUserData = this;

  const VkValidationFeatureEnableEXT enables[] = {VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT};
  VkValidationFeaturesEXT validation_features{};
  validation_features.sType = VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT;
  validation_features.enabledValidationFeatureCount = 1;
  validation_features.pEnabledValidationFeatures = enables;

  VkInstanceCreateInfo ci{};
  ci.sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO;
  ci.pApplicationInfo = &app;
  ci.enabledLayerCount = layer ? 1u : 0u;
  ci.ppEnabledLayerNames = &kValidationLayer;
  ci.enabledExtensionCount = static_cast<std::uint32_t>(extensions.size());
  ci.ppEnabledExtensionNames = extensions.data();
  const void* chain = nullptr;
  if (layer && debug_utils) {
    messenger.pNext = chain;
    chain = &messenger;
  }
  if (features) {
    validation_features.pNext = chain;
    chain = &validation_features;
  }
  ci.pNext = chain;

  if (VkResult r = vkCreateInstance(&ci, nullptr, &instance_); r != VK_SUCCESS) {
    instance_ = VK_NULL_HANDLE;
    if (r == VK_ERROR_INCOMPATIBLE_DRIVER) return "no Vulkan driver found (vkCreateInstance: VK_ERROR_INCOMPATIBLE_DRIVER)";
    return failure("vkCreateInstance", r);
  }
  if (layer && debug_utils) {
    auto create_messenger = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
    messenger.pNext = nullptr;
    if (create_messenger == nullptr || create_messenger(instance_, &messenger, nullptr, &messenger_) != VK_SUCCESS)
      return "vkCreateDebugUtilsMessengerEXT failed";
  }

  if (std::string e = vk_support::find_queue_family(
          instance_,
          [](VkPhysicalDevice, std::uint32_t, const VkQueueFamilyProperties& props) {
            return (props.queueFlags & VK_QUEUE_COMPUTE_BIT) != 0;
          },
          &physical_, &family_);
      !e.empty())
    return e;
  if (physical_ == VK_NULL_HANDLE) return "no Vulkan device with a compute queue";
  VkPhysicalDeviceProperties props{};
  vkGetPhysicalDeviceProperties(physical_, &props);
  device_name_ = props.deviceName;
  vkGetPhysicalDeviceMemoryProperties(physical_, &memory_);

  return vk_support::create_device(physical_, family_, {}, VK_COMMAND_POOL_CREATE_TRANSIENT_BIT, &device_, &queue_,
                                   &pool_);
}

VulkanTestDevice::~VulkanTestDevice() {
  vk_support::destroy_device_and_instance(instance_, messenger_, device_, pool_);
}

std::string VulkanTestDevice::submit_and_wait(const std::function<void(VkCommandBuffer)>& fill) {
  return vk_support::submit_and_wait(device_, queue_, pool_, fill);
}

std::string VulkanTestDevice::read_buffer(VkBuffer buffer, std::size_t bytes, void* out) {
  VkBuffer host = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  std::string error = vk_support::create_buffer(device_, memory_, bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                                VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT,
                                                &host, &memory);
  if (error.empty())
    error = submit_and_wait([&](VkCommandBuffer cmd) {
      VkMemoryBarrier before{};
      before.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER;
      before.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
      before.dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
      vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 1, &before, 0,
                           nullptr, 0, nullptr);
      VkBufferCopy copy{};
      copy.size = bytes;
      vkCmdCopyBuffer(cmd, buffer, host, 1, &copy);
      vk_support::record_transfer_to_host_barrier(cmd);
    });
  if (error.empty()) {
    void* mapped = nullptr;
    if (VkResult r = vkMapMemory(device_, memory, 0, VK_WHOLE_SIZE, 0, &mapped); r != VK_SUCCESS) {
      error = failure("vkMapMemory", r);
    } else {
      std::memcpy(out, mapped, bytes);
      vkUnmapMemory(device_, memory);
    }
  }
  if (host != VK_NULL_HANDLE) vkDestroyBuffer(device_, host, nullptr);
  if (memory != VK_NULL_HANDLE) vkFreeMemory(device_, memory, nullptr);
  return error;
}

}  // namespace shellik::testing

#include "vk_test_device.h"

#include <cstdio>
#include <cstring>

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

bool has_layer(const char* name) {
  std::uint32_t count = 0;
  if (vkEnumerateInstanceLayerProperties(&count, nullptr) != VK_SUCCESS) return false;
  std::vector<VkLayerProperties> props(count);
  if (vkEnumerateInstanceLayerProperties(&count, props.data()) != VK_SUCCESS) return false;
  for (const VkLayerProperties& p : props)
    if (std::strcmp(p.layerName, name) == 0) return true;
  return false;
}

std::string failed(const char* call, VkResult r) {
  char text[128];
  std::snprintf(text, sizeof(text), "%s failed (VkResult %d)", call, static_cast<int>(r));
  return text;
}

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
  const bool layer = validation && has_layer(kValidationLayer);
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
    return failed("vkCreateInstance", r);
  }
  if (layer && debug_utils) {
    auto create_messenger = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
    messenger.pNext = nullptr;
    if (create_messenger == nullptr || create_messenger(instance_, &messenger, nullptr, &messenger_) != VK_SUCCESS)
      return "vkCreateDebugUtilsMessengerEXT failed";
  }

  std::uint32_t count = 0;
  vkEnumeratePhysicalDevices(instance_, &count, nullptr);
  if (count == 0) return "no Vulkan physical device";
  std::vector<VkPhysicalDevice> devices(count);
  vkEnumeratePhysicalDevices(instance_, &count, devices.data());
  for (VkPhysicalDevice d : devices) {
    std::uint32_t families = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(d, &families, nullptr);
    std::vector<VkQueueFamilyProperties> props(families);
    vkGetPhysicalDeviceQueueFamilyProperties(d, &families, props.data());
    for (std::uint32_t f = 0; f < families && physical_ == VK_NULL_HANDLE; ++f)
      if (props[f].queueFlags & VK_QUEUE_COMPUTE_BIT) {
        physical_ = d;
        family_ = f;
      }
    if (physical_ != VK_NULL_HANDLE) break;
  }
  if (physical_ == VK_NULL_HANDLE) return "no Vulkan device with a compute queue";
  VkPhysicalDeviceProperties props{};
  vkGetPhysicalDeviceProperties(physical_, &props);
  device_name_ = props.deviceName;
  vkGetPhysicalDeviceMemoryProperties(physical_, &memory_);

  const float priority = 1.0f;
  VkDeviceQueueCreateInfo qi{};
  qi.sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO;
  qi.queueFamilyIndex = family_;
  qi.queueCount = 1;
  qi.pQueuePriorities = &priority;
  VkDeviceCreateInfo di{};
  di.sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO;
  di.queueCreateInfoCount = 1;
  di.pQueueCreateInfos = &qi;
  if (VkResult r = vkCreateDevice(physical_, &di, nullptr, &device_); r != VK_SUCCESS) {
    device_ = VK_NULL_HANDLE;
    return failed("vkCreateDevice", r);
  }
  vkGetDeviceQueue(device_, family_, 0, &queue_);
  VkCommandPoolCreateInfo pi{};
  pi.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO;
  pi.flags = VK_COMMAND_POOL_CREATE_TRANSIENT_BIT;
  pi.queueFamilyIndex = family_;
  if (VkResult r = vkCreateCommandPool(device_, &pi, nullptr, &pool_); r != VK_SUCCESS) {
    pool_ = VK_NULL_HANDLE;
    return failed("vkCreateCommandPool", r);
  }
  return "";
}

VulkanTestDevice::~VulkanTestDevice() {
  if (device_ != VK_NULL_HANDLE) {
    vkDeviceWaitIdle(device_);
    if (pool_ != VK_NULL_HANDLE) vkDestroyCommandPool(device_, pool_, nullptr);
    vkDestroyDevice(device_, nullptr);
  }
  if (messenger_ != VK_NULL_HANDLE) {
    auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
    if (destroy != nullptr) destroy(instance_, messenger_, nullptr);
  }
  if (instance_ != VK_NULL_HANDLE) vkDestroyInstance(instance_, nullptr);
}

std::string VulkanTestDevice::submit_and_wait(const std::function<void(VkCommandBuffer)>& fill) {
  VkCommandBufferAllocateInfo ai{};
  ai.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO;
  ai.commandPool = pool_;
  ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ai.commandBufferCount = 1;
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  if (VkResult r = vkAllocateCommandBuffers(device_, &ai, &cmd); r != VK_SUCCESS)
    return failed("vkAllocateCommandBuffers", r);
  std::string error;
  VkCommandBufferBeginInfo bi{};
  bi.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO;
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  if (VkResult r = vkBeginCommandBuffer(cmd, &bi); r != VK_SUCCESS) error = failed("vkBeginCommandBuffer", r);
  if (error.empty()) {
    fill(cmd);
    if (VkResult r = vkEndCommandBuffer(cmd); r != VK_SUCCESS) error = failed("vkEndCommandBuffer", r);
  }
  VkFence fence = VK_NULL_HANDLE;
  if (error.empty()) {
    VkFenceCreateInfo fi{};
    fi.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO;
    if (VkResult r = vkCreateFence(device_, &fi, nullptr, &fence); r != VK_SUCCESS) error = failed("vkCreateFence", r);
  }
  if (error.empty()) {
    VkSubmitInfo si{};
    si.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO;
    si.commandBufferCount = 1;
    si.pCommandBuffers = &cmd;
    if (VkResult r = vkQueueSubmit(queue_, 1, &si, fence); r != VK_SUCCESS) {
      error = failed("vkQueueSubmit", r);
    } else if (VkResult w = vkWaitForFences(device_, 1, &fence, VK_TRUE, UINT64_MAX); w != VK_SUCCESS) {
      error = failed("vkWaitForFences", w);
    }
  }
  if (fence != VK_NULL_HANDLE) vkDestroyFence(device_, fence, nullptr);
  vkFreeCommandBuffers(device_, pool_, 1, &cmd);
  return error;
}

std::string VulkanTestDevice::read_buffer(VkBuffer buffer, std::size_t bytes, void* out) {
  VkBufferCreateInfo bi{};
  bi.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
  bi.size = bytes;
  bi.usage = VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  bi.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  VkBuffer host = VK_NULL_HANDLE;
  if (VkResult r = vkCreateBuffer(device_, &bi, nullptr, &host); r != VK_SUCCESS) return failed("vkCreateBuffer", r);
  VkMemoryRequirements req{};
  vkGetBufferMemoryRequirements(device_, host, &req);
  const VkMemoryPropertyFlags want = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
  std::uint32_t type = VK_MAX_MEMORY_TYPES;
  for (std::uint32_t t = 0; t < memory_.memoryTypeCount && type == VK_MAX_MEMORY_TYPES; ++t)
    if ((req.memoryTypeBits & (1u << t)) && (memory_.memoryTypes[t].propertyFlags & want) == want) type = t;
  std::string error;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  if (type == VK_MAX_MEMORY_TYPES) error = "no host-visible coherent memory for the read-back";
  if (error.empty()) {
    VkMemoryAllocateInfo ai{};
    ai.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO;
    ai.allocationSize = req.size;
    ai.memoryTypeIndex = type;
    if (VkResult r = vkAllocateMemory(device_, &ai, nullptr, &memory); r != VK_SUCCESS) {
      memory = VK_NULL_HANDLE;
      error = failed("vkAllocateMemory", r);
    } else if (VkResult b = vkBindBufferMemory(device_, host, memory, 0); b != VK_SUCCESS) {
      error = failed("vkBindBufferMemory", b);
    }
  }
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
      VkMemoryBarrier after{};
      after.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER;
      after.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
      after.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
      vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &after, 0, nullptr, 0,
                           nullptr);
    });
  if (error.empty()) {
    void* mapped = nullptr;
    if (VkResult r = vkMapMemory(device_, memory, 0, VK_WHOLE_SIZE, 0, &mapped); r != VK_SUCCESS) {
      error = failed("vkMapMemory", r);
    } else {
      std::memcpy(out, mapped, bytes);
      vkUnmapMemory(device_, memory);
    }
  }
  vkDestroyBuffer(device_, host, nullptr);
  if (memory != VK_NULL_HANDLE) vkFreeMemory(device_, memory, nullptr);
  return error;
}

}  // namespace shellik::testing

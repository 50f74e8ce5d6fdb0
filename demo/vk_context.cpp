#include "vk_context.h"

#include <cstdio>

#include "vk_support.h"

namespace shellik::demo {
namespace {

VKAPI_ATTR VkBool32 VKAPI_CALL on_validation(VkDebugUtilsMessageSeverityFlagBitsEXT /*severity*/,
                                             VkDebugUtilsMessageTypeFlagsEXT /*types*/,
                                             const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  ++*static_cast<int*>(user);
  std::fprintf(stderr, "shellik-demo: validation: %s\n", data != nullptr && data->pMessage ? data->pMessage : "?");
  return VK_FALSE;
}

// The shared helpers (vk_support.h) say what failed; the demo throws it.
void throw_if_failed(const std::string& error) {
  if (!error.empty()) throw VulkanError(error);
}

}  // namespace

void vk_check(VkResult result, const char* call) {
  if (result != VK_SUCCESS) throw VulkanError(vk_support::failure(call, result));
}

VulkanContext::~VulkanContext() {
  vk_support::destroy_device_and_instance(instance_, messenger_, device_, pool_);
  if (validation_messages_ > 0)
    std::fprintf(stderr, "shellik-demo: the validation layer reported %d messages\n", validation_messages_);
}

void VulkanContext::create_instance(const std::vector<const char*>& extensions, bool validation) {
  const char* layer = "VK_LAYER_KHRONOS_validation";
  const bool have_layer = validation && vk_support::has_instance_layer(layer);
  VkApplicationInfo app{};
  app.sType = VK_STRUCTURE_TYPE_APPLICATION_INFO;
  app.pApplicationName = "shellik-demo";
  app.apiVersion = VK_API_VERSION_1_0;
  std::vector<const char*> all = extensions;
  if (have_layer) all.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  VkInstanceCreateInfo ci{};
  ci.sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO;
  ci.pApplicationInfo = &app;
  ci.enabledExtensionCount = static_cast<std::uint32_t>(all.size());
  ci.ppEnabledExtensionNames = all.data();
  ci.enabledLayerCount = have_layer ? 1u : 0u;
  ci.ppEnabledLayerNames = &layer;
  const VkResult r = vkCreateInstance(&ci, nullptr, &instance_);
  if (r == VK_ERROR_INCOMPATIBLE_DRIVER)
    throw VulkanError("no Vulkan driver found (for lavapipe set VK_DRIVER_FILES=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json)");
  vk_check(r, "vkCreateInstance");
  if (validation && !have_layer) std::fprintf(stderr, "shellik-demo: --validation: VK_LAYER_KHRONOS_validation is not installed\n");
  if (have_layer) {
    VkDebugUtilsMessengerCreateInfoEXT mi{};
    mi.sType = VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT;
    mi.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
    mi.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                     VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
    mi.pfnUserCallback = &on_validation;
    mi.pUserData = &validation_messages_;
    auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
    if (create != nullptr) vk_check(create(instance_, &mi, nullptr, &messenger_), "vkCreateDebugUtilsMessengerEXT");
  }
}

void VulkanContext::create_device(VkSurfaceKHR surface) {
  std::uint32_t timestamp_bits = 0;
  throw_if_failed(vk_support::find_queue_family(
      instance_,
      [&](VkPhysicalDevice d, std::uint32_t f, const VkQueueFamilyProperties& props) {
        const VkQueueFlags need = VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT;
        if ((props.queueFlags & need) != need) return false;
        if (surface != VK_NULL_HANDLE) {
          VkBool32 present = VK_FALSE;
          vkGetPhysicalDeviceSurfaceSupportKHR(d, f, surface, &present);
          if (!present) return false;
        }
        timestamp_bits = props.timestampValidBits;
        return true;
      },
      &physical_, &family_));
  if (physical_ == VK_NULL_HANDLE)
    throw VulkanError(surface != VK_NULL_HANDLE ? "no Vulkan device with a graphics+compute queue that presents to the window"
                                                : "no Vulkan device with a graphics+compute queue");
  vkGetPhysicalDeviceProperties(physical_, &properties_);
  if (timestamp_bits > 0 && properties_.limits.timestampComputeAndGraphics)
    timestamp_ns_ = properties_.limits.timestampPeriod;
  vkGetPhysicalDeviceMemoryProperties(physical_, &memory_);

  const char* const swapchain[] = {VK_KHR_SWAPCHAIN_EXTENSION_NAME};
  throw_if_failed(vk_support::create_device(physical_, family_,
                                            std::span<const char* const>(swapchain, surface != VK_NULL_HANDLE ? 1 : 0),
                                            VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT, &device_, &queue_, &pool_));
}

VkCommandBuffer VulkanContext::allocate_command_buffer() const {
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  throw_if_failed(vk_support::allocate_command_buffer(device_, pool_, &cmd));
  return cmd;
}

std::uint32_t VulkanContext::memory_type(std::uint32_t bits, VkMemoryPropertyFlags flags) const {
  const std::uint32_t type = vk_support::find_memory_type(memory_, bits, flags);
  if (type == VK_MAX_MEMORY_TYPES) throw VulkanError("no suitable Vulkan memory type");
  return type;
}

Buffer VulkanContext::create_buffer(VkDeviceSize size, VkBufferUsageFlags usage, bool host_visible) const {
  Buffer b;
  b.size = size;
  throw_if_failed(vk_support::create_buffer(
      device_, memory_, size, usage,
      host_visible ? VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT
                   : VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT,
      &b.buffer, &b.memory));
  if (host_visible) vk_check(vkMapMemory(device_, b.memory, 0, VK_WHOLE_SIZE, 0, &b.mapped), "vkMapMemory");
  return b;
}

void VulkanContext::destroy(Buffer& b) const {
  if (b.buffer != VK_NULL_HANDLE) vkDestroyBuffer(device_, b.buffer, nullptr);
  if (b.memory != VK_NULL_HANDLE) vkFreeMemory(device_, b.memory, nullptr);
  b = Buffer{};
}

Image VulkanContext::create_image(std::uint32_t width, std::uint32_t height, VkFormat format, VkImageUsageFlags usage,
                                  VkImageAspectFlags aspect) const {
  Image im;
  VkImageCreateInfo ii{};
  ii.sType = VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO;
  ii.imageType = VK_IMAGE_TYPE_2D;
  ii.format = format;
  ii.extent = {width, height, 1};
  ii.mipLevels = 1;
  ii.arrayLayers = 1;
  ii.samples = VK_SAMPLE_COUNT_1_BIT;
  ii.tiling = VK_IMAGE_TILING_OPTIMAL;
  ii.usage = usage;
  ii.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  ii.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  vk_check(vkCreateImage(device_, &ii, nullptr, &im.image), "vkCreateImage");
  VkMemoryRequirements req;
  vkGetImageMemoryRequirements(device_, im.image, &req);
  VkMemoryAllocateInfo ai{};
  ai.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO;
  ai.allocationSize = req.size;
  ai.memoryTypeIndex = memory_type(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
  vk_check(vkAllocateMemory(device_, &ai, nullptr, &im.memory), "vkAllocateMemory");
  vk_check(vkBindImageMemory(device_, im.image, im.memory, 0), "vkBindImageMemory");
  VkImageViewCreateInfo vi{};
  vi.sType = VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO;
  vi.image = im.image;
  vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
  vi.format = format;
  vi.subresourceRange = {aspect, 0, 1, 0, 1};
  vk_check(vkCreateImageView(device_, &vi, nullptr, &im.view), "vkCreateImageView");
  return im;
}

void VulkanContext::destroy(Image& im) const {
  if (im.view != VK_NULL_HANDLE) vkDestroyImageView(device_, im.view, nullptr);
  if (im.image != VK_NULL_HANDLE) vkDestroyImage(device_, im.image, nullptr);
  if (im.memory != VK_NULL_HANDLE) vkFreeMemory(device_, im.memory, nullptr);
  im = Image{};
}

VkFormat VulkanContext::depth_format() const {
  for (VkFormat f : {VK_FORMAT_D32_SFLOAT, VK_FORMAT_X8_D24_UNORM_PACK32, VK_FORMAT_D24_UNORM_S8_UINT, VK_FORMAT_D16_UNORM}) {
    VkFormatProperties props;
    vkGetPhysicalDeviceFormatProperties(physical_, f, &props);
    if (props.optimalTilingFeatures & VK_FORMAT_FEATURE_DEPTH_STENCIL_ATTACHMENT_BIT) return f;
  }
  throw VulkanError("no depth format");
}

void VulkanContext::submit_and_wait(const std::function<void(VkCommandBuffer)>& fill) const {
  throw_if_failed(vk_support::submit_and_wait(device_, queue_, pool_, fill));
}

}  // namespace shellik::demo

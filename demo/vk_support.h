// Vulkan helpers shared by the demo's device (vk_context.h) and the headless
// device of the GPU tests and benchmark (tests/gpu/vk_test_device.h). The two
// devices stay separate: they pick different queues (graphics + compute that
// may present, against any compute queue), report differently (exceptions
// against strings), and the tests count validation messages with
// synchronisation validation on. What they did the same way lives here.
// Errors come back as text ("" for success); nothing here throws. The
// runtime's shellik::gpu does not use this (it has its own sub-allocator).
#pragma once

#include <vulkan/vulkan.h>

#include <cstdint>
#include <functional>
#include <span>
#include <string>

namespace shellik::vk_support {

// "CALL failed (VkResult N)".
std::string failure(const char* call, VkResult result);

// Whether the instance layer `name` is installed.
bool has_instance_layer(const char* name);

// The first memory type among `bits` that has all of `flags`, or
// VK_MAX_MEMORY_TYPES when there is none.
std::uint32_t find_memory_type(const VkPhysicalDeviceMemoryProperties& memory, std::uint32_t bits,
                               VkMemoryPropertyFlags flags);

// The first physical device and queue family, in the driver's order, that
// `accept` takes. Returns "no Vulkan physical device" when there is no
// device at all; "" otherwise, with *device left VK_NULL_HANDLE when no
// family was accepted.
using QueueFamilyFilter = std::function<bool(VkPhysicalDevice, std::uint32_t, const VkQueueFamilyProperties&)>;
std::string find_queue_family(VkInstance instance, const QueueFamilyFilter& accept, VkPhysicalDevice* device,
                              std::uint32_t* family);

// A logical device with one queue of `family` and `extensions` enabled, that
// queue, and a command pool on it with `pool_flags`. What was created before
// a failure is left in the outputs for destroy_device_and_instance.
std::string create_device(VkPhysicalDevice physical, std::uint32_t family, std::span<const char* const> extensions,
                          VkCommandPoolCreateFlags pool_flags, VkDevice* device, VkQueue* queue, VkCommandPool* pool);

// Waits for the device, then destroys the pool, the device, the debug
// messenger and the instance (any of them may be VK_NULL_HANDLE).
void destroy_device_and_instance(VkInstance instance, VkDebugUtilsMessengerEXT messenger, VkDevice device,
                                 VkCommandPool pool);

// A buffer bound to an allocation of its own, of the first memory type with
// all of `flags`. On failure nothing is left and both outputs are null.
std::string create_buffer(VkDevice device, const VkPhysicalDeviceMemoryProperties& memory, VkDeviceSize size,
                          VkBufferUsageFlags usage, VkMemoryPropertyFlags flags, VkBuffer* buffer,
                          VkDeviceMemory* allocation);

// One primary command buffer from `pool`.
std::string allocate_command_buffer(VkDevice device, VkCommandPool pool, VkCommandBuffer* cmd);

// Records with `fill` into a fresh primary command buffer from `pool`,
// submits it to `queue` with a fence and waits for that fence.
std::string submit_and_wait(VkDevice device, VkQueue queue, VkCommandPool pool,
                            const std::function<void(VkCommandBuffer)>& fill);

// Makes transfer writes (a copy into a host-visible buffer) visible to host
// reads of the mapped memory once the submission has completed.
void record_transfer_to_host_barrier(VkCommandBuffer cmd);

}  // namespace shellik::vk_support

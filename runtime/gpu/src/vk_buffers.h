// Internal helpers of the GPU pass: Vulkan results as Status, and a block of
// buffers sub-allocated from one VkDeviceMemory.
#pragma once

#include <vulkan/vulkan.h>

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "shellik/status.h"

namespace shellik::gpu::detail {

const char* vk_result_name(VkResult result);

// kGpuFailure naming the call and its result.
Status vk_failure(const char* call, VkResult result);

// What a BufferBlock is made of: one VkBuffer per request.
struct BufferRequest {
  VkDeviceSize bytes = 0;  // rounded up to at least 16 (Vulkan forbids empty buffers)
  VkBufferUsageFlags usage = 0;
};

struct DeviceContext {
  VkDevice device = VK_NULL_HANDLE;
  const VkAllocationCallbacks* allocator = nullptr;
  const VkPhysicalDeviceMemoryProperties* memory = nullptr;
  VkDeviceSize non_coherent_atom = 1;
  std::uint32_t queue_family_index = 0;
};

// Buffers bound to consecutive ranges of one allocation (each range aligned to
// the buffer's requirement and, for mapped blocks, to nonCoherentAtomSize).
// Owns everything it holds; destroys it all in its destructor.
class BufferBlock {
 public:
  BufferBlock() = default;
  ~BufferBlock();
  BufferBlock(const BufferBlock&) = delete;
  BufferBlock& operator=(const BufferBlock&) = delete;

  // Creates the buffers and one allocation of a memory type that has all of
  // `required` (trying types with all of `preferred` too first, then the
  // others, in the driver's order; a type whose allocation fails is skipped).
  // `map`: keep the memory mapped (requires HOST_VISIBLE).
  Status create(const DeviceContext& context, std::span<const BufferRequest> requests,
                VkMemoryPropertyFlags required, VkMemoryPropertyFlags preferred, bool map);

  VkBuffer buffer(std::size_t i) const { return buffers_[i]; }
  VkDeviceSize buffer_bytes(std::size_t i) const { return sizes_[i]; }
  std::size_t buffer_count() const { return buffers_.size(); }
  // Mapped pointer to buffer i's first byte (mapped blocks only).
  void* mapped(std::size_t i) const { return static_cast<std::byte*>(mapped_) + offsets_[i]; }
  // Makes host writes to the first `bytes` of buffer i available to the
  // device where the memory is not host-coherent (a no-op where it is).
  Status flush(std::size_t i, VkDeviceSize bytes) const;
  VkMemoryPropertyFlags memory_flags() const { return flags_; }
  VkDeviceSize allocation_bytes() const { return allocation_bytes_; }

 private:
  void destroy();

  DeviceContext context_;
  VkDeviceMemory memory_ = VK_NULL_HANDLE;
  VkDeviceSize allocation_bytes_ = 0;
  VkMemoryPropertyFlags flags_ = 0;
  void* mapped_ = nullptr;
  std::vector<VkBuffer> buffers_;
  std::vector<VkDeviceSize> offsets_, sizes_;
};

}  // namespace shellik::gpu::detail

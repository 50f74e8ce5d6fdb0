#include "vk_buffers.h"

#include <algorithm>

namespace shellik::gpu::detail {
namespace {

VkDeviceSize round_up(VkDeviceSize value, VkDeviceSize alignment) {
  return alignment <= 1 ? value : (value + alignment - 1) / alignment * alignment;
}

}  // namespace

const char* vk_result_name(VkResult result) {
  switch (result) {
    case VK_SUCCESS: return "VK_SUCCESS";
    case VK_NOT_READY: return "VK_NOT_READY";
    case VK_TIMEOUT: return "VK_TIMEOUT";
    case VK_INCOMPLETE: return "VK_INCOMPLETE";
    case VK_ERROR_OUT_OF_HOST_MEMORY: return "VK_ERROR_OUT_OF_HOST_MEMORY";
    case VK_ERROR_OUT_OF_DEVICE_MEMORY: return "VK_ERROR_OUT_OF_DEVICE_MEMORY";
    case VK_ERROR_INITIALIZATION_FAILED: return "VK_ERROR_INITIALIZATION_FAILED";
    case VK_ERROR_DEVICE_LOST: return "VK_ERROR_DEVICE_LOST";
    case VK_ERROR_MEMORY_MAP_FAILED: return "VK_ERROR_MEMORY_MAP_FAILED";
    case VK_ERROR_FEATURE_NOT_PRESENT: return "VK_ERROR_FEATURE_NOT_PRESENT";
    case VK_ERROR_TOO_MANY_OBJECTS: return "VK_ERROR_TOO_MANY_OBJECTS";
    case VK_ERROR_FRAGMENTED_POOL: return "VK_ERROR_FRAGMENTED_POOL";
    case VK_ERROR_OUT_OF_POOL_MEMORY: return "VK_ERROR_OUT_OF_POOL_MEMORY";
    case VK_ERROR_INVALID_SHADER_NV: return "VK_ERROR_INVALID_SHADER_NV";
    default: return "VkResult";
  }
}

Status vk_failure(const char* call, VkResult result) {
  return Status::error(ErrorCode::kGpuFailure, "%s failed: %s (%d)", call, vk_result_name(result),
                       static_cast<int>(result));
}

BufferBlock::~BufferBlock() { destroy(); }

void BufferBlock::destroy() {
  for (VkBuffer b : buffers_) vkDestroyBuffer(context_.device, b, context_.allocator);
  buffers_.clear();
  offsets_.clear();
  sizes_.clear();
  if (memory_ != VK_NULL_HANDLE) {
    if (mapped_ != nullptr) vkUnmapMemory(context_.device, memory_);
    vkFreeMemory(context_.device, memory_, context_.allocator);
  }
  memory_ = VK_NULL_HANDLE;
  mapped_ = nullptr;
  allocation_bytes_ = 0;
  flags_ = 0;
}

Status BufferBlock::create(const DeviceContext& context, std::span<const BufferRequest> requests,
                           VkMemoryPropertyFlags required, VkMemoryPropertyFlags preferred, bool map) {
  destroy();
  context_ = context;
  if (map) required |= VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT;

  buffers_.reserve(requests.size());
  std::uint32_t type_bits = ~0u;
  VkDeviceSize total = 0;
  for (const BufferRequest& r : requests) {
    VkBufferCreateInfo info{};
    info.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
    info.size = round_up(std::max<VkDeviceSize>(r.bytes, 16), 4);
    info.usage = r.usage;
    info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    VkBuffer buffer = VK_NULL_HANDLE;
    if (VkResult res = vkCreateBuffer(context.device, &info, context.allocator, &buffer); res != VK_SUCCESS) {
      destroy();
      return vk_failure("vkCreateBuffer", res);
    }
    buffers_.push_back(buffer);
    VkMemoryRequirements req{};
    vkGetBufferMemoryRequirements(context.device, buffer, &req);
    const VkDeviceSize alignment = std::max(req.alignment, map ? context.non_coherent_atom : VkDeviceSize{1});
    total = round_up(total, alignment);
    offsets_.push_back(total);
    sizes_.push_back(info.size);
    total += req.size;
    type_bits &= req.memoryTypeBits;
  }
  total = round_up(total, map ? context.non_coherent_atom : VkDeviceSize{1});

  // Candidate memory types: with every preferred flag first, then the rest.
  const VkPhysicalDeviceMemoryProperties& mem = *context.memory;
  std::uint32_t order[VK_MAX_MEMORY_TYPES];
  std::uint32_t count = 0;
  for (int pass = 0; pass < 2; ++pass)
    for (std::uint32_t t = 0; t < mem.memoryTypeCount; ++t) {
      const VkMemoryPropertyFlags f = mem.memoryTypes[t].propertyFlags;
      if (!(type_bits & (1u << t)) || (f & required) != required) continue;
      if (((f & preferred) == preferred) == (pass == 0)) order[count++] = t;
    }
  if (count == 0) {
    destroy();
    return Status::error(ErrorCode::kGpuFailure,
                         "no memory type with property flags 0x%x fits the upsampler's buffers",
                         static_cast<unsigned>(required));
  }

  VkResult last = VK_ERROR_OUT_OF_DEVICE_MEMORY;
  for (std::uint32_t c = 0; c < count && memory_ == VK_NULL_HANDLE; ++c) {
    const std::uint32_t t = order[c];
    if (mem.memoryHeaps[mem.memoryTypes[t].heapIndex].size < total) continue;
    VkMemoryAllocateInfo info{};
    info.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO;
    info.allocationSize = total;
    info.memoryTypeIndex = t;
    last = vkAllocateMemory(context.device, &info, context.allocator, &memory_);
    if (last == VK_SUCCESS) {
      flags_ = mem.memoryTypes[t].propertyFlags;
    } else {
      memory_ = VK_NULL_HANDLE;
    }
  }
  if (memory_ == VK_NULL_HANDLE) {
    destroy();
    return vk_failure("vkAllocateMemory", last);
  }
  allocation_bytes_ = total;
  for (std::size_t i = 0; i < buffers_.size(); ++i)
    if (VkResult res = vkBindBufferMemory(context.device, buffers_[i], memory_, offsets_[i]); res != VK_SUCCESS) {
      destroy();
      return vk_failure("vkBindBufferMemory", res);
    }
  if (map) {
    if (VkResult res = vkMapMemory(context.device, memory_, 0, VK_WHOLE_SIZE, 0, &mapped_); res != VK_SUCCESS) {
      mapped_ = nullptr;
      destroy();
      return vk_failure("vkMapMemory", res);
    }
  }
  return Status::ok_status();
}

Status BufferBlock::flush(std::size_t i, VkDeviceSize bytes) const {
  if (bytes == 0 || (flags_ & VK_MEMORY_PROPERTY_HOST_COHERENT_BIT)) return Status::ok_status();
  VkMappedMemoryRange range{};
  range.sType = VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE;
  range.memory = memory_;
  range.offset = offsets_[i];  // aligned to nonCoherentAtomSize at creation
  range.size = round_up(bytes, context_.non_coherent_atom);
  if (range.offset + range.size > allocation_bytes_) range.size = VK_WHOLE_SIZE;
  if (VkResult res = vkFlushMappedMemoryRanges(context_.device, 1, &range); res != VK_SUCCESS)
    return vk_failure("vkFlushMappedMemoryRanges", res);
  return Status::ok_status();
}

}  // namespace shellik::gpu::detail

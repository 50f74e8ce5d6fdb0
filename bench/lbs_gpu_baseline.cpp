#include "lbs_gpu_baseline.h"

#include <cstring>

#include "lbs_baseline.h"
#include "shellik/gpu/spirv/bench_lbs_skin.spv.h"
#include "vk_support.h"

namespace shellik::bench {
namespace {

// shaders/bench_lbs_skin.comp's SkinnedVertex (std430).
struct SkinnedVertex {
  float rest[4];
  std::uint32_t bone[8];
  float weight[8];
};
static_assert(sizeof(SkinnedVertex) == 80);

constexpr std::uint32_t kWorkgroupSize = 64;
constexpr std::uint32_t kBindings = 3;

}  // namespace

std::string LbsGpuBaseline::make_buffer(VkDeviceSize bytes, VkBufferUsageFlags usage, VkMemoryPropertyFlags flags,
                                        Buffer* out) {
  return vk_support::create_buffer(device_->device(), memory_, bytes, usage, flags, &out->buffer, &out->memory);
}

void LbsGpuBaseline::destroy(Buffer* b) {
  if (b->buffer != VK_NULL_HANDLE) vkDestroyBuffer(device_->device(), b->buffer, nullptr);
  if (b->memory != VK_NULL_HANDLE) vkFreeMemory(device_->device(), b->memory, nullptr);
  *b = Buffer{};
}

LbsGpuBaseline::~LbsGpuBaseline() {
  if (device_ == nullptr || device_->device() == VK_NULL_HANDLE) return;
  const VkDevice d = device_->device();
  vkDeviceWaitIdle(d);
  if (fence_ != VK_NULL_HANDLE) vkDestroyFence(d, fence_, nullptr);
  if (command_pool_ != VK_NULL_HANDLE) vkDestroyCommandPool(d, command_pool_, nullptr);
  if (pool_ != VK_NULL_HANDLE) vkDestroyDescriptorPool(d, pool_, nullptr);
  if (pipeline_ != VK_NULL_HANDLE) vkDestroyPipeline(d, pipeline_, nullptr);
  if (pipeline_layout_ != VK_NULL_HANDLE) vkDestroyPipelineLayout(d, pipeline_layout_, nullptr);
  if (set_layout_ != VK_NULL_HANDLE) vkDestroyDescriptorSetLayout(d, set_layout_, nullptr);
  if (mapped_bones_ != nullptr) vkUnmapMemory(d, bones_.memory);
  destroy(&vertices_);
  destroy(&bones_);
  for (Buffer& b : positions_) destroy(&b);
}

std::string LbsGpuBaseline::create(testing::VulkanTestDevice* device, const UpsampleData& data,
                                   std::uint32_t characters) {
  device_ = device;
  data_ = &data;
  const VkDevice d = device->device();
  vkGetPhysicalDeviceMemoryProperties(device->physical_device(), &memory_);

  // The vertex records, in render order, through a staging buffer.
  const std::uint32_t n = data.render_vertex_count;
  std::vector<SkinnedVertex> records(n);
  for (std::uint32_t r = 0; r < n; ++r) {
    const std::uint32_t v = data.render_to_shell[r];
    const Float4& p = data.shell_rest[v];
    records[r] = {{p.x, p.y, p.z, 1.0f}, {}, {}};
    std::memcpy(records[r].bone, data.influences[v].index, sizeof(records[r].bone));
    std::memcpy(records[r].weight, data.influences[v].weight, sizeof(records[r].weight));
  }
  const VkDeviceSize vertex_bytes = sizeof(SkinnedVertex) * VkDeviceSize{n};
  Buffer staging;
  std::string e = make_buffer(vertex_bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                              VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT, &staging);
  if (e.empty())
    e = make_buffer(vertex_bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                    VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, &vertices_);
  if (e.empty()) {
    void* p = nullptr;
    if (VkResult r = vkMapMemory(d, staging.memory, 0, VK_WHOLE_SIZE, 0, &p); r != VK_SUCCESS)
      e = vk_support::failure("vkMapMemory", r);
    else {
      std::memcpy(p, records.data(), vertex_bytes);
      vkUnmapMemory(d, staging.memory);
      e = device->submit_and_wait([&](VkCommandBuffer cmd) {
        const VkBufferCopy copy{0, 0, vertex_bytes};
        vkCmdCopyBuffer(cmd, staging.buffer, vertices_.buffer, 1, &copy);
        VkMemoryBarrier barrier{};
        barrier.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER;
        barrier.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
        barrier.dstAccessMask = VK_ACCESS_SHADER_READ_BIT;
        vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 1, &barrier,
                             0, nullptr, 0, nullptr);
      });
    }
  }
  destroy(&staging);
  if (!e.empty()) return e;

  // Bone matrices: host visible, written every frame.
  const VkDeviceSize bone_bytes = 48 * VkDeviceSize{data.coarse_vertex_count};
  if (e = make_buffer(bone_bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                      VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT, &bones_);
      !e.empty())
    return e;
  void* mapped = nullptr;
  if (VkResult r = vkMapMemory(d, bones_.memory, 0, VK_WHOLE_SIZE, 0, &mapped); r != VK_SUCCESS)
    return vk_support::failure("vkMapMemory", r);
  mapped_bones_ = static_cast<float*>(mapped);
  positions_.resize(characters);
  for (Buffer& b : positions_)
    if (e = make_buffer(16 * VkDeviceSize{n}, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                        VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, &b);
        !e.empty())
      return e;

  // Layouts, pipeline, one descriptor set per character.
  VkDescriptorSetLayoutBinding bindings[kBindings]{};
  for (std::uint32_t b = 0; b < kBindings; ++b) {
    bindings[b].binding = b;
    bindings[b].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    bindings[b].descriptorCount = 1;
    bindings[b].stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
  }
  VkDescriptorSetLayoutCreateInfo sli{};
  sli.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO;
  sli.bindingCount = kBindings;
  sli.pBindings = bindings;
  if (VkResult r = vkCreateDescriptorSetLayout(d, &sli, nullptr, &set_layout_); r != VK_SUCCESS)
    return vk_support::failure("vkCreateDescriptorSetLayout", r);
  VkPushConstantRange push{VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(std::uint32_t)};
  VkPipelineLayoutCreateInfo pli{};
  pli.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO;
  pli.setLayoutCount = 1;
  pli.pSetLayouts = &set_layout_;
  pli.pushConstantRangeCount = 1;
  pli.pPushConstantRanges = &push;
  if (VkResult r = vkCreatePipelineLayout(d, &pli, nullptr, &pipeline_layout_); r != VK_SUCCESS)
    return vk_support::failure("vkCreatePipelineLayout", r);
  VkShaderModuleCreateInfo mi{};
  mi.sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO;
  mi.codeSize = sizeof(gpu::spirv::kBenchLbsSkin);
  mi.pCode = gpu::spirv::kBenchLbsSkin;
  VkShaderModule module = VK_NULL_HANDLE;
  if (VkResult r = vkCreateShaderModule(d, &mi, nullptr, &module); r != VK_SUCCESS)
    return vk_support::failure("vkCreateShaderModule", r);
  VkComputePipelineCreateInfo pi{};
  pi.sType = VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO;
  pi.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
  pi.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  pi.stage.module = module;
  pi.stage.pName = "main";
  pi.layout = pipeline_layout_;
  const VkResult pr = vkCreateComputePipelines(d, VK_NULL_HANDLE, 1, &pi, nullptr, &pipeline_);
  vkDestroyShaderModule(d, module, nullptr);
  if (pr != VK_SUCCESS) return vk_support::failure("vkCreateComputePipelines", pr);

  const VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, kBindings * characters};
  VkDescriptorPoolCreateInfo dpi{};
  dpi.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO;
  dpi.maxSets = characters;
  dpi.poolSizeCount = 1;
  dpi.pPoolSizes = &size;
  if (VkResult r = vkCreateDescriptorPool(d, &dpi, nullptr, &pool_); r != VK_SUCCESS)
    return vk_support::failure("vkCreateDescriptorPool", r);
  const std::vector<VkDescriptorSetLayout> layouts(characters, set_layout_);
  sets_.resize(characters);
  VkDescriptorSetAllocateInfo ai{};
  ai.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO;
  ai.descriptorPool = pool_;
  ai.descriptorSetCount = characters;
  ai.pSetLayouts = layouts.data();
  if (VkResult r = vkAllocateDescriptorSets(d, &ai, sets_.data()); r != VK_SUCCESS)
    return vk_support::failure("vkAllocateDescriptorSets", r);
  for (std::uint32_t c = 0; c < characters; ++c) {
    const VkDescriptorBufferInfo infos[kBindings] = {{vertices_.buffer, 0, VK_WHOLE_SIZE},
                                                     {bones_.buffer, 0, VK_WHOLE_SIZE},
                                                     {positions_[c].buffer, 0, VK_WHOLE_SIZE}};
    VkWriteDescriptorSet writes[kBindings]{};
    for (std::uint32_t b = 0; b < kBindings; ++b) {
      writes[b].sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
      writes[b].dstSet = sets_[c];
      writes[b].dstBinding = b;
      writes[b].descriptorCount = 1;
      writes[b].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
      writes[b].pBufferInfo = &infos[b];
    }
    vkUpdateDescriptorSets(d, kBindings, writes, 0, nullptr);
  }

  VkCommandPoolCreateInfo cpi{};
  cpi.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO;
  cpi.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  cpi.queueFamilyIndex = device->queue_family();
  if (VkResult r = vkCreateCommandPool(d, &cpi, nullptr, &command_pool_); r != VK_SUCCESS)
    return vk_support::failure("vkCreateCommandPool", r);
  if (e = vk_support::allocate_command_buffer(d, command_pool_, &cmd_); !e.empty()) return e;
  VkFenceCreateInfo fi{};
  fi.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO;
  if (VkResult r = vkCreateFence(d, &fi, nullptr, &fence_); r != VK_SUCCESS)
    return vk_support::failure("vkCreateFence", r);
  return "";
}

std::string LbsGpuBaseline::run(std::span<const CoarseFrame> frames) {
  const VkDevice d = device_->device();
  bone_matrices(*data_, frames, std::span(mapped_bones_, 12 * std::size_t{data_->coarse_vertex_count}));
  vkResetCommandBuffer(cmd_, 0);
  VkCommandBufferBeginInfo bi{};
  bi.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO;
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  vkBeginCommandBuffer(cmd_, &bi);
  vkCmdBindPipeline(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_);
  const std::uint32_t n = data_->render_vertex_count;
  vkCmdPushConstants(cmd_, pipeline_layout_, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(n), &n);
  for (VkDescriptorSet set : sets_) {
    vkCmdBindDescriptorSets(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_layout_, 0, 1, &set, 0, nullptr);
    vkCmdDispatch(cmd_, (n + kWorkgroupSize - 1) / kWorkgroupSize, 1, 1);
  }
  vkEndCommandBuffer(cmd_);
  VkSubmitInfo si{};
  si.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO;
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd_;
  if (VkResult r = vkQueueSubmit(device_->queue(), 1, &si, fence_); r != VK_SUCCESS)
    return vk_support::failure("vkQueueSubmit", r);
  if (VkResult r = vkWaitForFences(d, 1, &fence_, VK_TRUE, UINT64_MAX); r != VK_SUCCESS)
    return vk_support::failure("vkWaitForFences", r);
  vkResetFences(d, 1, &fence_);
  return "";
}

std::string LbsGpuBaseline::read_positions(std::uint32_t c, std::vector<Float4>* out) const {
  out->resize(data_->render_vertex_count);
  return device_->read_buffer(positions_[c].buffer, out->size() * sizeof(Float4), out->data());
}

}  // namespace shellik::bench

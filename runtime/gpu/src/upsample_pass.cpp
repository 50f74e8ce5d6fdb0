#include "shellik/gpu/upsample_pass.h"

#include <cmath>
#include <cstring>
#include <utility>

#include "gpu_layout.h"
#include "shellik/gpu/spirv/upsample_fan_normals.spv.h"
#include "shellik/gpu/spirv/upsample_positions.spv.h"
#include "vk_buffers.h"

namespace shellik::gpu {

// The binding's arrays (gpu_layout.h), in descriptor binding order (set 0 of
// shaders/upsample_layout.glsl).
enum BindingArray : std::uint32_t {
  kRest = 0,
  kInfluenceIndex,
  kInfluenceWeight,
  kDetail,
  kFanOffsets,
  kFanStrips,
  kBindingArrayCount
};
// An instance slot's buffers, in descriptor binding order (set 1). The
// transforms, α (with the per-vertex flag) and the per-coarse-vertex α are in
// the upload block, which update() writes; where that block is not device
// local, the transforms and the per-coarse-vertex α are copied each frame
// into device-local copies in the output block, before the output.
enum SlotArray : std::uint32_t { kTransforms = 0, kAlpha, kOutput, kCoarseAlpha, kSlotArrayCount };
// The upload block's buffers of one slot, in this order.
enum UploadArray : std::uint32_t { kUploadTransforms = 0, kUploadAlpha, kUploadCoarseAlpha, kUploadPerSlot };
// The alpha buffer: the flag (shaders/upsample_layout.glsl's per_vertex_alpha), then α.
constexpr std::size_t kAlphaHeaderBytes = sizeof(std::uint32_t);
// Storage buffers the pipeline layout gives each shader stage.
constexpr std::uint32_t kStorageBuffersPerStage =
    static_cast<std::uint32_t>(kBindingArrayCount) + static_cast<std::uint32_t>(kSlotArrayCount);

struct GpuBinding::Block : detail::BufferBlock {};

struct GpuInstance::Slots {
  detail::BufferBlock upload;  // per slot: UploadArray's buffers (host visible, mapped)
  // Per slot: [the device-local copies of the transforms and the
  // per-coarse-vertex α,] output (device local).
  detail::BufferBlock output;
  bool copy_transforms = false;  // the upload block is not device local: record() copies
  std::uint32_t output_per_slot() const { return copy_transforms ? 3 : 1; }
  std::size_t upload_index(std::uint32_t slot, UploadArray array) const {
    return std::size_t{kUploadPerSlot} * slot + array;
  }
  // The output block's buffers of a slot: the copies (copy path only), then the output.
  std::size_t transforms_copy_index(std::uint32_t slot) const { return std::size_t{output_per_slot()} * slot; }
  std::size_t coarse_alpha_copy_index(std::uint32_t slot) const { return std::size_t{output_per_slot()} * slot + 1; }
  std::size_t output_index(std::uint32_t slot) const { return std::size_t{output_per_slot()} * (slot + 1) - 1; }
  VkDescriptorPool pool = VK_NULL_HANDLE;
  std::vector<VkDescriptorSet> sets;
  std::vector<std::uint8_t> updated;  // update() was called for the slot at least once
  const UpsamplePass* pass = nullptr;
};

namespace {

constexpr std::uint32_t kMaxSlots = 16;
// Per coarse vertex: its quaternion and translation (shaders/upsample_layout.glsl).
struct CoarseTransform {
  float rotation[4];
  float translation[4];  // w unused
};
constexpr std::uint32_t kTransformBytes = sizeof(CoarseTransform);

struct PushCounts {
  std::uint32_t layout_count;
  std::uint32_t render_count;
  std::uint32_t coarse_count;
  std::uint32_t example_count;
};

std::uint32_t group_count(std::uint32_t n) { return (n + kWorkgroupSize - 1) / kWorkgroupSize; }

detail::DeviceContext context_of(const VulkanDeviceInfo& info, const VkPhysicalDeviceMemoryProperties& memory,
                                 const VkPhysicalDeviceLimits& limits) {
  detail::DeviceContext c;
  c.device = info.device;
  c.allocator = info.allocator;
  c.memory = &memory;
  c.non_coherent_atom = limits.nonCoherentAtomSize == 0 ? 1 : limits.nonCoherentAtomSize;
  c.queue_family_index = info.queue_family_index;
  return c;
}

Status create_set_layout(const VulkanDeviceInfo& info, std::uint32_t count, VkDescriptorSetLayout* out) {
  VkDescriptorSetLayoutBinding bindings[kBindingArrayCount]{};
  for (std::uint32_t b = 0; b < count; ++b) {
    bindings[b].binding = b;
    bindings[b].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    bindings[b].descriptorCount = 1;
    bindings[b].stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
  }
  VkDescriptorSetLayoutCreateInfo ci{};
  ci.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO;
  ci.bindingCount = count;
  ci.pBindings = bindings;
  if (VkResult r = vkCreateDescriptorSetLayout(info.device, &ci, info.allocator, out); r != VK_SUCCESS) {
    *out = VK_NULL_HANDLE;
    return detail::vk_failure("vkCreateDescriptorSetLayout", r);
  }
  return Status::ok_status();
}

Status create_pipeline(const VulkanDeviceInfo& info, VkPipelineLayout layout, std::span<const std::uint32_t> code,
                       VkPipeline* out) {
  VkShaderModuleCreateInfo mi{};
  mi.sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO;
  mi.codeSize = code.size_bytes();
  mi.pCode = code.data();
  VkShaderModule module = VK_NULL_HANDLE;
  if (VkResult r = vkCreateShaderModule(info.device, &mi, info.allocator, &module); r != VK_SUCCESS)
    return detail::vk_failure("vkCreateShaderModule", r);
  VkComputePipelineCreateInfo pi{};
  pi.sType = VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO;
  pi.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
  pi.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  pi.stage.module = module;
  pi.stage.pName = "main";
  pi.layout = layout;
  const VkResult r = vkCreateComputePipelines(info.device, info.pipeline_cache, 1, &pi, info.allocator, out);
  vkDestroyShaderModule(info.device, module, info.allocator);
  if (r != VK_SUCCESS) {
    *out = VK_NULL_HANDLE;
    return detail::vk_failure("vkCreateComputePipelines", r);
  }
  return Status::ok_status();
}

Status create_pool_and_sets(const VulkanDeviceInfo& info, VkDescriptorSetLayout layout, std::uint32_t set_count,
                            std::uint32_t descriptors_per_set, VkDescriptorPool* pool, VkDescriptorSet* sets) {
  VkDescriptorPoolSize size{};
  size.type = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
  size.descriptorCount = set_count * descriptors_per_set;
  VkDescriptorPoolCreateInfo pi{};
  pi.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO;
  pi.maxSets = set_count;
  pi.poolSizeCount = 1;
  pi.pPoolSizes = &size;
  if (VkResult r = vkCreateDescriptorPool(info.device, &pi, info.allocator, pool); r != VK_SUCCESS) {
    *pool = VK_NULL_HANDLE;
    return detail::vk_failure("vkCreateDescriptorPool", r);
  }
  VkDescriptorSetLayout layouts[kMaxSlots];
  for (std::uint32_t s = 0; s < set_count; ++s) layouts[s] = layout;
  VkDescriptorSetAllocateInfo ai{};
  ai.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO;
  ai.descriptorPool = *pool;
  ai.descriptorSetCount = set_count;
  ai.pSetLayouts = layouts;
  if (VkResult r = vkAllocateDescriptorSets(info.device, &ai, sets); r != VK_SUCCESS)
    return detail::vk_failure("vkAllocateDescriptorSets", r);
  return Status::ok_status();
}

// Points set's bindings 0..count-1 at whole buffers first..first+count-1 of `block`.
void write_set(VkDevice device, VkDescriptorSet set, const detail::BufferBlock& block, std::size_t first,
               std::uint32_t count) {
  VkDescriptorBufferInfo buffers[kBindingArrayCount]{};
  VkWriteDescriptorSet writes[kBindingArrayCount]{};
  for (std::uint32_t b = 0; b < count; ++b) {
    buffers[b].buffer = block.buffer(first + b);
    buffers[b].offset = 0;
    buffers[b].range = VK_WHOLE_SIZE;
    writes[b].sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
    writes[b].dstSet = set;
    writes[b].dstBinding = b;
    writes[b].descriptorCount = 1;
    writes[b].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    writes[b].pBufferInfo = &buffers[b];
  }
  vkUpdateDescriptorSets(device, count, writes, 0, nullptr);
}

// Frame j's transform as the positions shader applies it: rest positions P
// relative to the box's centre o go to rotate(q, P) + t, with
// t = c − rotate(q, C − o) and rotate the reference's v + 2w (u × v) +
// 2 u × (u × v). Computed here, in double, rather than in a dispatch: on
// lavapipe the dispatch and its barrier cost more than the CPU's 500
// rotations (docs/DECISIONS.md, "Fast GPU upsampling pass").
CoarseTransform coarse_transform(const CoarseFrame& frame, const Float4& coarse_rest) {
  const double x = frame.rotation[0], y = frame.rotation[1], z = frame.rotation[2], w = frame.rotation[3];
  const double v[3] = {coarse_rest.x, coarse_rest.y, coarse_rest.z};
  const double a[3] = {y * v[2] - z * v[1], z * v[0] - x * v[2], x * v[1] - y * v[0]};  // u × v
  const double b[3] = {y * a[2] - z * a[1], z * a[0] - x * a[2], x * a[1] - y * a[0]};  // u × a
  CoarseTransform t{};
  for (int k = 0; k < 4; ++k) t.rotation[k] = frame.rotation[k];
  for (int k = 0; k < 3; ++k)
    t.translation[k] = static_cast<float>(frame.translation[k] - (v[k] + 2.0 * (w * a[k] + b[k])));
  return t;
}

bool finite_frames(std::span<const CoarseFrame> frames) {
  for (const CoarseFrame& f : frames)
    for (int c = 0; c < 4; ++c)
      if (!std::isfinite(f.rotation[c]) || !std::isfinite(f.translation[c])) return false;
  return true;
}

// What `src_stage` wrote (src_access) becomes visible to the compute shaders' reads.
void record_memory_barrier(VkCommandBuffer cmd, VkAccessFlags src_access, VkPipelineStageFlags src_stage) {
  VkMemoryBarrier barrier{};
  barrier.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER;
  barrier.srcAccessMask = src_access;
  barrier.dstAccessMask = VK_ACCESS_SHADER_READ_BIT;
  vkCmdPipelineBarrier(cmd, src_stage, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 1, &barrier, 0, nullptr, 0, nullptr);
}

}  // namespace

// ---------------------------------------------------------------- UpsamplePass

Status UpsamplePass::create(const VulkanDeviceInfo& info, std::unique_ptr<UpsamplePass>* out) {
  if (out == nullptr) return Status::error(ErrorCode::kInvalidArgument, "UpsamplePass::create: no output pointer");
  out->reset();
  if (info.physical_device == VK_NULL_HANDLE || info.device == VK_NULL_HANDLE)
    return Status::error(ErrorCode::kInvalidArgument, "UpsamplePass::create: null VkPhysicalDevice or VkDevice");

  std::uint32_t family_count = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(info.physical_device, &family_count, nullptr);
  std::vector<VkQueueFamilyProperties> families(family_count);
  vkGetPhysicalDeviceQueueFamilyProperties(info.physical_device, &family_count, families.data());
  if (info.queue_family_index >= family_count)
    return Status::error(ErrorCode::kInvalidArgument, "UpsamplePass::create: queue family %u of %u",
                         info.queue_family_index, family_count);
  if (!(families[info.queue_family_index].queueFlags & VK_QUEUE_COMPUTE_BIT))
    return Status::error(ErrorCode::kGpuFailure, "UpsamplePass::create: queue family %u does not support compute",
                         info.queue_family_index);

  std::unique_ptr<UpsamplePass> pass(new UpsamplePass());
  pass->info_ = info;
  VkPhysicalDeviceProperties props{};
  vkGetPhysicalDeviceProperties(info.physical_device, &props);
  pass->limits_ = props.limits;
  vkGetPhysicalDeviceMemoryProperties(info.physical_device, &pass->memory_);

  // What the shaders and the layouts use; core Vulkan guarantees all but the
  // per-stage storage buffer count (10 here, 4 guaranteed).
  const VkPhysicalDeviceLimits& l = pass->limits_;
  if (l.maxComputeWorkGroupSize[0] < kWorkgroupSize || l.maxComputeWorkGroupInvocations < kWorkgroupSize ||
      l.maxPushConstantsSize < sizeof(PushCounts) || l.maxBoundDescriptorSets < 2 ||
      l.maxPerStageDescriptorStorageBuffers < kStorageBuffersPerStage ||
      l.maxDescriptorSetStorageBuffers < kBindingArrayCount)
    return Status::error(ErrorCode::kGpuFailure,
                         "UpsamplePass::create: device '%s' lacks the limits the pass needs (workgroup size %u, "
                         "%u storage buffers per stage, %u descriptor sets; the pass needs %u, %u and 2)",
                         props.deviceName, l.maxComputeWorkGroupSize[0], l.maxPerStageDescriptorStorageBuffers,
                         l.maxBoundDescriptorSets, kWorkgroupSize, kStorageBuffersPerStage);

  if (Status s = create_set_layout(info, kBindingArrayCount, &pass->binding_layout_); !s.ok()) return s;
  if (Status s = create_set_layout(info, kSlotArrayCount, &pass->instance_layout_); !s.ok()) return s;
  const VkDescriptorSetLayout set_layouts[2] = {pass->binding_layout_, pass->instance_layout_};
  VkPushConstantRange push{};
  push.stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
  push.offset = 0;
  push.size = sizeof(PushCounts);
  VkPipelineLayoutCreateInfo li{};
  li.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO;
  li.setLayoutCount = 2;
  li.pSetLayouts = set_layouts;
  li.pushConstantRangeCount = 1;
  li.pPushConstantRanges = &push;
  if (VkResult r = vkCreatePipelineLayout(info.device, &li, info.allocator, &pass->pipeline_layout_); r != VK_SUCCESS) {
    pass->pipeline_layout_ = VK_NULL_HANDLE;
    return detail::vk_failure("vkCreatePipelineLayout", r);
  }
  if (Status s = create_pipeline(info, pass->pipeline_layout_, spirv::kUpsamplePositions, &pass->positions_pipeline_);
      !s.ok())
    return s;
  if (Status s = create_pipeline(info, pass->pipeline_layout_, spirv::kUpsampleFanNormals, &pass->normals_pipeline_);
      !s.ok())
    return s;
  *out = std::move(pass);
  return Status::ok_status();
}

UpsamplePass::~UpsamplePass() {
  const VkDevice d = info_.device;
  const VkAllocationCallbacks* a = info_.allocator;
  if (positions_pipeline_ != VK_NULL_HANDLE) vkDestroyPipeline(d, positions_pipeline_, a);
  if (normals_pipeline_ != VK_NULL_HANDLE) vkDestroyPipeline(d, normals_pipeline_, a);
  if (pipeline_layout_ != VK_NULL_HANDLE) vkDestroyPipelineLayout(d, pipeline_layout_, a);
  if (instance_layout_ != VK_NULL_HANDLE) vkDestroyDescriptorSetLayout(d, instance_layout_, a);
  if (binding_layout_ != VK_NULL_HANDLE) vkDestroyDescriptorSetLayout(d, binding_layout_, a);
}

Status UpsamplePass::create_binding(const UpsampleData& data, const BindingOptions& options,
                                    std::unique_ptr<GpuBinding>* out) const {
  if (out == nullptr) return Status::error(ErrorCode::kInvalidArgument, "create_binding: no output pointer");
  out->reset();
  if (Status s = data.validate(); !s.ok()) return s;
  detail::GpuLayout layout;
  if (Status s = detail::build_gpu_layout(data, &layout); !s.ok()) return s;

  const std::span<const std::byte> arrays[kBindingArrayCount] = {
      std::as_bytes(std::span(layout.rest)),         std::as_bytes(std::span(layout.influence_index)),
      std::as_bytes(std::span(layout.influence_weight)), std::as_bytes(std::span(layout.detail)),
      std::as_bytes(std::span(layout.fan_offsets)),  std::as_bytes(std::span(layout.fan_strips))};
  static const char* const kNames[kBindingArrayCount] = {
      "rest positions", "influence indices", "influence weights", "detail", "triangle fan offsets",
      "triangle fans"};
  for (std::uint32_t i = 0; i < kBindingArrayCount; ++i)
    if (arrays[i].size() > limits_.maxStorageBufferRange)
      return Status::error(ErrorCode::kInvalidArgument,
                           "create_binding: the %s (%zu bytes) exceed the device's storage buffer range (%u bytes)",
                           kNames[i], arrays[i].size(), limits_.maxStorageBufferRange);
  const std::uint64_t most = std::uint64_t{limits_.maxComputeWorkGroupCount[0]} * kWorkgroupSize;
  if (layout.layout_count > most || data.render_vertex_count > most || data.coarse_vertex_count > most ||
      std::uint64_t{data.render_vertex_count} * sizeof(RenderVertex) > limits_.maxStorageBufferRange ||
      std::uint64_t{data.coarse_vertex_count} * kTransformBytes > limits_.maxStorageBufferRange ||
      std::uint64_t{data.coarse_vertex_count} * data.example_count * sizeof(float) > limits_.maxStorageBufferRange ||
      std::uint64_t{layout.layout_count} * sizeof(RenderVertex) > limits_.maxStorageBufferRange)
    return Status::error(ErrorCode::kInvalidArgument,
                         "create_binding: %u shell / %u render vertices exceed the device's dispatch or storage "
                         "buffer limits",
                         data.shell_vertex_count, data.render_vertex_count);

  std::unique_ptr<GpuBinding> binding(new GpuBinding(this));
  binding->shell_count_ = data.shell_vertex_count;
  binding->layout_count_ = layout.layout_count;
  binding->render_count_ = data.render_vertex_count;
  binding->coarse_count_ = data.coarse_vertex_count;
  binding->example_count_ = data.example_count;
  binding->coarse_rest_ = std::move(layout.coarse_rest);  // update() turns frames into transforms with it

  const detail::DeviceContext context = context_of(info_, memory_, limits_);
  detail::BufferRequest requests[kBindingArrayCount];
  for (std::uint32_t i = 0; i < kBindingArrayCount; ++i) {
    requests[i].bytes = arrays[i].size();
    requests[i].usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
  }

  // Direct path: device-local memory the host can write.
  binding->device_ = std::make_unique<GpuBinding::Block>();
  bool direct = false;
  if (!options.force_staging)
    direct = binding->device_
                 ->create(context, requests, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT | VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT,
                          VK_MEMORY_PROPERTY_HOST_COHERENT_BIT, true)
                 .ok();
  const detail::BufferBlock* target = binding->device_.get();
  if (!direct) {
    for (detail::BufferRequest& r : requests) r.usage |= VK_BUFFER_USAGE_TRANSFER_DST_BIT;
    if (Status s = binding->device_->create(context, requests, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, 0, false); !s.ok())
      return s;
    detail::BufferRequest staging[kBindingArrayCount];
    for (std::uint32_t i = 0; i < kBindingArrayCount; ++i) {
      staging[i].bytes = arrays[i].size();
      staging[i].usage = VK_BUFFER_USAGE_TRANSFER_SRC_BIT;
    }
    binding->staging_ = std::make_unique<GpuBinding::Block>();
    if (Status s = binding->staging_->create(context, staging, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT,
                                             VK_MEMORY_PROPERTY_HOST_COHERENT_BIT, true);
        !s.ok())
      return s;
    target = binding->staging_.get();
    binding->state_ = GpuBinding::State::kNeedsUpload;
  }
  for (std::uint32_t i = 0; i < kBindingArrayCount; ++i) {
    if (!arrays[i].empty()) std::memcpy(target->mapped(i), arrays[i].data(), arrays[i].size());
    if (Status s = target->flush(i, arrays[i].size()); !s.ok()) return s;
  }

  if (Status s = create_pool_and_sets(info_, binding_layout_, 1, kBindingArrayCount, &binding->pool_, &binding->set_);
      !s.ok())
    return s;
  write_set(info_.device, binding->set_, *binding->device_, 0, kBindingArrayCount);
  *out = std::move(binding);
  return Status::ok_status();
}

Status UpsamplePass::create_instance(const GpuBinding& binding, const InstanceOptions& options,
                                     std::unique_ptr<GpuInstance>* out) const {
  if (out == nullptr) return Status::error(ErrorCode::kInvalidArgument, "create_instance: no output pointer");
  out->reset();
  if (binding.pass_ != this)
    return Status::error(ErrorCode::kInvalidArgument, "create_instance: the binding belongs to another UpsamplePass");
  if (options.slot_count == 0 || options.slot_count > kMaxSlots)
    return Status::error(ErrorCode::kInvalidArgument, "create_instance: slot_count %u is not in [1, %u]",
                         options.slot_count, kMaxSlots);
  const std::uint32_t slots = options.slot_count;
  std::unique_ptr<GpuInstance> instance(new GpuInstance(&binding));
  instance->slot_count_ = slots;
  instance->slots_ = std::make_unique<GpuInstance::Slots>();
  GpuInstance::Slots& st = *instance->slots_;
  st.pass = this;
  st.sets.assign(slots, VK_NULL_HANDLE);
  st.updated.assign(slots, 0);

  const detail::DeviceContext context = context_of(info_, memory_, limits_);
  const VkDeviceSize transform_bytes = VkDeviceSize{kTransformBytes} * binding.coarse_count_;
  const VkDeviceSize coarse_alpha_bytes =
      VkDeviceSize{sizeof(float)} * binding.coarse_count_ * binding.example_count_;
  if (transform_bytes > limits_.maxStorageBufferRange || coarse_alpha_bytes > limits_.maxStorageBufferRange)
    return Status::error(ErrorCode::kInvalidArgument,
                         "create_instance: %u coarse frames or their %u examples' weights exceed the storage "
                         "buffer range",
                         binding.coarse_count_, binding.example_count_);
  // The transforms straight from device-local memory the host writes where
  // the device has it (lavapipe, integrated GPUs, a discrete GPU's BAR heap);
  // else from host memory through a copy that record() places.
  detail::BufferRequest upload[kUploadPerSlot * kMaxSlots];
  for (std::uint32_t s = 0; s < slots; ++s) {
    upload[st.upload_index(s, kUploadTransforms)] = {transform_bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT};
    upload[st.upload_index(s, kUploadAlpha)] = {
        kAlphaHeaderBytes + VkDeviceSize{sizeof(float)} * binding.example_count_, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT};
    upload[st.upload_index(s, kUploadCoarseAlpha)] = {coarse_alpha_bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT};
  }
  const std::span<const detail::BufferRequest> uploads(upload, kUploadPerSlot * slots);
  st.copy_transforms =
      options.force_transform_copy ||
      !st.upload
           .create(context, uploads, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT | VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT,
                   VK_MEMORY_PROPERTY_HOST_COHERENT_BIT, true)
           .ok();
  if (st.copy_transforms) {
    for (std::uint32_t s = 0; s < slots; ++s) {
      upload[st.upload_index(s, kUploadTransforms)].usage |= VK_BUFFER_USAGE_TRANSFER_SRC_BIT;
      upload[st.upload_index(s, kUploadCoarseAlpha)].usage |= VK_BUFFER_USAGE_TRANSFER_SRC_BIT;
    }
    if (Status s = st.upload.create(context, uploads, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT,
                                    VK_MEMORY_PROPERTY_HOST_COHERENT_BIT, true);
        !s.ok())
      return s;
  }
  const std::uint32_t per_slot = st.output_per_slot();
  detail::BufferRequest output[3 * kMaxSlots];
  for (std::uint32_t s = 0; s < slots; ++s) {
    if (st.copy_transforms) {
      constexpr VkBufferUsageFlags kCopied = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
      output[st.transforms_copy_index(s)] = {transform_bytes, kCopied};
      output[st.coarse_alpha_copy_index(s)] = {coarse_alpha_bytes, kCopied};
    }
    // The vertex buffer holds every layout vertex: the render vertices the
    // engine draws, then the few extra ones whose positions normals need.
    output[st.output_index(s)] = {VkDeviceSize{sizeof(RenderVertex)} * binding.layout_count_,
                                  VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_VERTEX_BUFFER_BIT |
                                      VK_BUFFER_USAGE_TRANSFER_SRC_BIT};
  }
  if (Status s = st.output.create(context, std::span(output, per_slot * slots), VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT,
                                  0, false);
      !s.ok())
    return s;
  for (std::uint32_t i = 0; i < kUploadPerSlot * slots; ++i) {
    std::memset(st.upload.mapped(i), 0, st.upload.buffer_bytes(i));
    if (Status s = st.upload.flush(i, st.upload.buffer_bytes(i)); !s.ok()) return s;
  }
  if (Status s = create_pool_and_sets(info_, instance_layout_, slots, kSlotArrayCount, &st.pool, st.sets.data());
      !s.ok())
    return s;
  for (std::uint32_t s = 0; s < slots; ++s) {
    VkDescriptorBufferInfo buffers[kSlotArrayCount]{};
    buffers[kTransforms].buffer = st.copy_transforms ? st.output.buffer(st.transforms_copy_index(s))
                                                     : st.upload.buffer(st.upload_index(s, kUploadTransforms));
    buffers[kAlpha].buffer = st.upload.buffer(st.upload_index(s, kUploadAlpha));
    buffers[kOutput].buffer = st.output.buffer(st.output_index(s));
    buffers[kCoarseAlpha].buffer = st.copy_transforms ? st.output.buffer(st.coarse_alpha_copy_index(s))
                                                      : st.upload.buffer(st.upload_index(s, kUploadCoarseAlpha));
    VkWriteDescriptorSet writes[kSlotArrayCount]{};
    for (std::uint32_t b = 0; b < kSlotArrayCount; ++b) {
      buffers[b].offset = 0;
      buffers[b].range = VK_WHOLE_SIZE;
      writes[b].sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
      writes[b].dstSet = st.sets[s];
      writes[b].dstBinding = b;
      writes[b].descriptorCount = 1;
      writes[b].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
      writes[b].pBufferInfo = &buffers[b];
    }
    vkUpdateDescriptorSets(info_.device, kSlotArrayCount, writes, 0, nullptr);
  }
  *out = std::move(instance);
  return Status::ok_status();
}

Status UpsamplePass::record(VkCommandBuffer cmd, std::uint32_t slot, std::span<GpuInstance* const> instances) const {
  if (cmd == VK_NULL_HANDLE) return Status::error(ErrorCode::kInvalidArgument, "record: null command buffer");
  for (std::size_t i = 0; i < instances.size(); ++i) {
    const GpuInstance* inst = instances[i];
    if (inst == nullptr) return Status::error(ErrorCode::kInvalidArgument, "record: instance %zu is null", i);
    if (inst->slots_->pass != this)
      return Status::error(ErrorCode::kInvalidArgument, "record: instance %zu belongs to another UpsamplePass", i);
    if (slot >= inst->slot_count_)
      return Status::error(ErrorCode::kInvalidArgument, "record: slot %u, but instance %zu has %u slots", slot, i,
                           inst->slot_count_);
    if (inst->binding_->upload_pending())
      return Status::error(ErrorCode::kInvalidArgument,
                           "record: the binding of instance %zu still needs GpuBinding::record_upload()", i);
    if (!inst->slots_->updated[slot])
      return Status::error(ErrorCode::kInvalidArgument, "record: instance %zu slot %u was never updated", i, slot);
  }
  if (instances.empty()) return Status::ok_status();

  // Where update() wrote host memory, the device-local copies of the
  // transforms and the per-coarse-vertex α first (the latter whether or not
  // the slot uses it: the flag is read on the device, and the copy is small),
  // then one transfer→compute barrier for all of them.
  bool copied = false;
  for (GpuInstance* inst : instances) {
    const GpuInstance::Slots& st = *inst->slots_;
    if (!st.copy_transforms) continue;
    const std::pair<std::size_t, std::size_t> copies[2] = {
        {st.upload_index(slot, kUploadTransforms), st.transforms_copy_index(slot)},
        {st.upload_index(slot, kUploadCoarseAlpha), st.coarse_alpha_copy_index(slot)}};
    for (const auto& [from, to] : copies) {
      VkBufferCopy copy{};
      copy.size = st.upload.buffer_bytes(from);
      vkCmdCopyBuffer(cmd, st.upload.buffer(from), st.output.buffer(to), 1, &copy);
    }
    copied = true;
  }
  if (copied) {
    record_memory_barrier(cmd, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT);
  }

  // Two dispatches per instance, each kind for every instance before the
  // next: the positions (per layout vertex), then the normals (per render
  // vertex), with a barrier between the kinds.
  const VkPipeline pipelines[2] = {positions_pipeline_, normals_pipeline_};
  for (int pass = 0; pass < 2; ++pass) {
    if (pass > 0) {
      // The positions the normals read.
      record_memory_barrier(cmd, VK_ACCESS_SHADER_WRITE_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT);
    }
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipelines[pass]);
    const GpuBinding* bound = nullptr;
    for (GpuInstance* inst : instances) {
      const GpuBinding& b = *inst->binding_;
      if (&b != bound) {
        vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_layout_, 0, 1, &b.set_, 0, nullptr);
        const PushCounts counts{b.layout_count_, b.render_count_, b.coarse_count_, b.example_count_};
        vkCmdPushConstants(cmd, pipeline_layout_, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(counts), &counts);
        bound = &b;
      }
      vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_layout_, 1, 1, &inst->slots_->sets[slot],
                              0, nullptr);
      const std::uint32_t n = pass == 0 ? b.layout_count_ : b.render_count_;
      vkCmdDispatch(cmd, group_count(n), 1, 1);
    }
  }
  return Status::ok_status();
}

// ------------------------------------------------------------------ GpuBinding

GpuBinding::GpuBinding(const UpsamplePass* pass) : pass_(pass) {}

GpuBinding::~GpuBinding() {
  if (pool_ != VK_NULL_HANDLE) vkDestroyDescriptorPool(pass_->info_.device, pool_, pass_->info_.allocator);
}

void GpuBinding::record_upload(VkCommandBuffer cmd) {
  if (state_ != State::kNeedsUpload) return;
  for (std::uint32_t i = 0; i < kBindingArrayCount; ++i) {
    VkBufferCopy copy{};
    copy.size = staging_->buffer_bytes(i);
    vkCmdCopyBuffer(cmd, staging_->buffer(i), device_->buffer(i), 1, &copy);
  }
  record_memory_barrier(cmd, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT);
  state_ = State::kUploadRecorded;
}

void GpuBinding::release_staging() {
  if (state_ == State::kNeedsUpload) return;  // the staging copy is the only copy yet
  staging_.reset();
  state_ = State::kReady;
}

std::size_t GpuBinding::memory_bytes() const {
  VkDeviceSize bytes = device_ ? device_->allocation_bytes() : 0;
  if (staging_) bytes += staging_->allocation_bytes();
  return static_cast<std::size_t>(bytes);
}

// ----------------------------------------------------------------- GpuInstance

GpuInstance::GpuInstance(const GpuBinding* binding) : binding_(binding) {}

GpuInstance::~GpuInstance() {
  if (slots_ && slots_->pool != VK_NULL_HANDLE)
    vkDestroyDescriptorPool(slots_->pass->info_.device, slots_->pool, slots_->pass->info_.allocator);
}

Status GpuInstance::update(std::uint32_t slot, std::span<const CoarseFrame> frames, std::span<const float> alpha,
                           std::span<const float> coarse_alpha) {
  if (slot >= slot_count_)
    return Status::error(ErrorCode::kInvalidArgument, "GpuInstance::update: slot %u of %u", slot, slot_count_);
  if (frames.size() != binding_->coarse_count_ || alpha.size() != binding_->example_count_)
    return Status::error(ErrorCode::kInvalidArgument,
                         "GpuInstance::update: %zu frames and %zu alpha, the binding has %u coarse vertices and %u "
                         "examples",
                         frames.size(), alpha.size(), binding_->coarse_count_, binding_->example_count_);
  if (!finite_frames(frames)) return Status::error(ErrorCode::kNonFiniteInput, "GpuInstance::update: a frame is not finite");
  for (std::size_t i = 0; i < alpha.size(); ++i)
    if (!std::isfinite(alpha[i]))
      return Status::error(ErrorCode::kNonFiniteInput, "GpuInstance::update: alpha[%zu] is not finite", i);
  const std::size_t examples = binding_->example_count_;
  if (!coarse_alpha.empty() && coarse_alpha.size() != std::size_t{binding_->coarse_count_} * examples)
    return Status::error(ErrorCode::kInvalidArgument,
                         "GpuInstance::update: %zu coarse_alpha for %u coarse vertices × %u examples (or empty)",
                         coarse_alpha.size(), binding_->coarse_count_, binding_->example_count_);
  for (std::size_t e = 0; e < coarse_alpha.size(); ++e)
    if (!std::isfinite(coarse_alpha[e]))
      return Status::error(ErrorCode::kNonFiniteInput,
                           "GpuInstance::update: coarse_alpha[%zu] (coarse vertex %zu, example %zu) is not finite", e,
                           e / examples, e % examples);
  const detail::BufferBlock& up = slots_->upload;
  const std::size_t transforms_at = slots_->upload_index(slot, kUploadTransforms);
  const std::size_t alpha_at = slots_->upload_index(slot, kUploadAlpha);
  const std::size_t coarse_alpha_at = slots_->upload_index(slot, kUploadCoarseAlpha);
  auto* transforms = static_cast<CoarseTransform*>(up.mapped(transforms_at));
  for (std::size_t j = 0; j < frames.size(); ++j) transforms[j] = coarse_transform(frames[j], binding_->coarse_rest_[j]);
  auto* alpha_buffer = static_cast<std::byte*>(up.mapped(alpha_at));
  const std::uint32_t per_vertex_alpha = coarse_alpha.empty() ? 0u : 1u;
  std::memcpy(alpha_buffer, &per_vertex_alpha, kAlphaHeaderBytes);
  if (!alpha.empty()) std::memcpy(alpha_buffer + kAlphaHeaderBytes, alpha.data(), alpha.size_bytes());
  if (!coarse_alpha.empty()) std::memcpy(up.mapped(coarse_alpha_at), coarse_alpha.data(), coarse_alpha.size_bytes());
  if (Status s = up.flush(transforms_at, frames.size() * sizeof(CoarseTransform)); !s.ok()) return s;
  if (Status s = up.flush(alpha_at, kAlphaHeaderBytes + alpha.size_bytes()); !s.ok()) return s;
  if (Status s = up.flush(coarse_alpha_at, coarse_alpha.size_bytes()); !s.ok()) return s;
  slots_->updated[slot] = 1;
  return Status::ok_status();
}

VkBuffer GpuInstance::vertex_buffer(std::uint32_t slot) const {
  return slot < slot_count_ ? slots_->output.buffer(slots_->output_index(slot)) : VK_NULL_HANDLE;
}

VkDeviceSize GpuInstance::vertex_buffer_bytes() const {
  return VkDeviceSize{sizeof(RenderVertex)} * binding_->render_count_;
}

std::size_t GpuInstance::memory_bytes() const {
  return static_cast<std::size_t>(slots_->upload.allocation_bytes() + slots_->output.allocation_bytes());
}

}  // namespace shellik::gpu

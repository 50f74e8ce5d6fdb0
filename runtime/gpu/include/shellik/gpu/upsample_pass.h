// The Vulkan compute upsampler (DESIGN.md §6, §8): the GPU twin of
// shellik::UpsampleJob (shellik/upsample.h). It computes the same formula,
// rounded differently (within the tolerance docs/DECISIONS.md gives, "Fast
// GPU upsampling pass", tested against UpsampleJob), in two compute
// dispatches per instance over a layout of the binding made at
// create_binding (render order, the rest box's centre as origin), after
// GpuInstance::update turned each coarse frame into its quaternion and the
// translation that goes with rotating rest positions about that centre:
//   1. upsample_positions.comp, one invocation per render vertex (plus the
//      few shell vertices only triangles use): the influences' rotated and
//      translated rest positions blended, plus the examples' detail rotated
//      by the blended quaternion (weighted by α, or by the influences' blend
//      of per-coarse-vertex α where update() was given them);
//   2. upsample_fan_normals.comp, one invocation per render vertex: the
//      area-weighted normal over its triangle fan, writing RenderVertex
//      {position (w = 1), normal (w = 0)}.
//
// It works inside the engine's Vulkan device. It never owns a queue, a
// swapchain or a command buffer: it records into the engine's command
// buffers, and the engine submits them. Vulkan 1.0 core only; it needs no
// optional feature (no subgroup operations, atomics, 8/16-bit storage), so it
// runs on lavapipe as on any GPU. Nothing here is thread-safe against itself
// except as noted; objects of different instances may be used from different
// threads.
//
// Objects and what they hold (memory_bytes() reports each one's device memory):
//   UpsamplePass  per VkDevice: two compute pipelines, two descriptor set
//                 layouts and a pipeline layout. No device memory.
//   GpuBinding    per asset level, uploaded once: the binding rearranged
//                 (L = render vertices + shell vertices only triangles use,
//                 usually 0), as storage buffers: 80·L + 16·examples·L +
//                 4·(render + 1) + 4·(fan entries) bytes, a fan entry per
//                 triangle around each render vertex plus one per strip that
//                 does not close on itself (one per triangle on a closed
//                 mesh); each array at least 16 bytes, in one allocation,
//                 plus its own descriptor pool with one set. On the host, the
//                 coarse rest positions (16·coarse bytes) for update().
//   GpuInstance   per character: `slot_count` copies (frames in flight) of
//                   - the coarse transforms (32·coarse bytes), α and a flag
//                     (4·examples + 4) and the per-coarse-vertex α
//                     (4·coarse·examples), host visible, device local where
//                     the device has such memory, else with device-local
//                     copies of the transforms and the per-coarse-vertex α
//                     (32·coarse + 4·coarse·examples bytes) that record() fills;
//                   - the output vertex buffer (32·L bytes, of which the first
//                     32·render are the render vertices), device local,
//                     VERTEX_BUFFER | STORAGE_BUFFER | TRANSFER_SRC usage;
//                 plus its own descriptor pool with slot_count sets.
// All of them are allocated at creation; nothing allocates per frame.
//
// Synchronisation the engine is responsible for:
//   - Per-frame upload: GpuInstance::update(slot, ...) writes mapped,
//     host-coherent memory (or flushes it where the memory is not coherent).
//     Call it before the vkQueueSubmit of the command buffer that holds the
//     record(); the submission itself makes host writes visible to the device,
//     so no barrier is needed for them. Before calling update(slot, ...) or
//     record(..., slot, ...) again, the GPU must have finished the previous
//     submission that used that slot (the engine's per-frame fence: use
//     slot = frame_index % slot_count with slot_count = frames in flight).
//   - record() places the barriers between its own commands itself. Before drawing with GpuInstance::vertex_buffer(slot) as vertex
//     input, the engine records
//       vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
//                            VK_PIPELINE_STAGE_VERTEX_INPUT_BIT, 0,
//                            1, &{VK_ACCESS_SHADER_WRITE_BIT → VK_ACCESS_VERTEX_ATTRIBUTE_READ_BIT},
//                            0, nullptr, 0, nullptr);
//     (a global VkMemoryBarrier suffices; kOutputBarrier* below spell it out).
//     For a vertex shader that reads the buffer as storage, use
//     VK_PIPELINE_STAGE_VERTEX_SHADER_BIT / VK_ACCESS_SHADER_READ_BIT instead.
//   - Buffers are created VK_SHARING_MODE_EXCLUSIVE for
//     VulkanDeviceInfo::queue_family_index. Drawing on a queue of another
//     family needs a queue family ownership transfer (release + acquire
//     barriers) of the vertex buffer.
//   - Two record() calls that touch the same instance slot in one submission
//     need a barrier between them from the compute stage to the compute and
//     transfer stages (the engine's; record() does not place one at its
//     start, and where it copies the transforms the copy would overwrite what
//     the earlier dispatches read).
//
// Errors: every Vulkan failure returns a Status with ErrorCode::kGpuFailure
// and names the call and its VkResult; bad arguments return kInvalidArgument,
// non-finite frames or α kNonFiniteInput, a bad UpsampleData kCorruptAsset.
#pragma once

#include <vulkan/vulkan.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "shellik/status.h"
#include "shellik/upsample.h"

namespace shellik::gpu {

// The barrier the engine places between record() and a draw that reads the
// output as vertex input (see above).
inline constexpr VkPipelineStageFlags kOutputBarrierSrcStage = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT;
inline constexpr VkAccessFlags kOutputBarrierSrcAccess = VK_ACCESS_SHADER_WRITE_BIT;
inline constexpr VkPipelineStageFlags kOutputBarrierDstStage = VK_PIPELINE_STAGE_VERTEX_INPUT_BIT;
inline constexpr VkAccessFlags kOutputBarrierDstAccess = VK_ACCESS_VERTEX_ATTRIBUTE_READ_BIT;

// Workgroup size of the shaders (invocations per workgroup along x).
inline constexpr std::uint32_t kWorkgroupSize = 64;

// The engine's device. The pass keeps copies of these handles; the device must
// outlive the pass and everything created from it.
struct VulkanDeviceInfo {
  VkPhysicalDevice physical_device = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  // The family of the queue that will execute the recorded commands; it must
  // support compute. Buffers belong to it (exclusive sharing).
  std::uint32_t queue_family_index = 0;
  const VkAllocationCallbacks* allocator = nullptr;  // optional, for every vkCreate*/vkAllocate*
  VkPipelineCache pipeline_cache = VK_NULL_HANDLE;   // optional
};

class UpsamplePass;

struct BindingOptions {
  // Upload through a host-visible staging buffer and a copy the engine
  // records (GpuBinding::record_upload) even where device-local memory is
  // host visible (lavapipe, integrated GPUs, resizable BAR). Without it the
  // staging path is taken only where no device-local memory is host visible.
  bool force_staging = false;
};

// One asset level's binding on the GPU. Immutable once uploaded; many
// GpuInstances share it. Must outlive its instances and be destroyed before
// the pass. Destroying it while the GPU still uses it is the engine's error.
class GpuBinding {
 public:
  ~GpuBinding();
  GpuBinding(const GpuBinding&) = delete;
  GpuBinding& operator=(const GpuBinding&) = delete;

  // True on the staging path until record_upload() was called; record()
  // refuses a binding whose upload is still pending.
  bool upload_pending() const { return state_ == State::kNeedsUpload; }
  // Records the staging→device copies and a transfer→compute barrier into
  // `cmd` (which must be submitted before, or be, the first command buffer
  // that uses the binding). A no-op when no upload is pending.
  void record_upload(VkCommandBuffer cmd);
  // Frees the staging buffer. Call it once the submission holding
  // record_upload() has completed. A no-op on the direct path.
  void release_staging();

  std::uint32_t shell_vertex_count() const { return shell_count_; }
  std::uint32_t render_vertex_count() const { return render_count_; }
  std::uint32_t coarse_vertex_count() const { return coarse_count_; }
  std::uint32_t example_count() const { return example_count_; }
  // Device memory held: the arrays, plus the staging copy while it is held.
  std::size_t memory_bytes() const;

 private:
  friend class UpsamplePass;
  friend class GpuInstance;
  struct Block;
  enum class State { kNeedsUpload, kUploadRecorded, kReady };
  explicit GpuBinding(const UpsamplePass* pass);

  const UpsamplePass* pass_;
  State state_ = State::kReady;
  std::uint32_t shell_count_ = 0, render_count_ = 0, coarse_count_ = 0, example_count_ = 0;
  std::uint32_t layout_count_ = 0;  // vertices the positions dispatch computes
  std::vector<Float4> coarse_rest_;  // C − o per coarse vertex, for update()
  std::unique_ptr<Block> device_;   // the arrays the shaders read
  std::unique_ptr<Block> staging_;  // staging path only, until release_staging()
  VkDescriptorPool pool_ = VK_NULL_HANDLE;
  VkDescriptorSet set_ = VK_NULL_HANDLE;
};

struct InstanceOptions {
  // Independent copies of the per-frame buffers, one per frame in flight.
  std::uint32_t slot_count = 1;
  // Write the coarse transforms to host memory and have record() copy them
  // to device-local memory even where device-local memory is host visible
  // (the path of a device that has none; the tests run it on lavapipe).
  bool force_transform_copy = false;
};

// One character's per-frame state: its frames and α (global or per coarse
// vertex), its scratch and its output vertex buffer, times slot_count. Must
// be destroyed before its binding.
class GpuInstance {
 public:
  ~GpuInstance();
  GpuInstance(const GpuInstance&) = delete;
  GpuInstance& operator=(const GpuInstance&) = delete;

  // Writes this frame's coarse frames (coarse_vertex_count, the layout
  // frames.h's FrameFitJob produces), each turned into the transform the
  // shader applies (a quaternion rotation of the coarse rest position, O(coarse)),
  // and α (example_count) into slot `slot`'s mapped memory. `coarse_alpha`,
  // optional, is UpsampleJob::coarse_alpha (coarse_vertex_count ×
  // example_count, vertex-major): given, the slot's detail uses it in place
  // of α; empty, α everywhere (the flag the shader reads is per slot and
  // per update). Checks the sizes and that every value is finite; on an
  // error nothing is written. Allocation-free.
  Status update(std::uint32_t slot, std::span<const CoarseFrame> frames, std::span<const float> alpha,
                std::span<const float> coarse_alpha = {});

  // The output, render_vertex_count() RenderVertex entries, at offset 0.
  VkBuffer vertex_buffer(std::uint32_t slot) const;
  VkDeviceSize vertex_buffer_bytes() const;
  std::uint32_t slot_count() const { return slot_count_; }
  const GpuBinding& binding() const { return *binding_; }
  std::size_t memory_bytes() const;  // device memory held

 private:
  friend class UpsamplePass;
  struct Slots;
  explicit GpuInstance(const GpuBinding* binding);

  const GpuBinding* binding_;
  std::uint32_t slot_count_ = 0;
  std::unique_ptr<Slots> slots_;
};

class UpsamplePass {
 public:
  // Checks the queue family (compute) and the limits the pass relies on, then
  // creates the pipelines and layouts. On an error *out is left empty.
  static Status create(const VulkanDeviceInfo& info, std::unique_ptr<UpsamplePass>* out);
  ~UpsamplePass();
  UpsamplePass(const UpsamplePass&) = delete;
  UpsamplePass& operator=(const UpsamplePass&) = delete;

  // Validates `data` (UpsampleData::validate(), kCorruptAsset), checks it fits
  // the device's limits (storage buffer range, workgroup count: kInvalidArgument),
  // allocates the binding's buffers and writes them (directly, or into the
  // staging buffer: see BindingOptions). `data` may be freed afterwards.
  Status create_binding(const UpsampleData& data, const BindingOptions& options,
                        std::unique_ptr<GpuBinding>* out) const;
  // The per-frame buffers of one character bound to `binding` (a binding of
  // this pass). The upload buffers start zeroed; record() refuses a slot that
  // update() has not filled yet.
  Status create_instance(const GpuBinding& binding, const InstanceOptions& options,
                         std::unique_ptr<GpuInstance>* out) const;

  // Records, for every instance that needs it, the copies of the transforms
  // and the per-coarse-vertex α to device-local memory and a
  // transfer→compute barrier, then every instance's positions dispatch, a
  // compute→compute barrier, then every instance's normals dispatch, into
  // `cmd` (recording, outside a render pass, on a queue of
  // queue_family_index). Instances may be of different bindings. Checks first
  // that every instance is of this pass, has `slot`, that update() filled
  // that slot, and that no binding's upload is pending (kInvalidArgument;
  // nothing is recorded then).
  // Allocation-free; const and safe to call from several threads at once
  // into different command buffers.
  Status record(VkCommandBuffer cmd, std::uint32_t slot, std::span<GpuInstance* const> instances) const;

  const VulkanDeviceInfo& device_info() const { return info_; }

 private:
  friend class GpuBinding;
  friend class GpuInstance;
  UpsamplePass() = default;

  VulkanDeviceInfo info_;
  VkPhysicalDeviceLimits limits_{};
  VkPhysicalDeviceMemoryProperties memory_{};
  VkDescriptorSetLayout binding_layout_ = VK_NULL_HANDLE;   // set 0
  VkDescriptorSetLayout instance_layout_ = VK_NULL_HANDLE;  // set 1
  VkPipelineLayout pipeline_layout_ = VK_NULL_HANDLE;
  VkPipeline positions_pipeline_ = VK_NULL_HANDLE;
  VkPipeline normals_pipeline_ = VK_NULL_HANDLE;
};

}  // namespace shellik::gpu

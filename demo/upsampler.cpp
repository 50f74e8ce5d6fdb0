#include "upsampler.h"

#include <cstring>

#include "vk_support.h"

namespace shellik::demo {
namespace {

void status_check(const Status& s, const char* what) {
  if (!s.ok()) throw VulkanError(std::string(what) + ": " + s.message());
}

}  // namespace

Upsampler::Upsampler(const VulkanContext& vk, const Player& player, bool cpu)
    : vk_(vk), cpu_(cpu), count_(player.asset().render_vertex_count()) {
  const VkDeviceSize bytes = sizeof(RenderVertex) * std::max<std::uint32_t>(count_, 1);
  if (cpu_) {
    host_ = vk.create_buffer(bytes, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, true);
    positions_.resize(count_);
    normals_.resize(count_);
    return;
  }
  gpu::VulkanDeviceInfo info;
  info.physical_device = vk.physical_device();
  info.device = vk.device();
  info.queue_family_index = vk.queue_family();
  status_check(gpu::UpsamplePass::create(info, &pass_), "GPU upsampler");
  const AssetLevel& level = player.asset().level(player.instance().level());
  status_check(pass_->create_binding(level.upsample, gpu::BindingOptions{}, &binding_), "GPU upsampler binding");
  if (binding_->upload_pending()) {
    vk.submit_and_wait([&](VkCommandBuffer cmd) { binding_->record_upload(cmd); });
    binding_->release_staging();
  }
  status_check(pass_->create_instance(*binding_, gpu::InstanceOptions{}, &instance_), "GPU upsampler instance");
  host_ = vk.create_buffer(bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);
  if (vk.timestamp_ns() > 0) {
    VkQueryPoolCreateInfo qi{};
    qi.sType = VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO;
    qi.queryType = VK_QUERY_TYPE_TIMESTAMP;
    qi.queryCount = 2;
    vk_check(vkCreateQueryPool(vk.device(), &qi, nullptr, &queries_), "vkCreateQueryPool");
  }
}

Upsampler::~Upsampler() {
  vkDeviceWaitIdle(vk_.device());
  if (queries_ != VK_NULL_HANDLE) vkDestroyQueryPool(vk_.device(), queries_, nullptr);
  instance_.reset();
  binding_.reset();
  pass_.reset();
  vk_.destroy(host_);
}

std::string Upsampler::update(Player& player) {
  if (cpu_) {
    if (std::string e = player.upsample_cpu(positions_, normals_); !e.empty()) return e;
    auto* out = static_cast<RenderVertex*>(host_.mapped);
    for (std::uint32_t r = 0; r < count_; ++r) {
      out[r] = RenderVertex{{positions_[r].x, positions_[r].y, positions_[r].z, 1.0f},
                            {normals_[r].x, normals_[r].y, normals_[r].z, 0.0f}};
    }
    return "";
  }
  const Status s = instance_->update(0, player.instance().frames(), player.instance().alpha_float(),
                                     player.instance().coarse_alpha_float());
  return s.ok() ? "" : std::string("GPU upsampler update: ") + s.message();
}

void Upsampler::record(VkCommandBuffer cmd) {
  if (cpu_) return;
  if (queries_ != VK_NULL_HANDLE) {
    vkCmdResetQueryPool(cmd, queries_, 0, 2);
    vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, queries_, 0);
  }
  gpu::GpuInstance* instances[] = {instance_.get()};
  status_check(pass_->record(cmd, 0, instances), "GPU upsampler record");
  if (queries_ != VK_NULL_HANDLE) vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries_, 1);
  VkMemoryBarrier barrier{};
  barrier.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER;
  barrier.srcAccessMask = gpu::kOutputBarrierSrcAccess;
  barrier.dstAccessMask = gpu::kOutputBarrierDstAccess | VK_ACCESS_TRANSFER_READ_BIT;
  vkCmdPipelineBarrier(cmd, gpu::kOutputBarrierSrcStage, gpu::kOutputBarrierDstStage | VK_PIPELINE_STAGE_TRANSFER_BIT, 0,
                       1, &barrier, 0, nullptr, 0, nullptr);
}

void Upsampler::record_readback(VkCommandBuffer cmd) {
  if (cpu_) return;
  VkBufferCopy region{0, 0, instance_->vertex_buffer_bytes()};
  vkCmdCopyBuffer(cmd, instance_->vertex_buffer(0), host_.buffer, 1, &region);
  vk_support::record_transfer_to_host_barrier(cmd);
}

VkBuffer Upsampler::vertex_buffer() const { return cpu_ ? host_.buffer : instance_->vertex_buffer(0); }

double Upsampler::gpu_ms() const {
  if (cpu_ || queries_ == VK_NULL_HANDLE) return 0;
  std::uint64_t ticks[2] = {0, 0};
  if (vkGetQueryPoolResults(vk_.device(), queries_, 0, 2, sizeof(ticks), ticks, sizeof(std::uint64_t),
                            VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT) != VK_SUCCESS)
    return 0;
  return static_cast<double>(ticks[1] - ticks[0]) * vk_.timestamp_ns() * 1e-6;
}

std::span<const RenderVertex> Upsampler::vertices() const {
  return {static_cast<const RenderVertex*>(host_.mapped), count_};
}

}  // namespace shellik::demo

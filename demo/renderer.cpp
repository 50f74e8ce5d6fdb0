#include "renderer.h"

#include <cmath>
#include <cstring>

#include <Eigen/Geometry>

#include "shellik/demo/spirv/demo_line_frag.spv.h"
#include "shellik/demo/spirv/demo_line_vert.spv.h"
#include "shellik/demo/spirv/demo_mesh_frag.spv.h"
#include "shellik/demo/spirv/demo_mesh_vert.spv.h"
#include "shellik/upsample.h"

namespace shellik::demo {
namespace {

struct MeshPush {
  float view_proj[16];
  float eye[4];
  float color[4];
};
static_assert(sizeof(MeshPush) == 96);

template <std::size_t N>
VkShaderModule make_module(VkDevice device, const std::uint32_t (&words)[N]) {
  VkShaderModuleCreateInfo ci{};
  ci.sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO;
  ci.codeSize = sizeof(words);
  ci.pCode = words;
  VkShaderModule m = VK_NULL_HANDLE;
  vk_check(vkCreateShaderModule(device, &ci, nullptr, &m), "vkCreateShaderModule");
  return m;
}

VkPipelineLayout make_layout(VkDevice device, std::uint32_t push_bytes) {
  VkPushConstantRange range{};
  range.stageFlags = VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT;
  range.size = push_bytes;
  VkPipelineLayoutCreateInfo ci{};
  ci.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO;
  ci.pushConstantRangeCount = 1;
  ci.pPushConstantRanges = &range;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  vk_check(vkCreatePipelineLayout(device, &ci, nullptr, &layout), "vkCreatePipelineLayout");
  return layout;
}

}  // namespace

Eigen::Matrix4f look_at(const Eigen::Vector3f& eye, const Eigen::Vector3f& target) {
  const Eigen::Vector3f f = (target - eye).normalized();
  Eigen::Vector3f up = Eigen::Vector3f::UnitY();
  if (std::abs(f.dot(up)) > 0.999f) up = Eigen::Vector3f::UnitZ();
  const Eigen::Vector3f s = f.cross(up).normalized();
  const Eigen::Vector3f u = s.cross(f);
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(eye);
  m(1, 3) = -u.dot(eye);
  m(2, 3) = f.dot(eye);
  return m;
}

Eigen::Matrix4f perspective(float fov_y, float aspect, float z_near, float z_far) {
  // View space looks down −z; clip y points down, depth 0 at near, 1 at far.
  const float f = 1.0f / std::tan(0.5f * fov_y);
  Eigen::Matrix4f p = Eigen::Matrix4f::Zero();
  p(0, 0) = f / aspect;
  p(1, 1) = -f;
  p(2, 2) = z_far / (z_near - z_far);
  p(2, 3) = z_near * z_far / (z_near - z_far);
  p(3, 2) = -1.0f;
  return p;
}

Renderer::Renderer(const VulkanContext& vk, const Asset& asset, VkFormat color_format, VkImageLayout final_layout)
    : vk_(vk), depth_format_(vk.depth_format()) {
  const VkDevice device = vk.device();
  // Index buffer: the render mesh's triangles, uploaded once.
  const auto triangles = asset.render_triangles();
  index_count_ = static_cast<std::uint32_t>(triangles.size());
  indices_ = vk.create_buffer(std::max<VkDeviceSize>(4, triangles.size_bytes()), VK_BUFFER_USAGE_INDEX_BUFFER_BIT, true);
  std::memcpy(indices_.mapped, triangles.data(), triangles.size_bytes());

  VkAttachmentDescription attachments[2]{};
  attachments[0].format = color_format;
  attachments[0].samples = VK_SAMPLE_COUNT_1_BIT;
  attachments[0].loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
  attachments[0].storeOp = VK_ATTACHMENT_STORE_OP_STORE;
  attachments[0].stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
  attachments[0].stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  attachments[0].initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  attachments[0].finalLayout = final_layout;
  attachments[1] = attachments[0];
  attachments[1].format = depth_format_;
  attachments[1].storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  attachments[1].finalLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
  VkAttachmentReference color_ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
  VkAttachmentReference depth_ref{1, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
  VkSubpassDescription subpass{};
  subpass.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
  subpass.colorAttachmentCount = 1;
  subpass.pColorAttachments = &color_ref;
  subpass.pDepthStencilAttachment = &depth_ref;
  // In: the previous frame's use of the attachments (and the acquire's wait
  // at colour output). Out: the colour image is read by a copy (headless) or
  // the presentation engine afterwards.
  VkSubpassDependency deps[2]{};
  deps[0].srcSubpass = VK_SUBPASS_EXTERNAL;
  deps[0].dstSubpass = 0;
  deps[0].srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT |
                         VK_PIPELINE_STAGE_TRANSFER_BIT;
  deps[0].dstStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT;
  deps[0].srcAccessMask = VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT;
  deps[0].dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT |
                          VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT;
  deps[1].srcSubpass = 0;
  deps[1].dstSubpass = VK_SUBPASS_EXTERNAL;
  deps[1].srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  deps[1].dstStageMask = VK_PIPELINE_STAGE_TRANSFER_BIT;
  deps[1].srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  deps[1].dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
  VkRenderPassCreateInfo rp{};
  rp.sType = VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO;
  rp.attachmentCount = 2;
  rp.pAttachments = attachments;
  rp.subpassCount = 1;
  rp.pSubpasses = &subpass;
  rp.dependencyCount = 2;
  rp.pDependencies = deps;
  vk_check(vkCreateRenderPass(device, &rp, nullptr, &render_pass_), "vkCreateRenderPass");

  mesh_vert_ = make_module(device, gpu::spirv::kDemoMeshVert);
  mesh_frag_ = make_module(device, gpu::spirv::kDemoMeshFrag);
  line_vert_ = make_module(device, gpu::spirv::kDemoLineVert);
  line_frag_ = make_module(device, gpu::spirv::kDemoLineFrag);
  mesh_layout_ = make_layout(device, sizeof(MeshPush));
  line_layout_ = make_layout(device, 64);
  mesh_pipeline_ = make_pipeline(true, VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST, true);
  line_pipeline_ = make_pipeline(false, VK_PRIMITIVE_TOPOLOGY_LINE_LIST, true);
  top_pipeline_ = make_pipeline(false, VK_PRIMITIVE_TOPOLOGY_LINE_LIST, false);
  overlay_pipeline_ = make_pipeline(false, VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST, false);
}

Renderer::~Renderer() {
  const VkDevice device = vk_.device();
  vkDeviceWaitIdle(device);
  for (VkPipeline p : {mesh_pipeline_, line_pipeline_, top_pipeline_, overlay_pipeline_})
    if (p != VK_NULL_HANDLE) vkDestroyPipeline(device, p, nullptr);
  for (VkPipelineLayout l : {mesh_layout_, line_layout_})
    if (l != VK_NULL_HANDLE) vkDestroyPipelineLayout(device, l, nullptr);
  for (VkShaderModule m : {mesh_vert_, mesh_frag_, line_vert_, line_frag_})
    if (m != VK_NULL_HANDLE) vkDestroyShaderModule(device, m, nullptr);
  if (render_pass_ != VK_NULL_HANDLE) vkDestroyRenderPass(device, render_pass_, nullptr);
  vk_.destroy(indices_);
  vk_.destroy(depth_lines_);
  vk_.destroy(top_lines_);
  vk_.destroy(overlay_);
}

VkPipeline Renderer::make_pipeline(bool mesh, VkPrimitiveTopology topology, bool depth) {
  VkPipelineShaderStageCreateInfo stages[2]{};
  stages[0].sType = stages[1].sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
  stages[0].stage = VK_SHADER_STAGE_VERTEX_BIT;
  stages[0].module = mesh ? mesh_vert_ : line_vert_;
  stages[0].pName = "main";
  stages[1].stage = VK_SHADER_STAGE_FRAGMENT_BIT;
  stages[1].module = mesh ? mesh_frag_ : line_frag_;
  stages[1].pName = "main";

  VkVertexInputBindingDescription binding{0, mesh ? static_cast<std::uint32_t>(sizeof(RenderVertex))
                                                  : static_cast<std::uint32_t>(sizeof(LineVertex)),
                                          VK_VERTEX_INPUT_RATE_VERTEX};
  VkVertexInputAttributeDescription attributes[2]{};
  if (mesh) {
    attributes[0] = {0, 0, VK_FORMAT_R32G32B32A32_SFLOAT, offsetof(RenderVertex, position)};
    attributes[1] = {1, 0, VK_FORMAT_R32G32B32A32_SFLOAT, offsetof(RenderVertex, normal)};
  } else {
    attributes[0] = {0, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(LineVertex, position)};
    attributes[1] = {1, 0, VK_FORMAT_R32G32B32_SFLOAT, offsetof(LineVertex, color)};
  }
  VkPipelineVertexInputStateCreateInfo vertex_input{};
  vertex_input.sType = VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO;
  vertex_input.vertexBindingDescriptionCount = 1;
  vertex_input.pVertexBindingDescriptions = &binding;
  vertex_input.vertexAttributeDescriptionCount = 2;
  vertex_input.pVertexAttributeDescriptions = attributes;

  VkPipelineInputAssemblyStateCreateInfo assembly{};
  assembly.sType = VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO;
  assembly.topology = topology;

  VkPipelineViewportStateCreateInfo viewport{};
  viewport.sType = VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO;
  viewport.viewportCount = 1;
  viewport.scissorCount = 1;

  VkPipelineRasterizationStateCreateInfo raster{};
  raster.sType = VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO;
  raster.polygonMode = VK_POLYGON_MODE_FILL;
  raster.cullMode = VK_CULL_MODE_NONE;  // two-sided shading; robust to either winding
  raster.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
  raster.lineWidth = 1.0f;

  VkPipelineMultisampleStateCreateInfo multisample{};
  multisample.sType = VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO;
  multisample.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;

  VkPipelineDepthStencilStateCreateInfo depth_state{};
  depth_state.sType = VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO;
  depth_state.depthTestEnable = depth ? VK_TRUE : VK_FALSE;
  depth_state.depthWriteEnable = depth ? VK_TRUE : VK_FALSE;
  depth_state.depthCompareOp = VK_COMPARE_OP_LESS_OR_EQUAL;

  VkPipelineColorBlendAttachmentState blend_attachment{};
  blend_attachment.colorWriteMask =
      VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT | VK_COLOR_COMPONENT_A_BIT;
  VkPipelineColorBlendStateCreateInfo blend{};
  blend.sType = VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO;
  blend.attachmentCount = 1;
  blend.pAttachments = &blend_attachment;

  const VkDynamicState dynamic_states[] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
  VkPipelineDynamicStateCreateInfo dynamic{};
  dynamic.sType = VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO;
  dynamic.dynamicStateCount = 2;
  dynamic.pDynamicStates = dynamic_states;

  VkGraphicsPipelineCreateInfo ci{};
  ci.sType = VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO;
  ci.stageCount = 2;
  ci.pStages = stages;
  ci.pVertexInputState = &vertex_input;
  ci.pInputAssemblyState = &assembly;
  ci.pViewportState = &viewport;
  ci.pRasterizationState = &raster;
  ci.pMultisampleState = &multisample;
  ci.pDepthStencilState = &depth_state;
  ci.pColorBlendState = &blend;
  ci.pDynamicState = &dynamic;
  ci.layout = mesh ? mesh_layout_ : line_layout_;
  ci.renderPass = render_pass_;
  VkPipeline pipeline = VK_NULL_HANDLE;
  vk_check(vkCreateGraphicsPipelines(vk_.device(), VK_NULL_HANDLE, 1, &ci, nullptr, &pipeline),
           "vkCreateGraphicsPipelines");
  return pipeline;
}

std::uint32_t Renderer::upload(Buffer& buffer, std::uint32_t& capacity, std::span<const LineVertex> lines) {
  if (lines.empty()) return 0;
  if (lines.size() > capacity) {
    vk_.destroy(buffer);
    capacity = static_cast<std::uint32_t>(lines.size() + lines.size() / 2 + 64);
    buffer = vk_.create_buffer(sizeof(LineVertex) * capacity, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, true);
  }
  std::memcpy(buffer.mapped, lines.data(), lines.size_bytes());
  return static_cast<std::uint32_t>(lines.size());
}

void Renderer::record(VkCommandBuffer cmd, VkFramebuffer framebuffer, VkExtent2D extent, const DrawInputs& in) {
  const std::uint32_t depth_count = upload(depth_lines_, depth_capacity_, in.depth_lines);
  const std::uint32_t top_count = upload(top_lines_, top_capacity_, in.top_lines);
  const std::uint32_t overlay_count = upload(overlay_, overlay_capacity_, in.overlay);

  VkClearValue clears[2]{};
  clears[0].color = {{kClearColor[0], kClearColor[1], kClearColor[2], 1.0f}};
  clears[1].depthStencil = {1.0f, 0};
  VkRenderPassBeginInfo bi{};
  bi.sType = VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO;
  bi.renderPass = render_pass_;
  bi.framebuffer = framebuffer;
  bi.renderArea.extent = extent;
  bi.clearValueCount = 2;
  bi.pClearValues = clears;
  vkCmdBeginRenderPass(cmd, &bi, VK_SUBPASS_CONTENTS_INLINE);
  const VkViewport viewport{0, 0, static_cast<float>(extent.width), static_cast<float>(extent.height), 0, 1};
  const VkRect2D scissor{{0, 0}, extent};
  vkCmdSetViewport(cmd, 0, 1, &viewport);
  vkCmdSetScissor(cmd, 0, 1, &scissor);
  const VkDeviceSize zero = 0;

  // The offset goes into the transform; the eye moves the other way, so the
  // shading of each copy is that of the mesh seen from where it is.
  auto draw_mesh = [&](VkBuffer vertices, const Eigen::Vector3f& offset, const Eigen::Vector3f& color) {
    if (vertices == VK_NULL_HANDLE || index_count_ == 0) return;
    MeshPush push{};
    const Eigen::Matrix4f view_proj = in.view_proj * Eigen::Affine3f(Eigen::Translation3f(offset)).matrix();
    std::memcpy(push.view_proj, view_proj.data(), sizeof(push.view_proj));  // column-major, as GLSL
    const Eigen::Vector3f eye = in.eye - offset;
    for (int c = 0; c < 3; ++c) {
      push.eye[c] = eye[c];
      push.color[c] = color[c];
    }
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, mesh_pipeline_);
    vkCmdPushConstants(cmd, mesh_layout_, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(push),
                       &push);
    vkCmdBindVertexBuffers(cmd, 0, 1, &vertices, &zero);
    vkCmdBindIndexBuffer(cmd, indices_.buffer, 0, VK_INDEX_TYPE_UINT32);
    vkCmdDrawIndexed(cmd, index_count_, 1, 0, 0, 0);
  };
  draw_mesh(in.mesh_vertices, Eigen::Vector3f::Zero(), Eigen::Vector3f(kMeshColor[0], kMeshColor[1], kMeshColor[2]));
  for (const MeshDraw& m : in.extra_meshes) draw_mesh(m.vertices, m.offset, m.color);
  auto draw_lines = [&](VkPipeline pipeline, const Buffer& buffer, std::uint32_t count, const Eigen::Matrix4f& m) {
    if (count == 0) return;
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline);
    vkCmdPushConstants(cmd, line_layout_, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, 64, m.data());
    vkCmdBindVertexBuffers(cmd, 0, 1, &buffer.buffer, &zero);
    vkCmdDraw(cmd, count, 1, 0, 0);
  };
  draw_lines(line_pipeline_, depth_lines_, depth_count, in.view_proj);
  draw_lines(top_pipeline_, top_lines_, top_count, in.view_proj);
  draw_lines(overlay_pipeline_, overlay_, overlay_count, Eigen::Matrix4f::Identity());
  vkCmdEndRenderPass(cmd);
}

VkFramebuffer Renderer::create_framebuffer(VkImageView color, VkImageView depth, VkExtent2D extent) const {
  const VkImageView views[2] = {color, depth};
  VkFramebufferCreateInfo fi{};
  fi.sType = VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO;
  fi.renderPass = render_pass_;
  fi.attachmentCount = 2;
  fi.pAttachments = views;
  fi.width = extent.width;
  fi.height = extent.height;
  fi.layers = 1;
  VkFramebuffer framebuffer = VK_NULL_HANDLE;
  vk_check(vkCreateFramebuffer(vk_.device(), &fi, nullptr, &framebuffer), "vkCreateFramebuffer");
  return framebuffer;
}

}  // namespace shellik::demo

#include "headless.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

#include <nlohmann/json.hpp>

#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_image_write.h>

#include "renderer.h"
#include "side_by_side.h"
#include "upsampler.h"
#include "vk_context.h"
#include "vk_support.h"

namespace shellik::demo {
namespace {

// A colour + depth image pair with a framebuffer, and a host buffer the colour is copied into.
struct Offscreen {
  const VulkanContext& vk;
  VkExtent2D extent;
  Image color, depth;
  VkFramebuffer framebuffer = VK_NULL_HANDLE;
  Buffer pixels;

  Offscreen(const VulkanContext& context, const Renderer& renderer, VkFormat format, VkExtent2D size)
      : vk(context), extent(size) {
    color = vk.create_image(size.width, size.height, format,
                            VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT, VK_IMAGE_ASPECT_COLOR_BIT);
    depth = vk.create_image(size.width, size.height, renderer.depth_format(), VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT,
                            VK_IMAGE_ASPECT_DEPTH_BIT);
    framebuffer = renderer.create_framebuffer(color.view, depth.view, size);
    pixels = vk.create_buffer(VkDeviceSize{4} * size.width * size.height, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);
  }
  ~Offscreen() {
    vkDeviceWaitIdle(vk.device());
    if (framebuffer != VK_NULL_HANDLE) vkDestroyFramebuffer(vk.device(), framebuffer, nullptr);
    vk.destroy(color);
    vk.destroy(depth);
    vk.destroy(pixels);
  }
  Offscreen(const Offscreen&) = delete;
  Offscreen& operator=(const Offscreen&) = delete;

  // After the render pass (colour in TRANSFER_SRC_OPTIMAL): copy to the host buffer.
  void record_readback(VkCommandBuffer cmd) const {
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {extent.width, extent.height, 1};
    vkCmdCopyImageToBuffer(cmd, color.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, pixels.buffer, 1, &region);
    vk_support::record_transfer_to_host_barrier(cmd);
  }
};

bool all_finite(std::span<const RenderVertex> v) {
  for (const RenderVertex& r : v)
    for (int c = 0; c < 3; ++c)
      if (!std::isfinite(r.position[c]) || !std::isfinite(r.normal[c])) return false;
  return true;
}

// A non-finite error is written as -1 (JSON has no NaN or Inf), as foot_error is.
double finite_or(double x) { return std::isfinite(x) ? x : -1.0; }

nlohmann::json truth_json(const TruthFrameError& e) {
  return {{"frame", e.truth_frame},
          {"mean", finite_or(e.mean)},
          {"max", finite_or(e.max)},
          {"aligned_mean", finite_or(e.aligned_mean)},
          {"blend_mean", finite_or(e.blend_mean)},
          {"blend_max", finite_or(e.blend_max)},
          {"blend_aligned_mean", finite_or(e.blend_aligned_mean)}};
}

}  // namespace

int run_headless(Player& player, const HeadlessOptions& options, std::vector<std::vector<RenderVertex>>* played) {
  try {
    if (!options.out_dir.empty()) {
      std::error_code ec;
      std::filesystem::create_directories(options.out_dir, ec);
      if (ec) {
        std::fprintf(stderr, "shellik-demo: cannot create %s: %s\n", options.out_dir.c_str(), ec.message().c_str());
        return 1;
      }
    }
    VulkanContext vk;
    vk.create_instance({}, options.validation);
    vk.create_device(VK_NULL_HANDLE);
    Upsampler upsampler(vk, player, options.cpu_upsample);
    const VkFormat format = VK_FORMAT_R8G8B8A8_UNORM;
    Renderer renderer(vk, player.asset(), format, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL);
    Offscreen target(vk, renderer, format, {options.width, options.height});
    Scene scene(player);
    const float aspect = static_cast<float>(options.width) / static_cast<float>(options.height);
    std::unique_ptr<SideBySide> side;
    if (options.side_by_side && options.truth != nullptr)
      side = std::make_unique<SideBySide>(vk, player, OrbitCamera::framing(player), aspect);
    const OrbitCamera camera = side ? side->camera() : OrbitCamera::framing(player);

    VkCommandBuffer cmd = vk.allocate_command_buffer();
    VkFenceCreateInfo fi{};
    fi.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO;
    VkFence fence = VK_NULL_HANDLE;
    vk_check(vkCreateFence(vk.device(), &fi, nullptr, &fence), "vkCreateFence");
    struct FenceGuard {
      VkDevice d;
      VkFence f;
      ~FenceGuard() { vkDestroyFence(d, f, nullptr); }
    } guard{vk.device(), fence};
    auto submit_and_wait = [&] {
      vk_check(vkEndCommandBuffer(cmd), "vkEndCommandBuffer");
      VkSubmitInfo si{};
      si.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO;
      si.commandBufferCount = 1;
      si.pCommandBuffers = &cmd;
      vk_check(vkQueueSubmit(vk.queue(), 1, &si, fence), "vkQueueSubmit");
      vk_check(vkWaitForFences(vk.device(), 1, &fence, VK_TRUE, UINT64_MAX), "vkWaitForFences");
      vk_check(vkResetFences(vk.device(), 1, &fence), "vkResetFences");
    };
    auto begin = [&] {
      vk_check(vkResetCommandBuffer(cmd, 0), "vkResetCommandBuffer");
      VkCommandBufferBeginInfo bi{};
      bi.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO;
      bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
      vk_check(vkBeginCommandBuffer(cmd, &bi), "vkBeginCommandBuffer");
    };

    const double diag = player.asset().bbox_diagonal();
    nlohmann::json report = nlohmann::json::object();
    report["asset_bbox_diagonal"] = diag;
    report["render_vertices"] = player.asset().render_vertex_count();
    report["upsampler"] = options.cpu_upsample ? "cpu" : "gpu";
    report["device"] = vk.properties().deviceName;
    nlohmann::json& rows = report["frames"] = nlohmann::json::array();
    std::vector<LineVertex> depth_lines, top_lines, overlay;
    std::vector<Float3> truth_positions;  // the pass's output, measured against --truth
    double last_gpu_ms = 0;  // the HUD shows the previous frame's pass (this one's is not measured yet)
    double worst = 0;
    bool any_nan = false;
    double sum_solve = 0, sum_frames = 0, sum_gpu = 0, sum_upsample = 0;
    if (!options.quiet)
      std::printf("frame   t (s)   iters  foot err (render)  rel. to diag  solve ms  frames ms  %s ms\n",
                  options.cpu_upsample ? "CPU upsample" : "GPU pass");
    for (int f = 0; f < options.frames; ++f) {
      const double t = f / options.fps;
      if (std::string e = player.step(t); !e.empty()) {
        std::fprintf(stderr, "shellik-demo: %s\n", e.c_str());
        return 1;
      }
      if (std::string e = upsampler.update(player); !e.empty()) {
        std::fprintf(stderr, "shellik-demo: %s\n", e.c_str());
        return 1;
      }
      if (options.truth != nullptr) options.truth->prepare(player, t);
      if (side) side->update(options.truth->truth_pose(), options.truth->blend_pose());
      scene.build(player, options.toggles, &depth_lines, &top_lines);
      begin();
      upsampler.record(cmd);
      upsampler.record_readback(cmd);
      TruthFrameError truth_error;
      if (options.truth != nullptr) {
        // The HUD drawn into this frame shows this frame's error: the pass's
        // output is read back and measured before the draw is recorded (the
        // pass's barrier still orders the draw, later in submission order).
        submit_and_wait();
        truth_positions.resize(upsampler.vertices().size());
        for (std::size_t v = 0; v < truth_positions.size(); ++v) {
          const RenderVertex& r = upsampler.vertices()[v];
          truth_positions[v] = {r.position[0], r.position[1], r.position[2]};
        }
        truth_error = options.truth->measure(truth_positions);
        begin();
      }
      DrawInputs in;
      in.mesh_vertices = upsampler.vertex_buffer();
      if (side) in.extra_meshes = side->meshes();
      in.view_proj = camera.view_proj(aspect);
      in.eye = camera.eye();
      in.depth_lines = depth_lines;
      in.top_lines = top_lines;
      if (options.hud) {
        HudInfo hud;
        hud.upsample_ms = options.cpu_upsample ? player.stats().upsample_ms : last_gpu_ms;
        hud.cpu = options.cpu_upsample;
        if (options.truth != nullptr) hud.truth = &truth_error;
        build_hud(player, hud, target.extent, &overlay);
      } else {
        overlay.clear();
      }
      if (side) side->add_labels(in.view_proj, target.extent, &overlay);
      in.overlay = overlay;
      renderer.record(cmd, target.framebuffer, target.extent, in);
      target.record_readback(cmd);
      submit_and_wait();

      const std::span<const RenderVertex> vertices = upsampler.vertices();
      std::vector<Float3> frame_positions(vertices.size());
      for (std::size_t v = 0; v < vertices.size(); ++v)
        frame_positions[v] = {vertices[v].position[0], vertices[v].position[1], vertices[v].position[2]};
      const bool finite = all_finite(vertices);
      any_nan = any_nan || !finite;
      const double error = player.render_handle_error(frame_positions);
      worst = std::max(worst, error);
      const FrameStats& st = player.stats();
      const double gpu_ms = upsampler.gpu_ms();
      last_gpu_ms = gpu_ms;
      sum_solve += st.solve_ms;
      sum_frames += st.frames_ms;
      sum_gpu += gpu_ms;
      sum_upsample += st.upsample_ms;
      if (!options.quiet)
        std::printf("%5d  %6.3f  %5d   %15.3e  %12.2e  %8.3f  %9.3f  %8.3f%s%s\n", f, t, st.iterations, error,
                    error / diag, st.solve_ms, st.frames_ms, options.cpu_upsample ? st.upsample_ms : gpu_ms,
                    finite ? "" : "  NaN!", options.truth != nullptr ? ("  " + truth_text(truth_error)).c_str() : "");
      nlohmann::json row;
      row["frame"] = f;
      row["t"] = t;
      row["iterations"] = st.iterations;
      row["converged"] = st.converged;
      row["foot_error"] = std::isfinite(error) ? error : -1.0;
      row["coarse_error"] = st.coarse_error;
      row["finite"] = finite;
      row["solve_ms"] = st.solve_ms;
      row["frames_ms"] = st.frames_ms;
      row["gpu_ms"] = gpu_ms;
      row["cpu_upsample_ms"] = st.upsample_ms;
      row["alpha"] = std::vector<double>(player.instance().alpha().begin(), player.instance().alpha().end());
      if (const std::int32_t regions = player.instance().region_count(); regions > 1) {
        // Per region (issue 31): one array of example weights per region.
        const auto a = player.instance().region_alpha();
        const std::size_t k = a.size() / static_cast<std::size_t>(regions);
        std::vector<std::vector<double>> per_region;
        for (std::size_t r = 0; r < static_cast<std::size_t>(regions); ++r)
          per_region.emplace_back(a.begin() + static_cast<std::ptrdiff_t>(r * k), a.begin() + static_cast<std::ptrdiff_t>((r + 1) * k));
        row["region_alpha"] = per_region;
      }
      row["energy"] = st.energy;
      row["inertia_energy"] = st.inertia_energy;
      row["blend_energy"] = st.blend_energy;
      row["restarted"] = st.restarted;
      row["far_above_blend"] = st.far_above_blend;
      row["reference_energy"] = st.reference_energy;
      row["far_above_reference"] = st.far_above_reference;
      row["took_shadow"] = st.took_shadow;
      if (options.truth != nullptr) row["truth"] = truth_json(truth_error);
      rows.push_back(row);

      if (!options.out_dir.empty()) {
        char name[64];
        std::snprintf(name, sizeof(name), "frame_%04d.png", f);
        const std::string path = (std::filesystem::path(options.out_dir) / name).string();
        if (!stbi_write_png(path.c_str(), static_cast<int>(options.width), static_cast<int>(options.height), 4,
                            target.pixels.mapped, static_cast<int>(4 * options.width))) {
          std::fprintf(stderr, "shellik-demo: cannot write %s\n", path.c_str());
          return 1;
        }
      }
      if (played != nullptr) played->emplace_back(vertices.begin(), vertices.end());
    }
    vkFreeCommandBuffers(vk.device(), vk.command_pool(), 1, &cmd);
    const double n = std::max(1, options.frames);
    std::printf("%d frames on %s (%s upsampling): worst foot error %.3e (%.2e of the bbox diagonal)%s\n",
                options.frames, vk.properties().deviceName, options.cpu_upsample ? "CPU" : "GPU", worst, worst / diag,
                any_nan ? ", NON-FINITE VERTICES" : "");
    std::printf("mean per frame: solve %.3f ms, frames %.3f ms, %s %.3f ms\n", sum_solve / n, sum_frames / n,
                options.cpu_upsample ? "CPU upsample" : "GPU pass", (options.cpu_upsample ? sum_upsample : sum_gpu) / n);
    report["worst_foot_error"] = worst;
    report["all_finite"] = !any_nan;
    if (options.truth != nullptr) {
      const Truth& truth = *options.truth;
      const TruthSummary& sum = truth.summary();
      std::printf("%s\n", sum.line().c_str());
      report["truth"] = {{"path", truth.source().path},
                         {"clip", truth.source().clip},
                         {"truth_frames", truth.frame_count()},
                         {"frames", sum.frames},
                         {"mean", finite_or(sum.mean)},
                         {"max", finite_or(sum.max)},
                         {"aligned_mean", finite_or(sum.aligned_mean)},
                         {"blend_mean", finite_or(sum.blend_mean)},
                         {"blend_max", finite_or(sum.blend_max)},
                         {"blend_aligned_mean", finite_or(sum.blend_aligned_mean)}};
    }
    if (!options.report_path.empty()) {
      std::ofstream out(options.report_path);
      out << report.dump(1) << "\n";
      if (!out) {
        std::fprintf(stderr, "shellik-demo: cannot write %s\n", options.report_path.c_str());
        return 1;
      }
    }
    if (!options.out_dir.empty()) std::printf("wrote %d PNG frames to %s\n", options.frames, options.out_dir.c_str());
    return any_nan ? 1 : 0;
  } catch (const VulkanError& e) {
    std::fprintf(stderr, "shellik-demo: Vulkan: %s\n", e.what());
    return 1;
  }
}

}  // namespace shellik::demo

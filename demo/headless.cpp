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

// One command buffer and its fence: record, submit, wait.
class Submitter {
 public:
  explicit Submitter(const VulkanContext& vk) : vk_(vk), cmd_(vk.allocate_command_buffer()) {
    VkFenceCreateInfo fi{};
    fi.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO;
    vk_check(vkCreateFence(vk_.device(), &fi, nullptr, &fence_), "vkCreateFence");
  }
  ~Submitter() {
    vkDestroyFence(vk_.device(), fence_, nullptr);
    vkFreeCommandBuffers(vk_.device(), vk_.command_pool(), 1, &cmd_);
  }
  Submitter(const Submitter&) = delete;
  Submitter& operator=(const Submitter&) = delete;
  VkCommandBuffer cmd() const { return cmd_; }
  void begin() {
    vk_check(vkResetCommandBuffer(cmd_, 0), "vkResetCommandBuffer");
    VkCommandBufferBeginInfo bi{};
    bi.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO;
    bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    vk_check(vkBeginCommandBuffer(cmd_, &bi), "vkBeginCommandBuffer");
  }
  void submit_and_wait() {
    vk_check(vkEndCommandBuffer(cmd_), "vkEndCommandBuffer");
    VkSubmitInfo si{};
    si.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO;
    si.commandBufferCount = 1;
    si.pCommandBuffers = &cmd_;
    vk_check(vkQueueSubmit(vk_.queue(), 1, &si, fence_), "vkQueueSubmit");
    vk_check(vkWaitForFences(vk_.device(), 1, &fence_, VK_TRUE, UINT64_MAX), "vkWaitForFences");
    vk_check(vkResetFences(vk_.device(), 1, &fence_), "vkResetFences");
  }

 private:
  const VulkanContext& vk_;
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
};

// Everything the frames share: the device, the pass, the renderer, the
// offscreen target, the scene's lines, the camera.
struct Stage {
  VulkanContext vk;
  std::unique_ptr<Upsampler> upsampler;
  std::unique_ptr<Renderer> renderer;
  std::unique_ptr<Offscreen> target;
  std::unique_ptr<Scene> scene;
  std::unique_ptr<SideBySide> side;
  std::unique_ptr<Submitter> submit;
  OrbitCamera camera;
  float aspect = 1;
  std::vector<LineVertex> depth_lines, top_lines, overlay;
};

void make_stage(Player& player, const HeadlessOptions& options, Stage* st) {
  st->vk.create_instance({}, options.validation);
  st->vk.create_device(VK_NULL_HANDLE);
  st->upsampler = std::make_unique<Upsampler>(st->vk, player, options.cpu_upsample);
  const VkFormat format = VK_FORMAT_R8G8B8A8_UNORM;
  st->renderer = std::make_unique<Renderer>(st->vk, player.asset(), format, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL);
  st->target = std::make_unique<Offscreen>(st->vk, *st->renderer, format, VkExtent2D{options.width, options.height});
  st->scene = std::make_unique<Scene>(player);
  st->aspect = static_cast<float>(options.width) / static_cast<float>(options.height);
  if (options.side_by_side && options.truth != nullptr)
    st->side = std::make_unique<SideBySide>(st->vk, player, OrbitCamera::framing(player), st->aspect);
  st->camera = st->side ? st->side->camera() : OrbitCamera::framing(player);
  st->submit = std::make_unique<Submitter>(st->vk);
}

// This frame's error against --truth. The HUD drawn into the frame shows
// it: the pass's output is read back and measured before the draw is
// recorded (the pass's barrier still orders the draw, later in submission
// order).
TruthFrameError measure_truth(Stage& st, Truth& truth) {
  st.submit->submit_and_wait();
  const std::span<const RenderVertex> vertices = st.upsampler->vertices();
  std::vector<Float3> positions(vertices.size());
  for (std::size_t v = 0; v < positions.size(); ++v)
    positions[v] = {vertices[v].position[0], vertices[v].position[1], vertices[v].position[2]};
  const TruthFrameError error = truth.measure(positions);
  st.submit->begin();
  return error;
}

// The draw of one frame (mesh, lines, HUD, labels) and the colour's readback.
void record_draw(Stage& st, const Player& player, const HeadlessOptions& options, double hud_upsample_ms,
                 const TruthFrameError* truth_error) {
  DrawInputs in;
  in.mesh_vertices = st.upsampler->vertex_buffer();
  if (st.side) in.extra_meshes = st.side->meshes();
  in.view_proj = st.camera.view_proj(st.aspect);
  in.eye = st.camera.eye();
  in.depth_lines = st.depth_lines;
  in.top_lines = st.top_lines;
  if (options.hud) {
    HudInfo hud;
    hud.upsample_ms = hud_upsample_ms;
    hud.cpu = options.cpu_upsample;
    hud.truth = truth_error;
    build_hud(player, hud, st.target->extent, &st.overlay);
  } else {
    st.overlay.clear();
  }
  if (st.side) st.side->add_labels(in.view_proj, st.target->extent, &st.overlay);
  in.overlay = st.overlay;
  st.renderer->record(st.submit->cmd(), st.target->framebuffer, st.target->extent, in);
  st.target->record_readback(st.submit->cmd());
}

// What every frame adds up to, for the summary lines and the report.
struct Totals {
  double worst = 0;
  bool any_nan = false;
  double solve = 0, frames = 0, gpu = 0, upsample = 0;
};

// The report's row of frame f.
nlohmann::json frame_row(int f, double t, const Player& player, double error, bool finite, double gpu_ms,
                         const TruthFrameError* truth_error) {
  const FrameStats& st = player.stats();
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
    // One array of example weights per region.
    const auto a = player.instance().region_alpha();
    const std::size_t k = a.size() / static_cast<std::size_t>(regions);
    std::vector<std::vector<double>> per_region;
    for (std::size_t r = 0; r < static_cast<std::size_t>(regions); ++r)
      per_region.emplace_back(a.begin() + static_cast<std::ptrdiff_t>(r * k),
                              a.begin() + static_cast<std::ptrdiff_t>((r + 1) * k));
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
  if (truth_error != nullptr) row["truth"] = truth_json(*truth_error);
  return row;
}

// The frame just drawn, measured: its foot error and finiteness into the
// totals and a stdout line; returns its report row.
nlohmann::json account_frame(const Stage& st, const Player& player, const HeadlessOptions& options, int f, double t,
                             const TruthFrameError* truth_error, Totals* totals) {
  const std::span<const RenderVertex> vertices = st.upsampler->vertices();
  std::vector<Float3> positions(vertices.size());
  for (std::size_t v = 0; v < vertices.size(); ++v)
    positions[v] = {vertices[v].position[0], vertices[v].position[1], vertices[v].position[2]};
  const bool finite = all_finite(vertices);
  totals->any_nan = totals->any_nan || !finite;
  const double error = player.render_handle_error(positions);
  totals->worst = std::max(totals->worst, error);
  const FrameStats& s = player.stats();
  const double gpu_ms = st.upsampler->gpu_ms();
  totals->solve += s.solve_ms;
  totals->frames += s.frames_ms;
  totals->gpu += gpu_ms;
  totals->upsample += s.upsample_ms;
  const double diag = player.asset().bbox_diagonal();
  if (!options.quiet)
    std::printf("%5d  %6.3f  %5d   %15.3e  %12.2e  %8.3f  %9.3f  %8.3f%s%s\n", f, t, s.iterations, error,
                error / diag, s.solve_ms, s.frames_ms, options.cpu_upsample ? s.upsample_ms : gpu_ms,
                finite ? "" : "  NaN!", truth_error != nullptr ? ("  " + truth_text(*truth_error)).c_str() : "");
  return frame_row(f, t, player, error, finite, gpu_ms, truth_error);
}

bool write_png(const HeadlessOptions& options, int f, const Offscreen& target) {
  char name[64];
  std::snprintf(name, sizeof(name), "frame_%04d.png", f);
  const std::string path = (std::filesystem::path(options.out_dir) / name).string();
  if (stbi_write_png(path.c_str(), static_cast<int>(options.width), static_cast<int>(options.height), 4,
                     target.pixels.mapped, static_cast<int>(4 * options.width)))
    return true;
  std::fprintf(stderr, "shellik-demo: cannot write %s\n", path.c_str());
  return false;
}

// The summary lines, and the report's totals and truth summary.
void summarise(const Stage& st, const Player& player, const HeadlessOptions& options, const Totals& totals,
               nlohmann::json* report) {
  const double n = std::max(1, options.frames), diag = player.asset().bbox_diagonal();
  std::printf("%d frames on %s (%s upsampling): worst foot error %.3e (%.2e of the bbox diagonal)%s\n",
              options.frames, st.vk.properties().deviceName, options.cpu_upsample ? "CPU" : "GPU", totals.worst,
              totals.worst / diag, totals.any_nan ? ", NON-FINITE VERTICES" : "");
  std::printf("mean per frame: solve %.3f ms, frames %.3f ms, %s %.3f ms\n", totals.solve / n, totals.frames / n,
              options.cpu_upsample ? "CPU upsample" : "GPU pass",
              (options.cpu_upsample ? totals.upsample : totals.gpu) / n);
  (*report)["worst_foot_error"] = totals.worst;
  (*report)["all_finite"] = !totals.any_nan;
  if (options.truth == nullptr) return;
  const Truth& truth = *options.truth;
  const TruthSummary& sum = truth.summary();
  std::printf("%s\n", sum.line().c_str());
  (*report)["truth"] = {{"path", truth.source().path},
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

bool fail(const std::string& message) {
  std::fprintf(stderr, "shellik-demo: %s\n", message.c_str());
  return false;
}

// One frame: solve, upsample, (measure against the truth,) draw, read back,
// account, write its PNG. False after printing the error.
bool play_frame(Stage& st, Player& player, const HeadlessOptions& options, int f, double* last_gpu_ms,
                Totals* totals, nlohmann::json* rows, std::vector<std::vector<RenderVertex>>* played) {
  const double t = f / options.fps;
  if (std::string e = player.step(t); !e.empty()) return fail(e);
  if (std::string e = st.upsampler->update(player); !e.empty()) return fail(e);
  if (options.truth != nullptr) options.truth->prepare(player, t);
  if (st.side) st.side->update(options.truth->truth_pose(), options.truth->blend_pose());
  st.scene->build(player, options.toggles, &st.depth_lines, &st.top_lines);
  st.submit->begin();
  st.upsampler->record(st.submit->cmd());
  st.upsampler->record_readback(st.submit->cmd());
  TruthFrameError truth_error;
  if (options.truth != nullptr) truth_error = measure_truth(st, *options.truth);
  // The HUD shows the previous frame's pass (this one's is not measured yet).
  record_draw(st, player, options, options.cpu_upsample ? player.stats().upsample_ms : *last_gpu_ms,
              options.truth != nullptr ? &truth_error : nullptr);
  st.submit->submit_and_wait();
  rows->push_back(account_frame(st, player, options, f, t, options.truth != nullptr ? &truth_error : nullptr, totals));
  *last_gpu_ms = st.upsampler->gpu_ms();
  if (!options.out_dir.empty() && !write_png(options, f, *st.target)) return false;
  if (played != nullptr) played->emplace_back(st.upsampler->vertices().begin(), st.upsampler->vertices().end());
  return true;
}

}  // namespace

// The player's loop: the stage once, then every frame, then the summary and
// the report.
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
    Stage st;
    make_stage(player, options, &st);
    nlohmann::json report = nlohmann::json::object();
    report["asset_bbox_diagonal"] = player.asset().bbox_diagonal();
    report["render_vertices"] = player.asset().render_vertex_count();
    report["upsampler"] = options.cpu_upsample ? "cpu" : "gpu";
    report["device"] = st.vk.properties().deviceName;
    nlohmann::json& rows = report["frames"] = nlohmann::json::array();
    if (!options.quiet)
      std::printf("frame   t (s)   iters  foot err (render)  rel. to diag  solve ms  frames ms  %s ms\n",
                  options.cpu_upsample ? "CPU upsample" : "GPU pass");
    Totals totals;
    double last_gpu_ms = 0;
    for (int f = 0; f < options.frames; ++f)
      if (!play_frame(st, player, options, f, &last_gpu_ms, &totals, &rows, played)) return 1;
    summarise(st, player, options, totals, &report);
    if (!options.report_path.empty()) {
      std::ofstream out(options.report_path);
      out << report.dump(1) << "\n";
      if (!out) {
        std::fprintf(stderr, "shellik-demo: cannot write %s\n", options.report_path.c_str());
        return 1;
      }
    }
    if (!options.out_dir.empty()) std::printf("wrote %d PNG frames to %s\n", options.frames, options.out_dir.c_str());
    return totals.any_nan ? 1 : 0;
  } catch (const VulkanError& e) {
    std::fprintf(stderr, "shellik-demo: Vulkan: %s\n", e.what());
    return 1;
  }
}

}  // namespace shellik::demo

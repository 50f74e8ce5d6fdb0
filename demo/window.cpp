#include "window.h"

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "renderer.h"
#include "upsampler.h"
#include "vk_context.h"

namespace shellik::demo {
namespace {

// What the input callbacks change.
struct Controls {
  OrbitCamera camera;
  ViewToggles toggles;
  bool paused = false, step = false, restart = false;
  double speed = 1.0;
  int button = -1;  // the mouse button held, or -1
  double last_x = 0, last_y = 0;
};

void on_key(GLFWwindow* window, int key, int /*scancode*/, int action, int mods) {
  if (action != GLFW_PRESS && action != GLFW_REPEAT) return;
  auto* c = static_cast<Controls*>(glfwGetWindowUserPointer(window));
  switch (key) {
    case GLFW_KEY_SPACE: c->paused = !c->paused; break;
    case GLFW_KEY_RIGHT: c->paused = true; c->step = true; break;
    case GLFW_KEY_KP_ADD:
    case GLFW_KEY_EQUAL: c->speed = std::min(8.0, c->speed * 1.25); break;  // '+' is shift+'=' on most layouts
    case GLFW_KEY_KP_SUBTRACT:
    case GLFW_KEY_MINUS: c->speed = std::max(1.0 / 16, c->speed / 1.25); break;
    case GLFW_KEY_C: c->toggles.coarse = !c->toggles.coarse; break;
    case GLFW_KEY_H: c->toggles.handles = !c->toggles.handles; break;
    case GLFW_KEY_G: c->toggles.grid = !c->toggles.grid; break;
    case GLFW_KEY_R: c->restart = true; break;
    case GLFW_KEY_ESCAPE:
    case GLFW_KEY_Q: glfwSetWindowShouldClose(window, GLFW_TRUE); break;
    default: break;
  }
  (void)mods;
}

void on_button(GLFWwindow* window, int button, int action, int /*mods*/) {
  auto* c = static_cast<Controls*>(glfwGetWindowUserPointer(window));
  if (action == GLFW_PRESS) {
    c->button = button;
    glfwGetCursorPos(window, &c->last_x, &c->last_y);
  } else if (button == c->button) {
    c->button = -1;
  }
}

void on_cursor(GLFWwindow* window, double x, double y) {
  auto* c = static_cast<Controls*>(glfwGetWindowUserPointer(window));
  const auto dx = static_cast<float>(x - c->last_x), dy = static_cast<float>(y - c->last_y);
  c->last_x = x;
  c->last_y = y;
  OrbitCamera& cam = c->camera;
  if (c->button == GLFW_MOUSE_BUTTON_LEFT) {
    cam.yaw -= 0.008f * dx;
    cam.pitch = std::clamp(cam.pitch + 0.008f * dy, -1.5f, 1.5f);
  } else if (c->button == GLFW_MOUSE_BUTTON_RIGHT) {
    cam.distance *= std::exp(0.005f * dy);
  } else if (c->button == GLFW_MOUSE_BUTTON_MIDDLE) {
    const Eigen::Vector3f forward = (cam.target - cam.eye()).normalized();
    const Eigen::Vector3f right = forward.cross(Eigen::Vector3f::UnitY()).normalized();
    const Eigen::Vector3f up = right.cross(forward);
    cam.target += 0.0015f * cam.distance * (-dx * right + dy * up);
  }
}

void on_scroll(GLFWwindow* window, double /*dx*/, double dy) {
  auto* c = static_cast<Controls*>(glfwGetWindowUserPointer(window));
  c->camera.distance *= std::exp(-0.1f * static_cast<float>(dy));
}

// The swapchain and what hangs off its images.
struct Swapchain {
  const VulkanContext& vk;
  VkSwapchainKHR swapchain = VK_NULL_HANDLE;
  VkExtent2D extent{};
  std::vector<VkImage> images;
  std::vector<VkImageView> views;
  std::vector<VkFramebuffer> framebuffers;
  std::vector<VkSemaphore> rendered;  // per image: rendering done, present may start
  Image depth;

  explicit Swapchain(const VulkanContext& context) : vk(context) {}
  ~Swapchain() { destroy(); }
  Swapchain(const Swapchain&) = delete;
  Swapchain& operator=(const Swapchain&) = delete;

  void destroy() {
    const VkDevice d = vk.device();
    vkDeviceWaitIdle(d);
    for (VkFramebuffer f : framebuffers) vkDestroyFramebuffer(d, f, nullptr);
    for (VkImageView v : views) vkDestroyImageView(d, v, nullptr);
    for (VkSemaphore s : rendered) vkDestroySemaphore(d, s, nullptr);
    framebuffers.clear();
    views.clear();
    rendered.clear();
    images.clear();
    vk.destroy(depth);
    if (swapchain != VK_NULL_HANDLE) vkDestroySwapchainKHR(d, swapchain, nullptr);
    swapchain = VK_NULL_HANDLE;
  }

  void create(VkSurfaceKHR surface, VkSurfaceFormatKHR format, const Renderer& renderer, VkExtent2D wanted) {
    destroy();
    VkSurfaceCapabilitiesKHR caps;
    vk_check(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(vk.physical_device(), surface, &caps),
             "vkGetPhysicalDeviceSurfaceCapabilitiesKHR");
    extent = caps.currentExtent;
    if (extent.width == 0xFFFFFFFFu) {
      extent.width = std::clamp(wanted.width, caps.minImageExtent.width, caps.maxImageExtent.width);
      extent.height = std::clamp(wanted.height, caps.minImageExtent.height, caps.maxImageExtent.height);
    }
    std::uint32_t count = caps.minImageCount + 1;
    if (caps.maxImageCount > 0) count = std::min(count, caps.maxImageCount);
    VkSwapchainCreateInfoKHR ci{};
    ci.sType = VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR;
    ci.surface = surface;
    ci.minImageCount = count;
    ci.imageFormat = format.format;
    ci.imageColorSpace = format.colorSpace;
    ci.imageExtent = extent;
    ci.imageArrayLayers = 1;
    ci.imageUsage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT;
    ci.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
    ci.preTransform = caps.currentTransform;
    ci.compositeAlpha = (caps.supportedCompositeAlpha & VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR)
                            ? VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR
                            : static_cast<VkCompositeAlphaFlagBitsKHR>(caps.supportedCompositeAlpha &
                                                                        (~caps.supportedCompositeAlpha + 1));
    ci.presentMode = VK_PRESENT_MODE_FIFO_KHR;  // always available; paces the loop to the display
    ci.clipped = VK_TRUE;
    vk_check(vkCreateSwapchainKHR(vk.device(), &ci, nullptr, &swapchain), "vkCreateSwapchainKHR");
    vkGetSwapchainImagesKHR(vk.device(), swapchain, &count, nullptr);
    images.resize(count);
    vkGetSwapchainImagesKHR(vk.device(), swapchain, &count, images.data());
    depth = vk.create_image(extent.width, extent.height, renderer.depth_format(),
                            VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT, VK_IMAGE_ASPECT_DEPTH_BIT);
    for (VkImage image : images) {
      VkImageViewCreateInfo vi{};
      vi.sType = VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO;
      vi.image = image;
      vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
      vi.format = format.format;
      vi.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
      VkImageView view = VK_NULL_HANDLE;
      vk_check(vkCreateImageView(vk.device(), &vi, nullptr, &view), "vkCreateImageView");
      views.push_back(view);
      framebuffers.push_back(renderer.create_framebuffer(view, depth.view, extent));
      VkSemaphoreCreateInfo si{};
      si.sType = VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO;
      VkSemaphore s = VK_NULL_HANDLE;
      vk_check(vkCreateSemaphore(vk.device(), &si, nullptr, &s), "vkCreateSemaphore");
      rendered.push_back(s);
    }
  }
};

VkSurfaceFormatKHR pick_format(const VulkanContext& vk, VkSurfaceKHR surface) {
  std::uint32_t count = 0;
  vkGetPhysicalDeviceSurfaceFormatsKHR(vk.physical_device(), surface, &count, nullptr);
  std::vector<VkSurfaceFormatKHR> formats(count);
  vkGetPhysicalDeviceSurfaceFormatsKHR(vk.physical_device(), surface, &count, formats.data());
  if (formats.empty()) throw VulkanError("the window surface offers no formats");
  // UNORM: the shaders gamma-encode themselves (as for the headless PNGs).
  for (const VkSurfaceFormatKHR& f : formats)
    if ((f.format == VK_FORMAT_B8G8R8A8_UNORM || f.format == VK_FORMAT_R8G8B8A8_UNORM) &&
        f.colorSpace == VK_COLOR_SPACE_SRGB_NONLINEAR_KHR)
      return f;
  return formats[0];
}

int run(Player& player, const WindowOptions& options) {
  if (!glfwInit()) {
    std::fprintf(stderr, "shellik-demo: cannot open a window (no display?); use --headless --frames N --out DIR\n");
    return 1;
  }
  struct GlfwGuard {
    GLFWwindow* window = nullptr;
    ~GlfwGuard() {
      if (window != nullptr) glfwDestroyWindow(window);
      glfwTerminate();
    }
  } glfw;
  if (!glfwVulkanSupported()) {
    std::fprintf(stderr, "shellik-demo: GLFW found no Vulkan loader\n");
    return 1;
  }
  glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
  glfw.window = glfwCreateWindow(static_cast<int>(options.width), static_cast<int>(options.height), "shellik-demo",
                                 nullptr, nullptr);
  if (glfw.window == nullptr) {
    std::fprintf(stderr, "shellik-demo: glfwCreateWindow failed (no display?); use --headless\n");
    return 1;
  }
  Controls controls;
  controls.camera = OrbitCamera::framing(player);
  controls.toggles = options.toggles;
  glfwSetWindowUserPointer(glfw.window, &controls);
  glfwSetKeyCallback(glfw.window, on_key);
  glfwSetMouseButtonCallback(glfw.window, on_button);
  glfwSetCursorPosCallback(glfw.window, on_cursor);
  glfwSetScrollCallback(glfw.window, on_scroll);

  std::uint32_t ext_count = 0;
  const char** ext = glfwGetRequiredInstanceExtensions(&ext_count);
  VulkanContext vk;
  vk.create_instance(std::vector<const char*>(ext, ext + ext_count), options.validation);
  VkSurfaceKHR surface = VK_NULL_HANDLE;
  vk_check(glfwCreateWindowSurface(vk.instance(), glfw.window, nullptr, &surface), "glfwCreateWindowSurface");
  struct SurfaceGuard {
    VkInstance i;
    VkSurfaceKHR s;
    ~SurfaceGuard() { vkDestroySurfaceKHR(i, s, nullptr); }
  } surface_guard{vk.instance(), surface};
  vk.create_device(surface);

  const VkSurfaceFormatKHR format = pick_format(vk, surface);
  Upsampler upsampler(vk, player, options.cpu_upsample);
  Renderer renderer(vk, player.asset(), format.format, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR);
  Scene scene(player);
  Swapchain swapchain(vk);
  swapchain.create(surface, format, renderer, {options.width, options.height});

  VkCommandBuffer cmd = vk.allocate_command_buffer();
  VkSemaphoreCreateInfo si{};
  si.sType = VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO;
  VkFenceCreateInfo fi{};
  fi.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO;
  fi.flags = VK_FENCE_CREATE_SIGNALED_BIT;
  struct Sync {
    VkDevice d;
    VkSemaphore acquired = VK_NULL_HANDLE;
    VkFence fence = VK_NULL_HANDLE;
    ~Sync() {
      vkDeviceWaitIdle(d);
      vkDestroySemaphore(d, acquired, nullptr);
      vkDestroyFence(d, fence, nullptr);
    }
  } sync{vk.device()};
  vk_check(vkCreateSemaphore(vk.device(), &si, nullptr, &sync.acquired), "vkCreateSemaphore");
  vk_check(vkCreateFence(vk.device(), &fi, nullptr, &sync.fence), "vkCreateFence");

  std::vector<LineVertex> depth_lines, top_lines, overlay;
  double track_time = 0;
  bool first = true, submitted = false;
  double gpu_ms = 0;
  int frame = 0;
  auto last_print = std::chrono::steady_clock::now();
  double acc_solve = 0, acc_frames = 0, acc_gpu = 0;
  int acc_count = 0;
  TruthFrameError truth_error;
  while (!glfwWindowShouldClose(glfw.window)) {
    glfwPollEvents();
    if (options.frames > 0 && frame >= options.frames) break;
    int fb_w = 0, fb_h = 0;
    glfwGetFramebufferSize(glfw.window, &fb_w, &fb_h);
    if (fb_w == 0 || fb_h == 0) {
      glfwWaitEvents();
      continue;
    }
    if (controls.restart) {
      controls.restart = false;
      track_time = 0;
      first = true;
    }
    if (first || !controls.paused || controls.step) {
      if (!first) track_time += controls.speed / options.fps;
      first = false;
      controls.step = false;
      if (std::string e = player.step(track_time); !e.empty()) {
        std::fprintf(stderr, "shellik-demo: %s\n", e.c_str());
        return 1;
      }
      if (options.truth != nullptr) {
        // The window does not read the GPU pass back: the CPU upsampler
        // gives the same mesh, here, for the step just taken.
        options.truth->prepare(player, track_time);
        truth_error = options.truth->measure(player);
      }
    }
    vk_check(vkWaitForFences(vk.device(), 1, &sync.fence, VK_TRUE, UINT64_MAX), "vkWaitForFences");
    if (submitted) gpu_ms = upsampler.gpu_ms();  // the previous frame's pass
    std::uint32_t image = 0;
    VkResult r = vkAcquireNextImageKHR(vk.device(), swapchain.swapchain, UINT64_MAX, sync.acquired, VK_NULL_HANDLE,
                                       &image);
    if (r == VK_ERROR_OUT_OF_DATE_KHR) {
      swapchain.create(surface, format, renderer, {static_cast<std::uint32_t>(fb_w), static_cast<std::uint32_t>(fb_h)});
      continue;
    }
    if (r != VK_SUBOPTIMAL_KHR) vk_check(r, "vkAcquireNextImageKHR");
    vk_check(vkResetFences(vk.device(), 1, &sync.fence), "vkResetFences");
    if (std::string e = upsampler.update(player); !e.empty()) {
      std::fprintf(stderr, "shellik-demo: %s\n", e.c_str());
      return 1;
    }

    const FrameStats& st = player.stats();
    scene.build(player, controls.toggles, &depth_lines, &top_lines);
    const VkExtent2D ext2 = swapchain.extent;
    HudInfo hud;
    hud.upsample_ms = options.cpu_upsample ? st.upsample_ms : gpu_ms;
    hud.cpu = options.cpu_upsample;
    hud.speed = controls.speed;
    hud.paused = controls.paused;
    hud.keys = true;
    if (options.truth != nullptr) hud.truth = &truth_error;
    build_hud(player, hud, ext2, &overlay);
    vk_check(vkResetCommandBuffer(cmd, 0), "vkResetCommandBuffer");
    VkCommandBufferBeginInfo bi{};
    bi.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO;
    bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    vk_check(vkBeginCommandBuffer(cmd, &bi), "vkBeginCommandBuffer");
    upsampler.record(cmd);
    DrawInputs in;
    in.mesh_vertices = upsampler.vertex_buffer();
    in.view_proj = controls.camera.view_proj(static_cast<float>(ext2.width) / static_cast<float>(ext2.height));
    in.eye = controls.camera.eye();
    in.depth_lines = depth_lines;
    in.top_lines = top_lines;
    in.overlay = overlay;
    renderer.record(cmd, swapchain.framebuffers[image], ext2, in);
    vk_check(vkEndCommandBuffer(cmd), "vkEndCommandBuffer");
    const VkPipelineStageFlags wait_stage = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
    VkSubmitInfo submit{};
    submit.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO;
    submit.waitSemaphoreCount = 1;
    submit.pWaitSemaphores = &sync.acquired;
    submit.pWaitDstStageMask = &wait_stage;
    submit.commandBufferCount = 1;
    submit.pCommandBuffers = &cmd;
    submit.signalSemaphoreCount = 1;
    submit.pSignalSemaphores = &swapchain.rendered[image];
    vk_check(vkQueueSubmit(vk.queue(), 1, &submit, sync.fence), "vkQueueSubmit");
    submitted = true;
    VkPresentInfoKHR present{};
    present.sType = VK_STRUCTURE_TYPE_PRESENT_INFO_KHR;
    present.waitSemaphoreCount = 1;
    present.pWaitSemaphores = &swapchain.rendered[image];
    present.swapchainCount = 1;
    present.pSwapchains = &swapchain.swapchain;
    present.pImageIndices = &image;
    r = vkQueuePresentKHR(vk.queue(), &present);
    if (r == VK_ERROR_OUT_OF_DATE_KHR || r == VK_SUBOPTIMAL_KHR ||
        swapchain.extent.width != static_cast<std::uint32_t>(fb_w) ||
        swapchain.extent.height != static_cast<std::uint32_t>(fb_h)) {
      swapchain.create(surface, format, renderer, {static_cast<std::uint32_t>(fb_w), static_cast<std::uint32_t>(fb_h)});
    } else {
      vk_check(r, "vkQueuePresentKHR");
    }
    ++frame;
    acc_solve += st.solve_ms;
    acc_frames += st.frames_ms;
    acc_gpu += options.cpu_upsample ? st.upsample_ms : gpu_ms;
    ++acc_count;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_print >= std::chrono::seconds(1) || (options.frames > 0 && frame == options.frames)) {
      char title[256];
      std::snprintf(title, sizeof(title), "shellik-demo  t %.2f s  solve %.2f ms  frames %.2f ms  %s %.3f ms",
                    st.time, acc_solve / acc_count, acc_frames / acc_count,
                    options.cpu_upsample ? "cpu upsample" : "gpu pass", acc_gpu / acc_count);
      glfwSetWindowTitle(glfw.window, title);
      std::printf("%s  |  alpha %s%s\n", title + 14, alpha_text(player).c_str(),
                  options.truth != nullptr ? ("  |  " + truth_text(truth_error)).c_str() : "");
      std::fflush(stdout);
      last_print = now;
      acc_solve = acc_frames = acc_gpu = 0;
      acc_count = 0;
    }
  }
  vkDeviceWaitIdle(vk.device());
  vkFreeCommandBuffers(vk.device(), vk.command_pool(), 1, &cmd);
  std::printf("window: %d frames shown on %s\n", frame, vk.properties().deviceName);
  if (options.truth != nullptr) std::printf("%s\n", options.truth->summary().line().c_str());
  return 0;
}

}  // namespace

int run_window(Player& player, const WindowOptions& options) {
  try {
    return run(player, options);
  } catch (const VulkanError& e) {
    std::fprintf(stderr, "shellik-demo: Vulkan: %s\n", e.what());
    return 1;
  }
}

}  // namespace shellik::demo

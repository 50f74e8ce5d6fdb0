// Window mode: a GLFW window with a Vulkan swapchain, an orbit camera (left
// drag: orbit, right drag or wheel: zoom, middle drag: pan) and keys
//   space  pause / play        right arrow  one frame forward (pauses)
//   + / -  playback speed      c  coarse shell    h  handle vertices    g  grid
//   r      restart             esc / q  quit
// The current α (per example, by name) and the per-frame timings (solve,
// frames, GPU pass) are drawn as text in the corner, and written to the title
// and once a second to stdout. With --truth, each frame's error against it
// (measured on the CPU upsampler's output) is shown too, and summarised at the end.
#pragma once

#include <cstdint>

#include "player.h"
#include "scene.h"
#include "truth.h"

namespace shellik::demo {

struct WindowOptions {
  std::uint32_t width = 1280, height = 720;
  double fps = 60;          // simulation steps per second of track time
  int frames = 0;           // > 0: quit after this many frames (smoke tests)
  bool cpu_upsample = false;
  bool validation = false;
  ViewToggles toggles;
  Truth* truth = nullptr;
};

// Returns 0, or 1 after printing the error on stderr.
int run_window(Player& player, const WindowOptions& options);

}  // namespace shellik::demo

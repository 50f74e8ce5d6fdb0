// Headless playback (CI, the README's pictures): no display, no surface. Each
// frame is solved, upsampled (GPU pass, or the fast CPU upsampler), drawn into an
// offscreen image, read back and written as DIR/frame_NNNN.png; the render
// mesh is read back too, for the per-frame foot error, the error against
// --truth and the glTF export.
#pragma once

#include <string>
#include <vector>

#include "player.h"
#include "scene.h"
#include "truth.h"

namespace shellik::demo {

struct HeadlessOptions {
  int frames = 120;
  double fps = 60;
  std::string out_dir;      // empty: render no PNGs (e.g. export only)
  std::uint32_t width = 640, height = 480;
  bool cpu_upsample = false;
  bool validation = false;  // the Khronos validation layer, where installed
  ViewToggles toggles;
  std::string report_path;  // optional JSON: per-frame errors and timings
  bool quiet = false;       // no per-frame lines on stdout
  bool hud = true;          // draw the text (time, timings, α) into the frames
  // --truth: per-frame errors (report, HUD, stdout) and the summary line.
  Truth* truth = nullptr;
  bool side_by_side = false;  // truth | shellik | linear blend in each PNG (needs truth)
};

// The render-mesh vertices of every frame (for --export), [frame][vertex];
// filled when `played` is not null.
// Returns 0, or 1 after printing the error on stderr.
int run_headless(Player& player, const HeadlessOptions& options, std::vector<std::vector<RenderVertex>>* played);

}  // namespace shellik::demo

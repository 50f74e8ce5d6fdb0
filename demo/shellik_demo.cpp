// shellik-demo: plays a baked character (.shk) from key-framed handle targets
// (a track, README "The demo"). Each frame: the solver poses the coarse
// shell, the Vulkan compute pass carries it to the render mesh, and the
// renderer draws it straight from the pass's vertex buffer.
//
//   shellik-demo [ASSET] [--track TRACK.json] [--headless --frames N --out DIR]
//                [--export OUT.glb] [--level L] [--width W --height H] [--fps 60]
//                [--truth TRUTH.glb [--truth-clip NAME]] [--side-by-side]
//
// Exit codes: 0 ok, 1 any error (bad asset, bad track, no display, Vulkan),
// 2 a truth file that cannot be read or does not fit the asset (a tool that
// scores a run can tell "no score" from "the run failed").
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "export_glb.h"
#include "headless.h"
#include "player.h"
#include "track.h"
#include "truth.h"
#include "window.h"

#ifndef SHELLIK_CONTENT_DIR
#define SHELLIK_CONTENT_DIR ""
#endif

namespace {

using namespace shellik::demo;

int fail(const std::string& message) {
  std::fprintf(stderr, "shellik-demo: %s\n", message.c_str());
  return 1;
}

// ASSET.shk -> ASSET.track.json
std::string sibling_track(const std::string& asset) {
  std::filesystem::path p(asset);
  p.replace_extension(".track.json");
  return p.string();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"shellik-demo: plays a baked shellik character (.shk) from key-framed handle targets.\n"
               "Exit codes: 0 ok, 1 error, 2 bad truth file (--truth)."};
  std::string asset_path, track_path, out_dir, export_path, report_path, truth_path, truth_clip;
  bool headless = false, cpu_upsample = false, validation = false, quiet = false, side_by_side = false;
  bool show_coarse = false, show_handles = false, no_grid = false, no_text = false;
  int frames = -1;
  std::int32_t level = -1;
  std::uint32_t width = 0, height = 0;
  double fps = 60;
  int iterations = 8;
  double mass = 0.0, damping = 3.0;
  app.add_option("asset", asset_path, "baked asset (.shk); default: the project's creature");
  app.add_option("--track", track_path, "track (JSON key frames per handle); default: ASSET with .track.json");
  app.add_flag("--headless", headless, "render offscreen (no display, no surface) and write PNG frames");
  app.add_option("--frames", frames,
                 "frames to play (headless: default one loop of the track; window: quit after N frames)");
  app.add_option("--out", out_dir, "headless: folder for frame_NNNN.png");
  app.add_option("--export", export_path, "headless: write the played animation as glTF (.glb), one morph target per frame");
  app.add_option("--report", report_path,
                 "headless: write per-frame foot errors, timings, alpha and the solve's energy, blend_energy, "
                 "restarted, far_above_blend, reference_energy, far_above_reference and took_shadow as JSON (with --truth also the per-frame \"truth\" errors)");
  app.add_option("--truth", truth_path,
                 "glTF with the true pose of each played frame on the render mesh: morph targets (one per frame, in "
                 "order) or a skinned clip (--truth-clip); played frame f is compared with truth frame f, wrapping. "
                 "Per frame, shellik's and a linear blend's (the examples, weights fitted to the feet) vertex error "
                 "in % of the bbox diagonal: in the HUD, on stdout and in --report; a summary line at the end");
  app.add_option("--truth-clip", truth_clip, "with --truth: the skinned clip to sample at --fps (default: morph targets)");
  app.add_flag("--side-by-side", side_by_side,
               "headless, with --truth: draw truth | shellik | linear blend side by side in each frame");
  app.add_option("--level", level, "level of detail of the asset (0 = finest coarse shell; default: the coarsest)");
  app.add_option("--width", width, "image / window width in pixels");
  app.add_option("--height", height, "image / window height in pixels");
  app.add_option("--fps", fps, "frames per second of track time")->check(CLI::PositiveNumber);
  app.add_option("--iterations", iterations, "Gauss-Newton iterations per frame")->check(CLI::Range(1, 1000));
  app.add_option("--mass", mass,
                 "the dynamic mode: the painted parts (the creature's tail) lag and swing with this mass; 0: off")
      ->check(CLI::Range(0.0, 1e8));
  app.add_option("--damping", damping, "the dynamic mode's damping, per second")->check(CLI::Range(0.0, 1e4));
  app.add_flag("--cpu-upsample", cpu_upsample, "upsample on the CPU (the fast upsampler, fast_upsample.h) instead of the Vulkan compute pass");
  app.add_flag("--validation", validation, "enable the Khronos validation layer where installed");
  app.add_flag("--coarse", show_coarse, "start with the coarse shell shown (key c)");
  app.add_flag("--handles", show_handles, "start with the handle vertices shown (key h)");
  app.add_flag("--no-grid", no_grid, "hide the ground grid (key g)");
  app.add_flag("--no-text", no_text, "headless: no text in the frames");
  app.add_flag("-q,--quiet", quiet, "headless: no per-frame lines");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 1;
  }

  if (asset_path.empty()) {
    const std::string content = SHELLIK_CONTENT_DIR;
    asset_path = content + "/creature.shk";
    if (content.empty() || !std::filesystem::exists(asset_path))
      return fail("no ASSET given, and the project's creature (" + asset_path +
                  ") has not been baked yet: build the content (cmake --build build) or pass an asset, "
                  "e.g. shellik-demo lion.shk --track lion.track.json");
    if (track_path.empty()) track_path = content + "/creature.track.json";
  }
  if (!export_path.empty() && !headless) return fail("--export needs --headless (it records the frames played offscreen)");
  if (!out_dir.empty() && !headless) return fail("--out needs --headless");
  if (!truth_clip.empty() && truth_path.empty()) return fail("--truth-clip needs --truth");
  if (side_by_side && (!headless || truth_path.empty())) return fail("--side-by-side needs --headless and --truth");

  PlayerOptions player_options;
  player_options.level = level;
  player_options.iterations = iterations;
  player_options.mass = mass;
  player_options.damping = damping;
  std::unique_ptr<Player> player;
  if (std::string e = Player::open(asset_path, player_options, &player); !e.empty()) return fail(e);

  if (track_path.empty() && std::filesystem::exists(sibling_track(asset_path))) track_path = sibling_track(asset_path);
  if (track_path.empty()) {
    // No track: walk the handles through the examples (a preview of any asset).
    Track track;
    if (std::string why = Track::from_examples(player->asset(), 1.0, &track); why.empty()) {
      std::printf("shellik-demo: no track given (--track) and no %s: the handles go through the %u examples, 1 s each\n",
                  sibling_track(asset_path).c_str(), player->asset().example_count());
      player->set_track(std::move(track));
    } else {
      std::printf("shellik-demo: no track given (--track) and no %s, and %s: showing the rest pose\n",
                  sibling_track(asset_path).c_str(), why.c_str());
    }
  } else {
    Track track;
    if (std::string e = Track::load(track_path, player->asset(), &track); !e.empty()) return fail(e);
    player->set_track(std::move(track));
  }
  const shellik::Asset& asset = player->asset();
  std::printf("%s: %u render vertices, %u triangles, level %u of %u (%d coarse vertices), %u examples, %u handles\n",
              asset_path.c_str(), asset.render_vertex_count(), asset.render_triangle_count(), player->instance().level(),
              asset.level_count(), asset.level(player->instance().level()).model.vertex_count(), asset.example_count(),
              asset.handle_count());
  if (!track_path.empty())
    std::printf("%s: %zu handles, %.3f s%s, %s\n", track_path.c_str(), player->track().channels().size(),
                player->track().duration(), player->track().loop() ? " loop" : "",
                player->track().interpolation() == Interpolation::kLinear ? "linear" : "Catmull-Rom");

  std::unique_ptr<Truth> truth;
  if (!truth_path.empty()) {
    if (std::string e = Truth::open({truth_path, truth_clip, fps}, *player, &truth); !e.empty()) {
      fail(e);
      return 2;
    }
    std::printf("%s: %d truth frames%s\n", truth_path.c_str(), truth->frame_count(),
                truth_clip.empty() ? " (morph targets)" : (" (clip " + truth_clip + ")").c_str());
  }

  ViewToggles toggles;
  toggles.coarse = show_coarse;
  toggles.handles = show_handles;
  toggles.grid = !no_grid;
  if (headless) {
    HeadlessOptions o;
    o.fps = fps;
    o.frames = frames > 0 ? frames
                          : std::max(1, static_cast<int>(std::ceil(player->track().duration() * fps - 1e-9)));
    if (player->track().duration() == 0 && frames <= 0) o.frames = 1;
    o.out_dir = out_dir;
    o.width = width > 0 ? width : 640;
    o.height = height > 0 ? height : 480;
    o.cpu_upsample = cpu_upsample;
    o.validation = validation;
    o.toggles = toggles;
    o.report_path = report_path;
    o.quiet = quiet;
    o.hud = !no_text;
    o.truth = truth.get();
    o.side_by_side = side_by_side;
    std::vector<std::vector<shellik::RenderVertex>> played;
    if (int rc = run_headless(*player, o, export_path.empty() ? nullptr : &played); rc != 0) return rc;
    if (!export_path.empty()) {
      if (std::string e = export_glb(export_path, asset, played, fps); !e.empty()) return fail(e);
      std::printf("wrote %s: %zu morph targets of %u vertices\n", export_path.c_str(), played.size(),
                  asset.render_vertex_count());
    }
    return 0;
  }
  WindowOptions o;
  o.fps = fps;
  o.frames = frames > 0 ? frames : 0;
  o.width = width > 0 ? width : 1280;
  o.height = height > 0 ? height : 720;
  o.cpu_upsample = cpu_upsample;
  o.validation = validation;
  o.toggles = toggles;
  o.truth = truth.get();
  return run_window(*player, o);
}

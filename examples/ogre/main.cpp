// shellik_ogre_sample: a baked shellik character and its herd in an OGRE 1.12
// scene (examples/ogre/CMakeLists.txt, docs/ENGINE_INTEGRATION.md).
//
//   load the asset once  ->  an Instance, a mesh and a scene node per character
//   per frame (HerdListener::frameStarted): node transform -> set_root_transform,
//       world-space foot targets -> FrameJob -> upsample into the locked buffers
//   render into a texture -> frame_NNNN.png
//
// Exit 0: done; 1: a frame or a check failed, or OGRE could not start;
// 2: bad input (arguments, asset, track).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "character.h"
#include "foot_track.h"
#include "frame_check.h"
#include "herd_listener.h"
#include "ogre_app.h"
#include "options.h"
#include "shellik/asset.h"
#include "shellik/version.h"

namespace {

using namespace shellik_ogre;

int bad_input(const std::string& message) {
  std::fprintf(stderr, "shellik_ogre_sample: %s\n", message.c_str());
  return 2;
}

int failure(const std::string& message) {
  std::fprintf(stderr, "shellik_ogre_sample: FAILED: %s\n", message.c_str());
  return 1;
}

// The asset's bytes, which must outlive the Asset that reads them in place.
// (operator new's memory is 16-byte aligned, as Asset::open asks.)
std::string load_asset(const std::string& path, std::vector<std::byte>* bytes, shellik::Asset* asset) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return path + ": cannot open the asset";
  const std::vector<char> file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  bytes->resize(file.size());
  std::memcpy(bytes->data(), file.data(), file.size());
  if (shellik::Status s = shellik::Asset::open(*bytes, asset); !s.ok())
    return path + ": not a valid shellik asset: " + s.message();
  return "";
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// The herd on concentric circles around the origin, spread in angle and in
// the phase of the gallop, all at the speed that keeps planted feet still.
std::vector<Path> herd_paths(int count, double diagonal, const FootTrack& track) {
  std::vector<Path> paths(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    Path& p = paths[static_cast<std::size_t>(i)];
    p.radius = diagonal * (1.1 + 0.4 * i);
    p.start_angle = 0.9 + 2.4 * i;
    p.speed = track.stance_speed();
    p.track_phase = track.duration() * std::fmod(0.618034 * i, 1.0);  // golden-ratio spread
  }
  return paths;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  if (std::string e = parse_options(argc, argv, &options); !e.empty())
    return bad_input(e + "\n" + usage());
  if (options.help) {
    std::fputs(usage(), stdout);
    return 0;
  }

  if (options.check && options.out.empty()) return bad_input("--check needs --out DIR (it checks the written frames)");

  std::vector<std::byte> bytes;
  shellik::Asset asset;
  if (std::string e = load_asset(options.asset, &bytes, &asset); !e.empty()) return bad_input(e);
  FootTrack track;
  if (std::string e = FootTrack::load(options.track, asset, &track); !e.empty()) return bad_input(e);
  const std::uint32_t level = options.level < 0 ? asset.level_count() - 1 : static_cast<std::uint32_t>(options.level);
  if (level >= asset.level_count())
    return bad_input("--level " + std::to_string(level) + ": the asset has levels 0.." +
                     std::to_string(asset.level_count() - 1));
  if (!options.out.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(options.out, ec);
    if (ec) return bad_input(options.out + ": cannot create the output folder: " + ec.message());
  }
  std::printf("shellik %s, OGRE %d.%d.%d; %s: %u render vertices, %u triangles, %u parts, level %u of %u; "
              "track %.3g s, stance speed %.3g/s\n",
              shellik::version(), OGRE_VERSION_MAJOR, OGRE_VERSION_MINOR, OGRE_VERSION_PATCH,
              options.asset.c_str(), asset.render_vertex_count(), asset.render_triangle_count(),
              asset.render_part_count(), level, asset.level_count(), track.duration(), track.stance_speed());

  OgreApp app;
  if (std::string e = app.start(options.width, options.height,
                                options.out.empty() ? "" : options.out + "/ogre.log");
      !e.empty())
    return failure(e);

  std::vector<Character> herd(static_cast<std::size_t>(options.herd));
  const std::vector<Path> paths = herd_paths(options.herd, asset.bbox_diagonal(), track);
  try {
    app.add_ground(static_cast<float>(paths.back().radius * 3));
    for (std::size_t i = 0; i < herd.size(); ++i) {
      const std::string name = "character" + std::to_string(i);
      const float hue = static_cast<float>(i) / static_cast<float>(herd.size());
      Ogre::ColourValue colour;
      colour.setHSB(std::fmod(0.08f + hue, 1.0f), 0.55f, 0.9f);
      app.make_material(name, colour);
      if (std::string e = herd[i].create(name, asset, level, track, paths[i], app.scene(), name); !e.empty())
        return failure(e);
    }
  } catch (const Ogre::Exception& e) {
    return failure(std::string("building the scene: ") + e.getDescription());
  }
  // The camera above the outer circle's edge, looking at the herd's middle.
  const auto reach = static_cast<float>(paths.back().radius);
  app.camera_node().setPosition(0.0f, 0.75f * reach, 1.6f * reach);
  app.camera_node().lookAt(Ogre::Vector3(0.0f, 0.0f, 0.15f * reach), Ogre::Node::TS_WORLD);

  HerdListener listener(herd, options.fps, options.check);
  app.root().addFrameListener(&listener);
  std::vector<ImageSummary> images;
  for (int frame = 0; frame < options.frames; ++frame) {
    try {
      if (!app.root().renderOneFrame()) break;  // the listener says why
      if (options.out.empty()) continue;
      char file[32];
      std::snprintf(file, sizeof file, "/frame_%04d.png", frame);
      const std::string path = options.out + file;
      app.target().writeContentsToFile(path);
      if (options.check) {
        ImageSummary summary;
        if (std::string e = check_image(path, OgreApp::kBackground, &summary); !e.empty())
          return failure("check failed: " + e);
        images.push_back(summary);
      }
    } catch (const Ogre::Exception& e) {
      return failure("frame " + std::to_string(frame) + ": " + e.getDescription());
    }
  }
  app.root().removeFrameListener(&listener);
  if (!listener.error().empty()) return failure(listener.error());

  std::printf("%d frames of %d characters; solve (FrameJob) median %.3f ms per character, largest foot error "
              "%.3g\n", listener.frames(), options.herd, median(listener.solve_ms), listener.max_handle_error);
  const double ogre_ms = median(listener.ogre_upsample_ms), vector_ms = median(listener.vector_upsample_ms);
  std::printf("upsample into the locked OGRE buffers (lock + Instance::upsample + unlock): median %.4f ms per "
              "character\n", ogre_ms);
  std::printf("Instance::upsample into std::vector (yardstick):                          median %.4f ms per "
              "character (OGRE / vector = %.3f)\n", vector_ms, vector_ms > 0 ? ogre_ms / vector_ms : 0.0);
  if (options.check) {
    if (images.size() > 1 && std::all_of(images.begin(), images.end(),
                                         [&](const ImageSummary& s) { return s.hash == images.front().hash; }))
      return failure("check failed: every frame is the same image (nothing moved)");
    double least = 1;
    for (const ImageSummary& s : images) least = std::min(least, s.non_background);
    std::printf("check passed: %d frames, every character's OGRE buffers bit-equal to Instance::upsample, "
                "%zu PNGs not blank (at least %.1f%% of the pixels drawn)\n",
                listener.frames(), images.size(), 100 * least);
  }
  return 0;
}

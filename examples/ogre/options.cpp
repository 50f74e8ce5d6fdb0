#include "options.h"

#include <charconv>
#include <cstring>
#include <string_view>

namespace shellik_ogre {
namespace {

bool parse_int(std::string_view s, int* out) {
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), *out);
  return ec == std::errc() && end == s.data() + s.size();
}

bool parse_double(std::string_view s, double* out) {
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), *out);
  return ec == std::errc() && end == s.data() + s.size();
}

}  // namespace

const char* usage() {
  return "usage: shellik_ogre_sample --asset FILE.shk --track FILE.track.json [--herd N] [--frames N]\n"
         "                           [--out DIR] [--size WxH] [--level L] [--fps F] [--check]\n"
         "  Plays a baked shellik character and a herd of N-1 more in an OGRE 1.12 scene (GL3Plus),\n"
         "  each on its own path and at its own phase of the foot track, upsampling every frame\n"
         "  straight into the characters' locked OGRE vertex buffers. Run it under xvfb-run -a\n"
         "  without a display. --out writes DIR/frame_NNNN.png; --check compares the OGRE\n"
         "  buffers with Instance::upsample every frame and the PNGs with a blank frame.\n"
         "  Exit 0: done; 1: a check failed; 2: bad input (arguments, asset, track).\n";
}

std::string parse_options(int argc, char** argv, Options* out) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string_view flag = argv[i];
    if (flag == "--help" || flag == "-h") {
      o.help = true;
      continue;
    }
    if (flag == "--check") {
      o.check = true;
      continue;
    }
    if (i + 1 >= argc) return std::string(flag) + " needs a value (or is unknown)";
    const std::string_view value = argv[++i];
    if (flag == "--asset") {
      o.asset = value;
    } else if (flag == "--track") {
      o.track = value;
    } else if (flag == "--out") {
      o.out = value;
    } else if (flag == "--herd") {
      if (!parse_int(value, &o.herd) || o.herd < 1 || o.herd > 64) return "--herd must be 1..64";
    } else if (flag == "--frames") {
      if (!parse_int(value, &o.frames) || o.frames < 1) return "--frames must be a positive integer";
    } else if (flag == "--level") {
      if (!parse_int(value, &o.level) || o.level < 0) return "--level must be a level index >= 0";
    } else if (flag == "--fps") {
      if (!parse_double(value, &o.fps) || !(o.fps > 0 && o.fps <= 1000)) return "--fps must be in (0, 1000]";
    } else if (flag == "--size") {
      const std::size_t x = value.find('x');
      if (x == std::string_view::npos || !parse_int(value.substr(0, x), &o.width) ||
          !parse_int(value.substr(x + 1), &o.height) || o.width < 16 || o.height < 16 || o.width > 4096 ||
          o.height > 4096)
        return "--size must be WxH, 16..4096 each (e.g. 640x360)";
    } else {
      return "unknown option " + std::string(flag);
    }
  }
  if (!o.help && o.asset.empty()) return "--asset FILE.shk is required";
  if (!o.help && o.track.empty()) return "--track FILE.track.json is required";
  *out = o;
  return "";
}

}  // namespace shellik_ogre

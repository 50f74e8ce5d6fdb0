// The sample's command line. parse_options() says what is wrong in `error`
// (an unknown flag, a missing or bad value); main() prints it and exits 2.
#pragma once

#include <string>

namespace shellik_ogre {

struct Options {
  std::string asset;       // --asset creature.shk (required)
  std::string track;       // --track creature.track.json (required)
  std::string out;         // --out DIR: PNG frames (none without it)
  int herd = 6;            // --herd N: characters, 1..64
  int frames = 60;         // --frames N
  int width = 640, height = 360;  // --size WxH of the rendered frames
  int level = -1;          // --level L: the asset level to solve (-1: the coarsest, what a game runs)
  double fps = 30;         // --fps: the fixed time step (reproducible runs, whatever the machine's speed)
  bool check = false;      // --check: compare the OGRE buffers with Instance::upsample, PNGs not blank
  bool help = false;
};

// Returns "" or the error.
std::string parse_options(int argc, char** argv, Options* out);
const char* usage();

}  // namespace shellik_ogre

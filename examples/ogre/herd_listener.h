// The per-frame work, where an OGRE application does it: a FrameListener,
// called by Root::renderOneFrame before anything is drawn. For every
// character: the game moves it (its scene node), shellik solves the frame,
// then the upsampler writes the render mesh into the locked OGRE buffers.
// It also times that lock + upsample + unlock, and, as the yardstick, the
// same Instance::upsample into plain vectors (which --check then compares
// with what the GL buffers hold).
#pragma once

#include <string>
#include <vector>

#include <OGRE/Ogre.h>

#include "character.h"

namespace shellik_ogre {

class HerdListener : public Ogre::FrameListener {
 public:
  HerdListener(std::vector<Character>& herd, double fps, bool check);

  bool frameStarted(const Ogre::FrameEvent& event) override;

  // Why a frame stopped the loop ("" while all is well).
  const std::string& error() const { return error_; }
  int frames() const { return frame_; }

  // Milliseconds, one sample per character and frame.
  std::vector<double> solve_ms, ogre_upsample_ms, vector_upsample_ms;
  double max_handle_error = 0;  // the largest of any character and frame (model units)

 private:
  std::vector<Character>& herd_;
  double fps_;
  bool check_;
  int frame_ = 0;
  std::string error_;
  std::vector<shellik::Float3> positions_, normals_;  // the yardstick's output
};

}  // namespace shellik_ogre

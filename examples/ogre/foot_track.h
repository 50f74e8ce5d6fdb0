// The foot track an animator made for the character (content/*.track.json):
// per handle, key-framed points in model space, the frame the examples
// share, interpolated linearly or by Catmull–Rom splines and looping:
//
//   { "loop": true, "interpolation": "catmull_rom" | "linear",
//     "handles": { "foot_fl": [ {"t": 0, "p": [x, y, z]}, ... ], ... } }
//
// This sample reads point keys only (what the feet need); a handle with
// transform keys ("m") is refused with a message, as is anything the asset
// cannot drive. The game moves the points along the character's path
// (character.cpp): the track itself is played in place.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "shellik/asset.h"

namespace shellik_ogre {

class FootTrack {
 public:
  // Reads `path` and checks it against `asset`. Returns "" or the error,
  // naming the file, the handle and the key.
  static std::string load(const std::string& path, const shellik::Asset& asset, FootTrack* out);

  struct Channel {
    std::string name;
    std::int32_t handle = -1;  // Asset::find_handle(name)
    std::vector<double> t;     // strictly increasing
    std::vector<shellik::Vec3> p;
  };
  const std::vector<Channel>& channels() const { return channels_; }
  double duration() const { return duration_; }  // the loop period (seconds)

  // Model-space points at `time` (wrapped into the loop), one per channel.
  void evaluate(double time, std::vector<shellik::Vec3>* points) const;

  // How fast a planted foot slides backwards in the track (model units per
  // second along -z, the examples' forward axis): the speed the character
  // must move at along its path so that its feet stay put on the ground.
  double stance_speed() const;

 private:
  shellik::Vec3 evaluate(const Channel& c, double time) const;
  bool loop_ = true;
  bool catmull_rom_ = true;
  double duration_ = 0;
  std::vector<Channel> channels_;
};

}  // namespace shellik_ogre

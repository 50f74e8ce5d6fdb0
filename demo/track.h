// Key-framed handle targets for the demo (docs/DEMO.md): a JSON file
// that gives, for each handle of an asset, a list of keys, either points
//   { "t": seconds, "p": [x, y, z] }          (the handle's rest centroid goes there)
// or rigid transforms
//   { "t": seconds, "m": [16 numbers] }        (row-major 4x4, last row 0 0 0 1)
// interpolated linearly or by Catmull–Rom splines, optionally looping:
//   { "loop": true, "interpolation": "catmull_rom" | "linear", "handles": { NAME: [keys...] } }
//
// Parsing checks everything against the asset and says what is wrong, naming
// the handle and the key: unknown or frozen handles, non-increasing times,
// non-finite numbers, keys without p or m, a handle that mixes the two, a
// matrix that is not rigid.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "shellik/asset.h"
#include "shellik/instance.h"

namespace shellik::demo {

enum class Interpolation { kLinear, kCatmullRom };

struct TrackKey {
  double t = 0;
  Vec3 p = Vec3::Zero();                               // point keys; for transforms, the translation
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  // transform keys only
};

struct TrackChannel {
  std::string name;           // the handle's name
  std::int32_t handle = -1;   // Asset::find_handle(name)
  bool transform = false;     // "m" keys (else "p")
  std::vector<TrackKey> keys; // strictly increasing t
};

class Track {
 public:
  // Parses `text` and checks it against `asset`. Returns "" or the error.
  static std::string parse(std::string_view text, const Asset& asset, Track* out);
  // Reads and parses a file; the error names the file.
  static std::string load(const std::string& path, const Asset& asset, Track* out);
  // A preview for an asset without a track: every target handle goes from
  // its place in one example to the next, `seconds_per_example` apart, and
  // back to the first (looping, Catmull–Rom): the character walks through
  // its examples. Its points are the handles' centroids in the finest
  // level's example poses. Returns "" or why there is none (no target
  // handles, no examples).
  static std::string from_examples(const Asset& asset, double seconds_per_example, Track* out);

  bool loop() const { return loop_; }
  Interpolation interpolation() const { return interpolation_; }
  // The loop period: the latest key time over all handles (0 for a static track).
  double duration() const { return duration_; }
  const std::vector<TrackChannel>& channels() const { return channels_; }

  // The targets at `time` (seconds; wrapped into [0, duration) when looping,
  // clamped to the keys otherwise), one per channel, into `out` (resized).
  void evaluate(double time, std::vector<HandleTarget>* out) const;

 private:
  bool loop_ = true;
  Interpolation interpolation_ = Interpolation::kCatmullRom;
  double duration_ = 0;
  std::vector<TrackChannel> channels_;
};

}  // namespace shellik::demo

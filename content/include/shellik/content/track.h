// Key-framed handle targets (the demo's track files) and the project's own
// tracks: the creature's gallop, the bar's bend and the helix's twist.
//
// The file format (JSON):
//   { "loop": true, "interpolation": "catmull_rom",
//     "handles": { "foot_fl": [ {"t": 0.0, "p": [x, y, z]}, ... ], ... } }
// "interpolation" is "linear" or "catmull_rom". A key holds "p" (a point for
// the handle's rest centroid) or "m" (16 numbers, a row-major 4x4 rigid
// transform for every handle vertex, a region handle). Times are seconds and
// strictly increasing; in a looping track the last key repeats the first one,
// one period later.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "shellik/pose_set.h"
#include "shellik/types.h"

namespace shellik::content {

struct TrackKey {
  double t = 0;
  bool has_transform = false;  // "m" instead of "p"
  Vec3 p = Vec3::Zero();
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
};

struct HandleTrack {
  std::string handle;
  std::vector<TrackKey> keys;
};

enum class TrackInterpolation { kLinear, kCatmullRom };

struct Track {
  bool loop = true;
  TrackInterpolation interpolation = TrackInterpolation::kCatmullRom;
  std::vector<HandleTrack> handles;  // written in this order
};

// The JSON text of a track (numbers with 9 significant digits, so float
// positions survive exactly). Deterministic.
std::string track_to_json(const Track& track);

// A point key track at time t. Catmull–Rom here is the cubic Hermite spline
// through the keys with finite-difference tangents
//   m_k = (p_{k+1} - p_{k-1}) / (t_{k+1} - t_{k-1}),
// which is the uniform Catmull–Rom spline for evenly spaced keys; a looping
// track wraps (the key before the first is the second-to-last, one period
// earlier) and t is taken modulo the period; otherwise the end tangents are
// one-sided and t is clamped to the keys' range. Keys must have "p".
Vec3 evaluate_point_track(std::span<const TrackKey> keys, bool loop, TrackInterpolation interpolation, double t);

// The creature's gallop (make_creature): one `period` of a rotary gallop,
// treadmill style (the body stays, the ground runs backwards). Each foot keeps
// to its leg's arc on the ground while in stance (a rigid leg about its hip or
// shoulder), then lifts and swings forward. Footfalls: back-left, back-right,
// front-right, front-left (the rotary order), stance 40% of the cycle.
// `keys_per_cycle` evenly spaced keys plus the closing one, per foot.
struct GallopParams {
  double period = 1.0;
  double stride = 0.44;  // fore-aft travel of a foot, in the creature's units
  double lift = 0.18;    // height of a foot at mid-swing
  double duty = 0.4;     // fraction of the cycle on the ground
  std::int32_t keys_per_cycle = 16;
};
struct Creature;
Track make_gallop_track(const Creature& creature, const GallopParams& params = {});

// A looping "m" track for a region handle: from rest towards the rigid motion
// that best maps the handle's rest vertices onto `example`'s (fraction
// `amount` of its rotation, slerped, and of its translation) and back, over
// `period` seconds, eased with a cosine, in `keys` linear segments.
Track make_rigid_reach_track(const std::string& handle, std::span<const Vec3> rest, std::span<const Vec3> example,
                             std::span<const std::int32_t> vertices, double amount, double period,
                             std::int32_t keys);

// Two rigid motions of one region handle played one after the other and then
// together: rest, A, A + B, B, rest (each a fraction `amount` of the best
// rigid fit to the example, composed as A ∘ B), eased with a cosine along each
// leg, `keys_per_leg` linear segments per leg.
Track make_two_motion_track(const std::string& handle, std::span<const Vec3> rest, std::span<const Vec3> example_a,
                            std::span<const Vec3> example_b, std::span<const std::int32_t> vertices, double amount,
                            double period, std::int32_t keys_per_leg);

}  // namespace shellik::content

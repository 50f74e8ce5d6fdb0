// The seed's flag (MeshIK, Sumner et al. 2005, Fig. 7; issue 25): a cloth
// flag blowing in the wind, simulated here, not by the shell the runtime
// solves (a mass-spring cloth, content/src/cloth_simulation.h), so that the
// truth is a different physical model from the one that poses it.
//
//   the cloth   a rectangular grid (length along +x from the pole, height
//               along +y from y = 0), flat at rest; structural, shear and
//               skip-one bending springs; lumped masses; gravity along −y;
//   the pole    the two hoist corners are the grommets, on a pole that a
//               bearer carries and waves: it sways sideways (z), bobs and
//               tilts, a sum of slow sines;
//   the wind    along +x with gusts, a travelling lateral wave and a little
//               vertical wander; it pushes each triangle along its normal
//               in proportion to the relative velocity's normal part;
//   the frames  after a warm-up, every 1/fps seconds: Flag::frames. Fourteen
//               evenly spaced frames are the examples (Flag::poses), the rest
//               are held out: the truth the corners-only posing is scored on
//               (bench/truth_sets.cpp "flag_wind").
//
// The seed has the four corners as the handles (kFlagCornerNames). Another
// seed gives another simulation of the same flag (other gust and pole
// phases): a validation run to tune on, apart from the truth.
// Deterministic: the same parameters give the same frames, bit for bit.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "shellik/content/track.h"
#include "shellik/pose_set.h"

namespace shellik::content {

struct FlagParams {
  double length = 1.5;          // along +x from the pole (the fly), metres
  double height = 1.0;          // along +y (the hoist)
  std::int32_t columns = 31;    // vertices along the length, in [3, 200]
  std::int32_t rows = 21;       // vertices along the height, in [3, 200]
  double mass = 0.2;            // kg, the whole cloth
  double stretch_modulus = 1500;  // N/m: a spring is modulus × its strip's width / its length
  double wind_speed = 8.0;      // m/s along +x, before gusts
  double time_step = 1.0 / 10000;  // the integrator's step, seconds
  double fps = 30;              // frames a second
  double warm_up = 2.0;         // seconds simulated before the first frame
  double duration = 6.0;        // seconds of frames
  std::int32_t examples = 14;   // evenly spaced frames that become the examples
  std::uint32_t seed = 1;       // the gusts' and the pole's phases
};

// The corners, in Flag::corners order.
inline constexpr std::array<const char*, 4> kFlagCornerNames = {"hoist_top", "hoist_bottom", "fly_top", "fly_bottom"};

struct Flag {
  // Rest (the flat flag) and the examples: Flag::frames[example_frames[i]].
  PoseSet poses;
  std::vector<std::vector<Vec3>> frames;      // every simulated frame, 1/fps apart
  std::vector<std::int32_t> example_frames;   // round(i · frames / examples), i = 0 .. examples − 1
  std::array<std::int32_t, 4> corners{};      // hoist top, hoist bottom, fly top, fly bottom
  double fps = 30;
};

// Invalid parameters (sizes or counts out of range, non-finite, a step that
// does not resolve the springs, fewer frames than examples) give an empty Flag.
Flag make_flag(const FlagParams& params = {});

// The seed's walking flag: the corners key-framed to walk it sideways (+z),
// treadmill style. The bottom corners are the feet: each keeps to the ground
// in stance (`duty` of the cycle) running back, then lifts and swings
// forward, the two half a cycle apart; the top corners ride over their side's
// foot, leaning forward and bobbing twice a cycle. `keys` evenly spaced keys
// plus the closing one, per corner, Catmull–Rom.
struct FlagWalkParams {
  double period = 1.2;
  double stride = 0.36;  // fore-aft travel of a foot
  double lift = 0.14;    // height of a foot at mid-swing
  double duty = 0.6;
  double lean = 0.06;    // the top corners ahead of their feet
  double bob = 0.03;
  std::int32_t keys = 16;
};
Track make_flag_walk_track(const Flag& flag, const FlagWalkParams& params = {});

}  // namespace shellik::content

// Private to shellik::content: a mass-spring cloth integrator, the ground
// truth of the flag (flag.h, issue 25). It is deliberately not the shell the
// runtime solves: the truth comes from a different physical model (springs,
// wind pressure, air drag, gravity) so that a solve cannot match it by
// construction.
//
//   forces   each spring k (|d| − L) d̂ + c ((v_b − v_a)·d̂) d̂ (Hooke plus
//            damping along the spring); gravity m g; air drag −m γ v; and on
//            each triangle the wind's normal pressure ρ A ((w − v̄)·n) n, w
//            the wind at its centroid, v̄ its mean velocity, n its unit normal,
//            shared a third to each corner. The wind is sampled at the
//            centroids every `wind_interval` steps and held between (it
//            changes over tenths of a second, the step is a fraction of a
//            millisecond: sampling it every step would be most of the cost);
//   step     symplectic (semi-implicit) Euler, v += h F / m then x += h v:
//            explicit, so the step must resolve the stiffest spring
//            (h · 2 sqrt(Σk / m) < 2); make_flag keeps half of that.
//   pinned   vertices that follow a prescribed path (the pole's grommets):
//            their position and velocity are set, their force ignored.
//
// Deterministic: the same inputs give the same trajectory, bit for bit.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "shellik/types.h"

namespace shellik::content::detail {

struct Spring {
  std::int32_t a = 0, b = 0;
  double rest = 0;       // rest length
  double stiffness = 0;  // N/m
  double damping = 0;    // N s/m, along the spring
};

struct ClothModel {
  std::vector<Spring> springs;
  std::vector<Triangle> triangles;
  std::vector<double> mass;     // per vertex, > 0
  Vec3 gravity = Vec3(0, -9.81, 0);
  double air_drag = 0.0;        // γ, per second
  double wind_pressure = 0.0;   // ρ (times a normal-force coefficient), kg/m³
  std::int32_t wind_interval = 10;  // steps between samples of the wind field, >= 1
};

struct ClothState {
  double time = 0;
  std::vector<Vec3> x, v;
};

// The wind's velocity at time t and point p.
using WindField = std::function<Vec3(double t, const Vec3& p)>;
// The pinned vertices' positions and velocities at time t (one each, in the
// order of the pinned list).
using PinnedPath = std::function<void(double t, std::span<Vec3> x, std::span<Vec3> v)>;

class ClothIntegrator {
 public:
  ClothIntegrator(ClothModel model, std::vector<std::int32_t> pinned, WindField wind, PinnedPath path);
  // Advances `state` by `steps` steps of length h.
  void advance(ClothState* state, double h, std::int64_t steps);

 private:
  void accumulate_forces(const ClothState& state);

  ClothModel model_;
  std::vector<std::int32_t> pinned_;
  WindField wind_;
  PinnedPath path_;
  std::vector<Vec3> force_, pinned_x_, pinned_v_, wind_at_triangle_;
  std::int64_t steps_since_wind_ = -1;  // -1: not sampled yet
  std::vector<std::uint8_t> is_pinned_;
};

}  // namespace shellik::content::detail

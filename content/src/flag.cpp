#include "shellik/content/flag.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <Eigen/Geometry>

#include "cloth_simulation.h"

namespace shellik::content {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

bool valid(const FlagParams& p) {
  auto positive = [](double x) { return std::isfinite(x) && x > 0.0; };
  if (!positive(p.length) || !positive(p.height) || !positive(p.mass) || !positive(p.stretch_modulus) ||
      !positive(p.time_step) || !positive(p.fps) || !positive(p.duration))
    return false;
  if (!std::isfinite(p.wind_speed) || p.wind_speed < 0.0 || !std::isfinite(p.warm_up) || p.warm_up < 0.0) return false;
  if (p.columns < 3 || p.columns > 200 || p.rows < 3 || p.rows > 200) return false;
  if (p.examples < 2 || p.time_step * p.fps > 1.0) return false;
  return static_cast<double>(p.examples) <= p.duration * p.fps;
}

// Phases in [0, 2π) from the seed (a fixed LCG: the same on every machine).
struct Phases {
  explicit Phases(std::uint32_t seed) : state(seed * 2654435761u + 12345u) {}
  double next() {
    state = state * 1664525u + 1013904223u;
    return kTwoPi * static_cast<double>(state >> 8) / static_cast<double>(1u << 24);
  }
  std::uint32_t state;
};

// The pole's rigid motion at time t (about the hoist's midpoint): the
// bearer's sway, bob and tilt.
struct Pole {
  double phase[7]{};  // six used; the seventh is drawn too, so that each seed stays the run measured
  Vec3 centre = Vec3::Zero();
  Eigen::Isometry3d at(double t) const {
    // Eased in over the first second from the still pole, so the warm-up
    // starts without throwing the cloth.
    const double s = std::clamp(t, 0.0, 1.0), ease = s * s * (3.0 - 2.0 * s);
    auto wave = [t, ease](double amplitude, double hz, double phi) {
      return ease * amplitude * std::sin(kTwoPi * hz * t + phi);
    };
    const Vec3 shift(wave(0.08, 0.35, phase[0]), wave(0.06, 0.7, phase[1]),
                     wave(0.25, 0.5, phase[2]) + wave(0.08, 1.3, phase[3]));
    const double tilt_x = wave(12.0, 0.45, phase[4]) * std::numbers::pi / 180.0;  // sideways, in the yz plane
    const double tilt_z = wave(6.0, 0.3, phase[5]) * std::numbers::pi / 180.0;    // along the flag
    Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
    m.translate(centre + shift);
    m.rotate(Eigen::AngleAxisd(tilt_x, Vec3::UnitX()) * Eigen::AngleAxisd(tilt_z, Vec3::UnitZ()));
    m.translate(-centre);
    return m;
  }
};

struct Wind {
  double speed = 0;
  double phase[4]{};
  Vec3 at(double t, const Vec3& p) const {
    auto wave = [t](double hz, double phi) { return std::sin(kTwoPi * hz * t + phi); };
    const double gust = 1.0 + 0.25 * wave(0.23, phase[0]) + 0.1 * wave(0.61, phase[1]);
    const double lateral = 0.12 * std::sin(kTwoPi * (1.1 * t - p.x() / 1.2) + phase[2]);
    return speed * Vec3(gust, 0.05 * wave(0.8, phase[3]), lateral);
  }
};

std::int32_t index(const FlagParams& p, std::int32_t column, std::int32_t row) { return row * p.columns + column; }

detail::ClothModel cloth_model(const FlagParams& p, const std::vector<Vec3>& rest, const std::vector<Triangle>& triangles) {
  detail::ClothModel model;
  model.triangles = triangles;
  const double vertex_mass = p.mass / static_cast<double>(rest.size());
  model.mass.assign(rest.size(), vertex_mass);
  model.air_drag = 0.05;
  model.wind_pressure = 0.6;  // ρ air 1.2 kg/m³ times a normal-force coefficient of 0.5
  const double dx = p.length / (p.columns - 1), dy = p.height / (p.rows - 1);
  // A spring stands for a strip of cloth: its stiffness is the sheet's
  // modulus times the strip's width over its length (so the material does
  // not change with the grid); damping a tenth of critical for its mass.
  auto add = [&](std::int32_t a, std::int32_t b, double stiffness) {
    detail::Spring s;
    s.a = a;
    s.b = b;
    s.rest = (rest[static_cast<std::size_t>(b)] - rest[static_cast<std::size_t>(a)]).norm();
    s.stiffness = stiffness;
    s.damping = 0.2 * std::sqrt(stiffness * vertex_mass);
    model.springs.push_back(s);
  };
  const double along = p.stretch_modulus * dy / dx, across = p.stretch_modulus * dx / dy;
  const double shear = 0.25 * p.stretch_modulus, bend = 0.01 * p.stretch_modulus;
  for (std::int32_t r = 0; r < p.rows; ++r)
    for (std::int32_t c = 0; c < p.columns; ++c) {
      const std::int32_t v = index(p, c, r);
      if (c + 1 < p.columns) add(v, index(p, c + 1, r), along);
      if (r + 1 < p.rows) add(v, index(p, c, r + 1), across);
      if (c + 1 < p.columns && r + 1 < p.rows) {
        add(v, index(p, c + 1, r + 1), shear);
        add(index(p, c + 1, r), index(p, c, r + 1), shear);
      }
      if (c + 2 < p.columns) add(v, index(p, c + 2, r), bend);
      if (r + 2 < p.rows) add(v, index(p, c, r + 2), bend);
    }
  return model;
}

// The explicit step's stability bound for the stiffest vertex: h ω < 2 with
// ω = 2 sqrt(Σk / m) (Gershgorin on the springs' stiffness).
bool step_resolves_springs(const detail::ClothModel& model, double h) {
  std::vector<double> sum(model.mass.size(), 0.0);
  for (const detail::Spring& s : model.springs) {
    sum[static_cast<std::size_t>(s.a)] += s.stiffness;
    sum[static_cast<std::size_t>(s.b)] += s.stiffness;
  }
  for (std::size_t v = 0; v < sum.size(); ++v)
    if (h * 2.0 * std::sqrt(sum[v] / model.mass[v]) >= 1.0) return false;  // margin of two
  return true;
}

}  // namespace

Flag make_flag(const FlagParams& params) {
  Flag flag;
  if (!valid(params)) return flag;
  const FlagParams& p = params;
  PoseSet& poses = flag.poses;
  for (std::int32_t r = 0; r < p.rows; ++r)
    for (std::int32_t c = 0; c < p.columns; ++c)
      poses.rest.emplace_back(p.length * c / (p.columns - 1), p.height * r / (p.rows - 1), 0.0);
  for (std::int32_t r = 0; r + 1 < p.rows; ++r)
    for (std::int32_t c = 0; c + 1 < p.columns; ++c) {
      const std::int32_t a = index(p, c, r), b = index(p, c + 1, r), cc = index(p, c + 1, r + 1), d = index(p, c, r + 1);
      if ((r + c) % 2 == 0) {  // alternating diagonals: no preferred shear direction
        poses.triangles.push_back({a, b, cc});
        poses.triangles.push_back({a, cc, d});
      } else {
        poses.triangles.push_back({a, b, d});
        poses.triangles.push_back({b, cc, d});
      }
    }
  flag.corners = {index(p, 0, p.rows - 1), index(p, 0, 0), index(p, p.columns - 1, p.rows - 1), index(p, p.columns - 1, 0)};
  flag.fps = p.fps;

  detail::ClothModel model = cloth_model(p, poses.rest, poses.triangles);
  if (!step_resolves_springs(model, p.time_step)) return Flag{};
  Phases phases(p.seed);
  Pole pole;
  for (double& phi : pole.phase) phi = phases.next();
  pole.centre = Vec3(0.0, 0.5 * p.height, 0.0);
  Wind wind;
  wind.speed = p.wind_speed;
  for (double& phi : wind.phase) phi = phases.next();
  const std::vector<std::int32_t> grommets = {flag.corners[0], flag.corners[1]};
  const Vec3 grommet_rest[2] = {poses.rest[static_cast<std::size_t>(grommets[0])],
                                poses.rest[static_cast<std::size_t>(grommets[1])]};
  detail::PinnedPath path = [&pole, grommet_rest](double t, std::span<Vec3> x, std::span<Vec3> v) {
    constexpr double kDt = 1e-5;  // the velocity by a central difference of the pole's motion
    const Eigen::Isometry3d now = pole.at(t), before = pole.at(t - kDt), after = pole.at(t + kDt);
    for (std::size_t i = 0; i < 2; ++i) {
      x[i] = now * grommet_rest[i];
      v[i] = (after * grommet_rest[i] - before * grommet_rest[i]) / (2 * kDt);
    }
  };
  detail::WindField wind_field = [&wind](double t, const Vec3& q) { return wind.at(t, q); };
  detail::ClothIntegrator integrator(std::move(model), grommets, wind_field, path);

  detail::ClothState state;
  state.x = poses.rest;
  state.v.assign(poses.rest.size(), Vec3::Zero());
  const auto steps_per_frame = static_cast<std::int64_t>(std::llround(1.0 / (p.fps * p.time_step)));
  const double h = 1.0 / (p.fps * static_cast<double>(steps_per_frame));
  // The warm-up starts from the flat flag at rest (Pole::at eases the pole in).
  integrator.advance(&state, h, static_cast<std::int64_t>(std::llround(p.warm_up * p.fps)) * steps_per_frame);
  const auto frame_count = static_cast<std::int32_t>(std::floor(p.duration * p.fps + 1e-9));
  for (std::int32_t f = 0; f < frame_count; ++f) {
    if (f > 0) integrator.advance(&state, h, steps_per_frame);
    for (const Vec3& x : state.x)
      if (!x.allFinite()) return Flag{};
    flag.frames.push_back(state.x);
  }
  for (std::int32_t i = 0; i < p.examples; ++i) {
    const auto f = static_cast<std::int32_t>(std::lround(static_cast<double>(i) * frame_count / p.examples)) % frame_count;
    flag.example_frames.push_back(f);
    poses.examples.push_back(flag.frames[static_cast<std::size_t>(f)]);
    char name[32];
    std::snprintf(name, sizeof name, "wind_%03d", f);
    poses.names.emplace_back(name);
  }
  return flag;
}

Track make_flag_walk_track(const Flag& flag, const FlagWalkParams& params) {
  Track track;
  track.loop = true;
  track.interpolation = TrackInterpolation::kCatmullRom;
  if (flag.poses.rest.empty() || params.keys < 4 || !(params.duty > 0.0 && params.duty < 1.0)) return track;
  const double half = 0.5 * params.stride;
  // The foot's forward offset and height at phase u after its touchdown.
  auto foot = [&](double u, double* dz, double* dy) {
    u -= std::floor(u);
    if (u < params.duty) {  // stance: on the ground, running back under the flag
      *dz = half * (1.0 - 2.0 * u / params.duty);
      *dy = 0.0;
    } else {  // swing: lift and bring it forward
      const double s = (u - params.duty) / (1.0 - params.duty);
      *dz = -half * std::cos(std::numbers::pi * s);
      *dy = params.lift * std::sin(std::numbers::pi * s);
    }
  };
  const double touchdown[2] = {0.0, 0.5};  // the hoist side, then the fly side
  for (std::size_t corner = 0; corner < 4; ++corner) {
    const bool top = corner == 0 || corner == 2;
    const int side = corner < 2 ? 0 : 1;
    HandleTrack h;
    h.handle = kFlagCornerNames[corner];
    const Vec3 rest = flag.poses.rest[static_cast<std::size_t>(flag.corners[corner])];
    for (std::int32_t k = 0; k <= params.keys; ++k) {
      const double phase = static_cast<double>(k % params.keys) / params.keys;
      double dz = 0, dy = 0;
      foot(phase - touchdown[side], &dz, &dy);
      Vec3 offset(0, dy, dz);
      if (top)  // over the foot, half its travel, ahead and bobbing (lowest at each touchdown)
        offset = Vec3(0, -params.bob * std::cos(2.0 * kTwoPi * phase), 0.5 * dz + params.lean);
      TrackKey key;
      key.t = params.period * static_cast<double>(k) / params.keys;
      key.p = rest + offset;
      h.keys.push_back(key);
    }
    track.handles.push_back(std::move(h));
  }
  return track;
}

}  // namespace shellik::content

#include "shellik/content/track.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numbers>

#include "shellik/content/creature.h"
#include "shellik/rigid_fit.h"

namespace shellik::content {
namespace {

// Shortest text that reads back as the same double.
void append_number(std::string* out, double x) {
  if (x == 0.0) x = 0.0;  // no "-0"
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), x);
  out->append(buffer, result.ptr);
}

// Cubic Hermite on [t0, t1].
Vec3 hermite(const Vec3& p0, const Vec3& m0, const Vec3& p1, const Vec3& m1, double t0, double t1, double t) {
  const double h = t1 - t0;
  const double s = (t - t0) / h;
  const double s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * h * m0 + (-2 * s3 + 3 * s2) * p1 + (s3 - s2) * h * m1;
}

Eigen::Isometry3d partial(const Eigen::Isometry3d& full, double fraction) {
  const Eigen::Quaterniond q(full.rotation());
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = Eigen::Quaterniond::Identity().slerp(fraction, q).toRotationMatrix();
  out.translation() = fraction * full.translation();
  return out;
}

Eigen::Isometry3d fit(std::span<const Vec3> rest, std::span<const Vec3> example, std::span<const std::int32_t> vertices) {
  std::vector<Vec3> from, to;
  for (std::int32_t v : vertices) {
    from.push_back(rest[static_cast<std::size_t>(v)]);
    to.push_back(example[static_cast<std::size_t>(v)]);
  }
  return best_rigid_motion(from, to);
}

TrackKey matrix_key(double t, const Eigen::Isometry3d& m) {
  TrackKey key;
  key.t = t;
  key.has_transform = true;
  key.m = m.matrix();
  return key;
}

}  // namespace

std::string track_to_json(const Track& track) {
  std::string out = "{\n  \"loop\": ";
  out += track.loop ? "true" : "false";
  out += ",\n  \"interpolation\": ";
  out += track.interpolation == TrackInterpolation::kLinear ? "\"linear\"" : "\"catmull_rom\"";
  out += ",\n  \"handles\": {";
  for (std::size_t h = 0; h < track.handles.size(); ++h) {
    out += h == 0 ? "\n    \"" : ",\n    \"";
    out += track.handles[h].handle;  // handle names are plain identifiers
    out += "\": [";
    const auto& keys = track.handles[h].keys;
    for (std::size_t k = 0; k < keys.size(); ++k) {
      out += k == 0 ? "\n      {\"t\": " : ",\n      {\"t\": ";
      append_number(&out, keys[k].t);
      if (keys[k].has_transform) {
        out += ", \"m\": [";
        for (int r = 0; r < 4; ++r)
          for (int c = 0; c < 4; ++c) {
            if (r + c > 0) out += ", ";
            append_number(&out, keys[k].m(r, c));
          }
      } else {
        out += ", \"p\": [";
        for (int c = 0; c < 3; ++c) {
          if (c > 0) out += ", ";
          append_number(&out, keys[k].p[c]);
        }
      }
      out += "]}";
    }
    out += "\n    ]";
  }
  out += "\n  }\n}\n";
  return out;
}

Vec3 evaluate_point_track(std::span<const TrackKey> keys, bool loop, TrackInterpolation interpolation, double t) {
  if (keys.empty()) return Vec3::Zero();
  const std::size_t n = keys.size();
  if (n == 1) return keys[0].p;
  const double t_first = keys.front().t, t_last = keys.back().t;
  const double period = t_last - t_first;
  if (loop && period > 0) {
    t = t_first + std::fmod(t - t_first, period);
    if (t < t_first) t += period;
  } else {
    t = std::clamp(t, t_first, t_last);
  }
  std::size_t k = 0;  // segment [k, k + 1]
  while (k + 2 < n && keys[k + 1].t <= t) ++k;
  const TrackKey &a = keys[k], &b = keys[k + 1];
  if (interpolation == TrackInterpolation::kLinear) {
    const double s = (t - a.t) / (b.t - a.t);
    return (1 - s) * a.p + s * b.p;
  }
  // Neighbours of the segment, wrapped for a loop (the last key repeats the first).
  auto before = [&](std::size_t i, Vec3* p, double* ti) {
    if (i > 0) {
      *p = keys[i - 1].p, *ti = keys[i - 1].t;
    } else if (loop && n > 2) {
      *p = keys[n - 2].p, *ti = keys[n - 2].t - period;
    } else {
      *p = keys[i].p, *ti = keys[i].t;  // one-sided
    }
  };
  auto after = [&](std::size_t i, Vec3* p, double* ti) {
    if (i + 1 < n) {
      *p = keys[i + 1].p, *ti = keys[i + 1].t;
    } else if (loop && n > 2) {
      *p = keys[1].p, *ti = keys[1].t + period;
    } else {
      *p = keys[i].p, *ti = keys[i].t;
    }
  };
  Vec3 pa, pb, pc, pd;
  double ta, tb, tc, td;
  before(k, &pa, &ta);
  after(k, &pb, &tb);
  before(k + 1, &pc, &tc);
  after(k + 1, &pd, &td);
  const Vec3 m0 = (pb - pa) / (tb - ta);
  const Vec3 m1 = (pd - pc) / (td - tc);
  return hermite(a.p, m0, b.p, m1, a.t, b.t, t);
}

Track make_gallop_track(const Creature& creature, const GallopParams& params) {
  Track track;
  track.loop = true;
  track.interpolation = TrackInterpolation::kCatmullRom;
  if (creature.poses.rest.empty() || params.keys_per_cycle < 4) return track;
  // Touchdown of each foot as a fraction of the cycle (fl, fr, bl, br).
  const double touchdown[4] = {0.55, 0.45, 0.0, 0.1};
  const double leg = creature.leg_length;
  const double half = 0.5 * params.stride;
  auto arc = [leg](double dz) { return leg - std::sqrt(std::max(leg * leg - dz * dz, 0.0)); };
  for (int f = 0; f < 4; ++f) {
    HandleTrack h;
    h.handle = kFootHandleNames[static_cast<std::size_t>(f)];
    const Vec3 rest = creature.poses.rest[static_cast<std::size_t>(creature.feet[static_cast<std::size_t>(f)])];
    for (std::int32_t k = 0; k <= params.keys_per_cycle; ++k) {
      const double phase = static_cast<double>(k % params.keys_per_cycle) / params.keys_per_cycle;
      double u = phase - touchdown[f];
      u -= std::floor(u);
      double dz, dy;
      if (u < params.duty) {  // stance: the foot runs backwards along its arc
        const double s = u / params.duty;
        dz = half * (1 - 2 * s);
        dy = arc(dz);
      } else {  // swing: lift and bring it forward
        const double s = (u - params.duty) / (1 - params.duty);
        dz = -half * std::cos(std::numbers::pi * s);
        dy = arc(dz) + params.lift * std::sin(std::numbers::pi * s);
      }
      TrackKey key;
      key.t = params.period * static_cast<double>(k) / params.keys_per_cycle;
      key.p = rest + Vec3(0, dy, dz);
      h.keys.push_back(key);
    }
    track.handles.push_back(std::move(h));
  }
  return track;
}

Track make_rigid_reach_track(const std::string& handle, std::span<const Vec3> rest, std::span<const Vec3> example,
                             std::span<const std::int32_t> vertices, double amount, double period,
                             std::int32_t keys) {
  Track track;
  track.loop = true;
  track.interpolation = TrackInterpolation::kLinear;
  if (vertices.empty() || keys < 2) return track;
  const Eigen::Isometry3d full = fit(rest, example, vertices);
  HandleTrack h;
  h.handle = handle;
  for (std::int32_t k = 0; k <= keys; ++k) {
    const double phase = static_cast<double>(k % keys) / keys;
    const double ease = 0.5 * (1 - std::cos(2 * std::numbers::pi * phase));
    h.keys.push_back(matrix_key(period * static_cast<double>(k) / keys, partial(full, amount * ease)));
  }
  track.handles.push_back(std::move(h));
  return track;
}

Track make_two_motion_track(const std::string& handle, std::span<const Vec3> rest, std::span<const Vec3> example_a,
                            std::span<const Vec3> example_b, std::span<const std::int32_t> vertices, double amount,
                            double period, std::int32_t keys_per_leg) {
  Track track;
  track.loop = true;
  track.interpolation = TrackInterpolation::kLinear;
  if (vertices.empty() || keys_per_leg < 1) return track;
  const Eigen::Isometry3d a = fit(rest, example_a, vertices);
  const Eigen::Isometry3d b = fit(rest, example_b, vertices);
  // (fraction of A, fraction of B) at the corners of the loop.
  const double corner[5][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0, 0}};
  HandleTrack h;
  h.handle = handle;
  const std::int32_t total = 4 * keys_per_leg;
  for (std::int32_t k = 0; k <= total; ++k) {
    const std::int32_t leg = std::min(k / keys_per_leg, 3);
    const double s = static_cast<double>(k - leg * keys_per_leg) / keys_per_leg;
    const double ease = 0.5 * (1 - std::cos(std::numbers::pi * s));
    const double fa = corner[leg][0] + ease * (corner[leg + 1][0] - corner[leg][0]);
    const double fb = corner[leg][1] + ease * (corner[leg + 1][1] - corner[leg][1]);
    h.keys.push_back(matrix_key(period * static_cast<double>(k) / total, partial(a, amount * fa) * partial(b, amount * fb)));
  }
  track.handles.push_back(std::move(h));
  return track;
}

}  // namespace shellik::content

#include "track.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

namespace shellik::demo {
namespace {

using Json = nlohmann::json;

std::string key_name(const std::string& handle, std::size_t key) {
  return "handle '" + handle + "', key " + std::to_string(key);
}

// A finite number, or an error naming where it was.
std::string read_number(const Json& j, const std::string& where, double* out) {
  if (!j.is_number()) return where + " is not a number (" + j.dump() + ")";
  *out = j.get<double>();
  if (!std::isfinite(*out)) return where + " is not finite";
  return "";
}

std::string known_handles(const Asset& asset) {
  std::string names;
  for (std::uint32_t h = 0; h < asset.handle_count(); ++h) {
    if (asset.handle_kind(h) != asset::HandleKind::kTarget) continue;
    if (!names.empty()) names += ", ";
    names += std::string(asset.handle_name(h));
  }
  return names.empty() ? "(none)" : names;
}

std::string parse_key(const Json& j, const std::string& where, bool* transform, TrackKey* key) {
  if (!j.is_object()) return where + ": a key must be an object {\"t\": ..., \"p\": [...]} or {\"t\": ..., \"m\": [...]}";
  if (!j.contains("t")) return where + ": no \"t\"";
  if (std::string e = read_number(j["t"], where + ": t", &key->t); !e.empty()) return e;
  const bool has_p = j.contains("p"), has_m = j.contains("m");
  if (has_p == has_m) return where + (has_p ? ": has both \"p\" and \"m\"" : ": has neither \"p\" nor \"m\"");
  *transform = has_m;
  if (has_p) {
    const Json& p = j["p"];
    if (!p.is_array() || p.size() != 3) return where + ": \"p\" must be an array of 3 numbers";
    for (int c = 0; c < 3; ++c)
      if (std::string e = read_number(p[c], where + ": p[" + std::to_string(c) + "]", &key->p[c]); !e.empty())
        return e;
    return "";
  }
  const Json& m = j["m"];
  if (!m.is_array() || m.size() != 16) return where + ": \"m\" must be an array of 16 numbers (row-major 4x4)";
  Eigen::Matrix4d matrix;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      if (std::string e = read_number(m[4 * r + c], where + ": m[" + std::to_string(4 * r + c) + "]", &matrix(r, c));
          !e.empty())
        return e;
  if ((matrix.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9)
    return where + ": \"m\" is not rigid (its last row must be 0 0 0 1)";
  const Eigen::Matrix3d r = matrix.topLeftCorner<3, 3>();
  if ((r.transpose() * r - Eigen::Matrix3d::Identity()).norm() > 1e-4 || r.determinant() < 0)
    return where + ": \"m\" is not rigid (its 3x3 part is not a rotation)";
  key->q = Eigen::Quaterniond(r).normalized();
  key->p = matrix.block<3, 1>(0, 3);
  return "";
}

// Cubic Hermite basis with tangents scaled by the segment length h.
template <typename V>
V hermite(const V& p0, const V& m0, const V& p1, const V& m1, double h, double s) {
  const double s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * h * m0 + (-2 * s3 + 3 * s2) * p1 + (s3 - s2) * h * m1;
}

}  // namespace

std::string Track::parse(std::string_view text, const Asset& asset, Track* out) {
  Json root;
  try {
    root = Json::parse(text.begin(), text.end());
  } catch (const Json::exception& e) {
    // parse_error, and out_of_range for a number beyond double's range
    // ("1e400"; found by fuzz_track, issue 14).
    return std::string("not valid JSON: ") + e.what();
  }
  if (!root.is_object()) return "the track must be a JSON object with \"handles\"";
  Track track;
  if (root.contains("loop")) {
    if (!root["loop"].is_boolean()) return "\"loop\" must be true or false";
    track.loop_ = root["loop"].get<bool>();
  }
  if (root.contains("interpolation")) {
    const Json& i = root["interpolation"];
    if (i == "linear") {
      track.interpolation_ = Interpolation::kLinear;
    } else if (i == "catmull_rom") {
      track.interpolation_ = Interpolation::kCatmullRom;
    } else {
      return "\"interpolation\" must be \"linear\" or \"catmull_rom\", not " + i.dump();
    }
  }
  if (!root.contains("handles") || !root["handles"].is_object()) return "no \"handles\" object";
  for (const auto& [name, keys] : root["handles"].items()) {
    TrackChannel channel;
    channel.name = name;
    channel.handle = asset.find_handle(name);
    if (channel.handle < 0)
      return "handle '" + name + "' is not in the asset (its handles: " + known_handles(asset) + ")";
    if (asset.handle_kind(static_cast<std::uint32_t>(channel.handle)) != asset::HandleKind::kTarget)
      return "handle '" + name + "' is frozen in the asset and cannot be driven";
    if (!keys.is_array() || keys.empty()) return "handle '" + name + "': needs a non-empty array of keys";
    for (std::size_t k = 0; k < keys.size(); ++k) {
      TrackKey key;
      bool transform = false;
      if (std::string e = parse_key(keys[k], key_name(name, k), &transform, &key); !e.empty()) return e;
      if (k == 0) {
        channel.transform = transform;
      } else if (transform != channel.transform) {
        return key_name(name, k) + ": mixes \"p\" and \"m\" keys in one handle";
      }
      if (k > 0 && !(key.t > channel.keys.back().t))
        return key_name(name, k) + ": time " + std::to_string(key.t) + " does not increase (previous key at " +
               std::to_string(channel.keys.back().t) + ")";
      channel.keys.push_back(key);
    }
    track.duration_ = std::max(track.duration_, channel.keys.back().t);
    track.channels_.push_back(std::move(channel));
  }
  if (track.channels_.empty()) return "\"handles\" is empty";
  for (const TrackChannel& c : track.channels_)
    if (c.keys.front().t < 0) return key_name(c.name, 0) + ": negative time";
  *out = std::move(track);
  return "";
}

std::string Track::from_examples(const Asset& asset, double seconds_per_example, Track* out) {
  if (asset.example_count() == 0) return "the asset has no examples";
  if (!(seconds_per_example > 0)) return "seconds per example must be > 0";
  const AssetLevel& level = asset.level(0);
  Track track;
  for (std::uint32_t h = 0; h < asset.handle_count(); ++h) {
    if (asset.handle_kind(h) != asset::HandleKind::kTarget) continue;
    const std::size_t first = asset.handle_first_vertex(h), count = asset.handle_shell_vertices(h).size();
    TrackChannel channel;
    channel.name = std::string(asset.handle_name(h));
    channel.handle = static_cast<std::int32_t>(h);
    for (std::uint32_t i = 0; i <= asset.example_count(); ++i) {
      const auto pose = level.model.example_positions(static_cast<std::int32_t>(i % asset.example_count()));
      TrackKey key;
      key.t = seconds_per_example * i;
      for (std::size_t k = first; k < first + count; ++k) key.p += pose[level.handle_vertices[k]];
      key.p /= static_cast<double>(count);
      channel.keys.push_back(key);
    }
    track.duration_ = channel.keys.back().t;
    track.channels_.push_back(std::move(channel));
  }
  if (track.channels_.empty()) return "the asset has no target handles";
  *out = std::move(track);
  return "";
}

std::string Track::load(const std::string& path, const Asset& asset, Track* out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return path + ": cannot open the track file";
  std::ostringstream s;
  s << in.rdbuf();
  if (std::string e = parse(s.str(), asset, out); !e.empty()) return path + ": " + e;
  return "";
}

void Track::evaluate(double time, std::vector<HandleTarget>* out) const {
  out->resize(channels_.size());
  for (std::size_t c = 0; c < channels_.size(); ++c) {
    const TrackChannel& ch = channels_[c];
    const std::vector<TrackKey>& keys = ch.keys;
    const auto n = static_cast<std::int64_t>(keys.size());
    const double t0 = keys.front().t;
    const bool periodic = loop_ && duration_ > 0 && n > 1;
    // Periodic: the keys repeat every duration_; a last key one period after
    // the first is the first key again and is dropped.
    std::int64_t m = n;
    if (periodic && keys.back().t - t0 >= duration_ * (1 - 1e-12)) m = n - 1;
    auto key_at = [&](std::int64_t i, double* t) -> const TrackKey& {
      if (!periodic) {
        const std::int64_t j = std::clamp<std::int64_t>(i, 0, n - 1);
        *t = keys[static_cast<std::size_t>(j)].t;
        return keys[static_cast<std::size_t>(j)];
      }
      const std::int64_t wraps = (i >= 0 ? i / m : -((-i + m - 1) / m));
      const std::int64_t j = i - wraps * m;
      *t = keys[static_cast<std::size_t>(j)].t + static_cast<double>(wraps) * duration_;
      return keys[static_cast<std::size_t>(j)];
    };
    double t = time;
    if (periodic) {
      t = t0 + std::fmod(time - t0, duration_);
      if (t < t0) t += duration_;
    } else {
      t = std::clamp(t, t0, keys.back().t);
    }
    // Segment [i, i+1] holding t.
    std::int64_t i = 0;
    while (i + 1 < (periodic ? m : n) && keys[static_cast<std::size_t>(i + 1)].t <= t) ++i;
    double ta = 0, tb = 0, tp = 0, tn = 0;
    const TrackKey& a = key_at(i, &ta);
    const TrackKey& b = key_at(i + 1, &tb);
    const TrackKey& before = key_at(i - 1, &tp);
    const TrackKey& after = key_at(i + 2, &tn);
    const double h = tb - ta;
    const double s = h > 0 ? std::clamp((t - ta) / h, 0.0, 1.0) : 0.0;

    HandleTarget& target = (*out)[c];
    target.handle = ch.handle;
    target.kind = ch.transform ? HandleTarget::Kind::kTransform : HandleTarget::Kind::kPoint;
    Vec3 p;
    Eigen::Quaterniond q;
    if (h <= 0) {
      p = a.p;
      q = a.q;
    } else if (interpolation_ == Interpolation::kLinear) {
      p = (1 - s) * a.p + s * b.p;
      q = a.q.slerp(s, b.q);
    } else {
      // Non-uniform Catmull–Rom: tangents from the neighbours' chords (one-sided at clamped ends).
      auto tangent = [](const Vec3& prev, double t_prev, const Vec3& next, double t_next) -> Vec3 {
        return t_next > t_prev ? Vec3((next - prev) / (t_next - t_prev)) : Vec3::Zero();
      };
      const Vec3 ma = tangent(before.p, tp, b.p, tb);
      const Vec3 mb = tangent(a.p, ta, after.p, tn);
      p = hermite(a.p, ma, b.p, mb, h, s);
      // Rotations: the same spline on sign-aligned quaternion coefficients, normalised.
      auto align = [](const Eigen::Vector4d& ref, Eigen::Vector4d v) { return ref.dot(v) < 0 ? Eigen::Vector4d(-v) : v; };
      const Eigen::Vector4d qa = a.q.coeffs();
      const Eigen::Vector4d qb = align(qa, b.q.coeffs());
      const Eigen::Vector4d qp = align(qa, before.q.coeffs());
      const Eigen::Vector4d qn = align(qb, after.q.coeffs());
      auto qtangent = [](const Eigen::Vector4d& prev, double t_prev, const Eigen::Vector4d& next, double t_next) {
        return t_next > t_prev ? Eigen::Vector4d((next - prev) / (t_next - t_prev)) : Eigen::Vector4d::Zero();
      };
      const Eigen::Vector4d qs = hermite(qa, qtangent(qp, tp, qb, tb), qb, qtangent(qa, ta, qn, tn), h, s);
      q = Eigen::Quaterniond(qs[3], qs[0], qs[1], qs[2]).normalized();
    }
    if (ch.transform) {
      target.transform.leftCols<3>() = q.toRotationMatrix();
      target.transform.col(3) = p;
    } else {
      target.point = p;
    }
  }
}

}  // namespace shellik::demo

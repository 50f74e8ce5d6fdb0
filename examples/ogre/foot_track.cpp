#include "foot_track.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

namespace shellik_ogre {
namespace {

using Json = nlohmann::json;

std::string read_number(const Json& j, const std::string& where, double* out) {
  if (!j.is_number()) return where + " is not a number";
  *out = j.get<double>();
  return std::isfinite(*out) ? "" : where + " is not finite";
}

std::string parse_channel(const std::string& name, const Json& keys, FootTrack::Channel* c) {
  if (!keys.is_array() || keys.empty()) return "handle '" + name + "' needs a non-empty array of keys";
  for (std::size_t k = 0; k < keys.size(); ++k) {
    const std::string where = "handle '" + name + "', key " + std::to_string(k);
    const Json& key = keys[k];
    if (!key.is_object() || !key.contains("t")) return where + ": a key is {\"t\": seconds, \"p\": [x, y, z]}";
    if (key.contains("m")) return where + ": transform keys (\"m\") are not supported by this sample";
    if (!key.contains("p") || !key["p"].is_array() || key["p"].size() != 3)
      return where + ": \"p\" must be an array of 3 numbers";
    double t = 0;
    shellik::Vec3 p;
    if (std::string e = read_number(key["t"], where + ": t", &t); !e.empty()) return e;
    for (int i = 0; i < 3; ++i)
      if (std::string e = read_number(key["p"][i], where + ": p[" + std::to_string(i) + "]", &p[i]); !e.empty())
        return e;
    if (t < 0) return where + ": negative time";
    if (!c->t.empty() && !(t > c->t.back())) return where + ": time does not increase";
    c->t.push_back(t);
    c->p.push_back(p);
  }
  return "";
}

std::string parse(const std::string& text, const shellik::Asset& asset, bool* loop, bool* catmull_rom,
                  std::vector<FootTrack::Channel>* channels) {
  Json root;
  try {
    root = Json::parse(text);
  } catch (const Json::exception& e) {
    return std::string("not valid JSON: ") + e.what();
  }
  if (!root.is_object() || !root.contains("handles") || !root["handles"].is_object())
    return "the track must be a JSON object with a \"handles\" object";
  if (root.contains("loop")) {
    if (!root["loop"].is_boolean()) return "\"loop\" must be true or false";
    *loop = root["loop"].get<bool>();
  }
  if (root.contains("interpolation")) {
    const Json& i = root["interpolation"];
    if (i != "linear" && i != "catmull_rom") return "\"interpolation\" must be \"linear\" or \"catmull_rom\"";
    *catmull_rom = i == "catmull_rom";
  }
  for (const auto& [name, keys] : root["handles"].items()) {
    FootTrack::Channel c;
    c.name = name;
    c.handle = asset.find_handle(name);
    if (c.handle < 0) return "handle '" + name + "' is not in the asset";
    if (asset.handle_kind(static_cast<std::uint32_t>(c.handle)) != shellik::asset::HandleKind::kTarget)
      return "handle '" + name + "' is frozen in the asset and cannot be driven";
    if (std::string e = parse_channel(name, keys, &c); !e.empty()) return e;
    channels->push_back(std::move(c));
  }
  if (channels->empty()) return "\"handles\" is empty";
  return "";
}

// Cubic Hermite on [a, b] with tangents ma, mb (per second) over a segment h seconds long.
shellik::Vec3 hermite(const shellik::Vec3& a, const shellik::Vec3& ma, const shellik::Vec3& b,
                      const shellik::Vec3& mb, double h, double s) {
  const double s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * a + (s3 - 2 * s2 + s) * h * ma + (-2 * s3 + 3 * s2) * b + (s3 - s2) * h * mb;
}

}  // namespace

std::string FootTrack::load(const std::string& path, const shellik::Asset& asset, FootTrack* out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return path + ": cannot open the track file";
  std::ostringstream text;
  text << in.rdbuf();
  FootTrack track;
  if (std::string e = parse(text.str(), asset, &track.loop_, &track.catmull_rom_, &track.channels_); !e.empty())
    return path + ": " + e;
  for (const Channel& c : track.channels_) track.duration_ = std::max(track.duration_, c.t.back());
  *out = std::move(track);
  return "";
}

shellik::Vec3 FootTrack::evaluate(const Channel& c, double time) const {
  const std::size_t n = c.t.size();
  if (n == 1) return c.p[0];
  // Looping: a last key one period after the first closes the loop; it is
  // the first key again, so the keys repeat every `period` from the first.
  const bool periodic = loop_ && duration_ > c.t[0];
  const double period = duration_ - c.t[0];
  const std::size_t m = periodic && c.t[n - 1] >= duration_ ? n - 1 : n;  // distinct keys of one period
  double t = time;
  if (periodic) {
    t = c.t[0] + std::fmod(time - c.t[0], period);
    if (t < c.t[0]) t += period;
  } else {
    t = std::clamp(t, c.t[0], c.t[n - 1]);
  }
  // Key i (any integer) with its time, unrolled over the periods when looping.
  auto key = [&](std::ptrdiff_t i, double* ti) -> const shellik::Vec3& {
    if (!periodic) {
      const auto j = static_cast<std::size_t>(std::clamp<std::ptrdiff_t>(i, 0, static_cast<std::ptrdiff_t>(n) - 1));
      *ti = c.t[j];
      return c.p[j];
    }
    const auto mm = static_cast<std::ptrdiff_t>(m);
    const std::ptrdiff_t wraps = i >= 0 ? i / mm : -((-i + mm - 1) / mm);
    const auto j = static_cast<std::size_t>(i - wraps * mm);
    *ti = c.t[j] + static_cast<double>(wraps) * period;
    return c.p[j];
  };
  std::ptrdiff_t i = 0;
  const auto last = static_cast<std::ptrdiff_t>(periodic ? m : n) - 1;
  while (i < last && c.t[static_cast<std::size_t>(i + 1)] <= t) ++i;
  double ta = 0, tb = 0, tp = 0, tn = 0;
  const shellik::Vec3& a = key(i, &ta);
  const shellik::Vec3& b = key(i + 1, &tb);
  const double h = tb - ta;
  if (!(h > 0)) return a;
  const double s = std::clamp((t - ta) / h, 0.0, 1.0);
  if (!catmull_rom_) return (1 - s) * a + s * b;
  const shellik::Vec3& before = key(i - 1, &tp);
  const shellik::Vec3& after = key(i + 2, &tn);
  // Non-uniform Catmull–Rom: each key's tangent from its neighbours' chord.
  const shellik::Vec3 ma = tb > tp ? shellik::Vec3((b - before) / (tb - tp)) : shellik::Vec3::Zero();
  const shellik::Vec3 mb = tn > ta ? shellik::Vec3((after - a) / (tn - ta)) : shellik::Vec3::Zero();
  return hermite(a, ma, b, mb, h, s);
}

void FootTrack::evaluate(double time, std::vector<shellik::Vec3>* points) const {
  points->resize(channels_.size());
  for (std::size_t c = 0; c < channels_.size(); ++c) (*points)[c] = evaluate(channels_[c], time);
}

double FootTrack::stance_speed() const {
  // A foot is planted around its lowest key: its backward speed there, from
  // the spline itself (central difference), averaged over the feet.
  double sum = 0;
  for (const Channel& c : channels_) {
    std::size_t low = 0;
    for (std::size_t k = 1; k < c.p.size(); ++k)
      if (c.p[k].y() < c.p[low].y()) low = k;
    const double dt = 1e-3;
    sum += (evaluate(c, c.t[low] - dt).z() - evaluate(c, c.t[low] + dt).z()) / (2 * dt);
  }
  return std::max(0.0, sum / static_cast<double>(channels_.size()));
}

}  // namespace shellik_ogre

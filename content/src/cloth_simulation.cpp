#include "cloth_simulation.h"

#include <algorithm>
#include <utility>

namespace shellik::content::detail {

ClothIntegrator::ClothIntegrator(ClothModel model, std::vector<std::int32_t> pinned, WindField wind, PinnedPath path)
    : model_(std::move(model)), pinned_(std::move(pinned)), wind_(std::move(wind)), path_(std::move(path)) {
  force_.resize(model_.mass.size());
  pinned_x_.resize(pinned_.size());
  pinned_v_.resize(pinned_.size());
  wind_at_triangle_.assign(model_.triangles.size(), Vec3::Zero());
  model_.wind_interval = std::max<std::int32_t>(model_.wind_interval, 1);
  is_pinned_.assign(model_.mass.size(), 0);
  for (std::int32_t p : pinned_) is_pinned_[static_cast<std::size_t>(p)] = 1;
}

void ClothIntegrator::accumulate_forces(const ClothState& state) {
  const auto& x = state.x;
  const auto& v = state.v;
  for (std::size_t i = 0; i < force_.size(); ++i)
    force_[i] = model_.mass[i] * (model_.gravity - model_.air_drag * v[i]);
  for (const Spring& s : model_.springs) {
    const auto a = static_cast<std::size_t>(s.a), b = static_cast<std::size_t>(s.b);
    const Vec3 d = x[b] - x[a];
    const double length = d.norm();
    if (!(length > 1e-12)) continue;
    const Vec3 dir = d / length;
    const double f = s.stiffness * (length - s.rest) + s.damping * (v[b] - v[a]).dot(dir);
    force_[a] += f * dir;
    force_[b] -= f * dir;
  }
  if (model_.wind_pressure <= 0.0) return;
  const bool sample = steps_since_wind_ < 0 || steps_since_wind_ >= model_.wind_interval;
  if (sample) steps_since_wind_ = 0;
  ++steps_since_wind_;
  for (std::size_t ti = 0; ti < model_.triangles.size(); ++ti) {
    const Triangle& t = model_.triangles[ti];
    const auto i = static_cast<std::size_t>(t[0]), j = static_cast<std::size_t>(t[1]), k = static_cast<std::size_t>(t[2]);
    const Vec3 cross = (x[j] - x[i]).cross(x[k] - x[i]);
    const double twice_area = cross.norm();
    if (!(twice_area > 1e-18)) continue;
    const Vec3 n = cross / twice_area;
    if (sample) wind_at_triangle_[ti] = wind_(state.time, (x[i] + x[j] + x[k]) / 3.0);
    const Vec3 relative = wind_at_triangle_[ti] - (v[i] + v[j] + v[k]) / 3.0;
    const Vec3 f = (model_.wind_pressure * 0.5 * twice_area * relative.dot(n) / 3.0) * n;
    force_[i] += f;
    force_[j] += f;
    force_[k] += f;
  }
}

void ClothIntegrator::advance(ClothState* state, double h, std::int64_t steps) {
  for (std::int64_t s = 0; s < steps; ++s) {
    accumulate_forces(*state);
    for (std::size_t i = 0; i < force_.size(); ++i) {
      if (is_pinned_[i]) continue;
      state->v[i] += (h / model_.mass[i]) * force_[i];
      state->x[i] += h * state->v[i];
    }
    state->time += h;
    path_(state->time, pinned_x_, pinned_v_);
    for (std::size_t p = 0; p < pinned_.size(); ++p) {
      state->x[static_cast<std::size_t>(pinned_[p])] = pinned_x_[p];
      state->v[static_cast<std::size_t>(pinned_[p])] = pinned_v_[p];
    }
  }
}

}  // namespace shellik::content::detail

// The four foot handles of a Sumner quadruped (up +y, forward +z) as the bake
// tests use them: one handle per foot, the lowest vertex of each quadrant,
// named foot_fl, foot_fr, foot_bl, foot_br (handles 0..3 in that order).
// Header-only: only tests that link the baker include it.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "shellik/baker/bake.h"
#include "shellik/content/selection.h"

namespace shellik::testing {

inline constexpr const char* kFootNames[4] = {"foot_fl", "foot_fr", "foot_bl", "foot_br"};

inline baker::BakeDescription feet_description(const std::array<std::int32_t, 4>& feet,
                                               std::vector<std::int32_t> levels = {500, 150}) {
  baker::BakeDescription d;
  d.levels = std::move(levels);
  for (int f = 0; f < 4; ++f) {
    baker::HandleSpec h;
    h.name = kFootNames[f];
    h.vertices = {feet[static_cast<std::size_t>(f)]};
    d.handles.push_back(h);
  }
  return d;
}

inline baker::BakeDescription feet_description(const PoseSet& poses, std::vector<std::int32_t> levels) {
  return feet_description(content::lowest_vertex_per_quadrant(poses.rest, Vec3::UnitY(), Vec3::UnitZ()),
                          std::move(levels));
}

}  // namespace shellik::testing

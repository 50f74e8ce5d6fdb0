// Distances between two poses of one mesh, optionally after the best rigid
// alignment (Kabsch), for "reproduces example i up to a rigid motion".
#pragma once

#include <span>
#include <vector>

#include "shellik/types.h"

namespace shellik::testing {

struct PoseDistance {
  double mean = 0.0, max = 0.0, rms = 0.0;
};

PoseDistance pose_distance(std::span<const Vec3> a, std::span<const Vec3> b);
// a rigidly aligned onto b (rotation + translation, no scale), then compared.
PoseDistance aligned_pose_distance(std::span<const Vec3> a, std::span<const Vec3> b);
std::vector<Vec3> rigidly_aligned(std::span<const Vec3> a, std::span<const Vec3> b);

}  // namespace shellik::testing

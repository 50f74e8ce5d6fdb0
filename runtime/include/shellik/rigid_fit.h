// The rotation and translation that best map one point set onto another in
// least squares (Kabsch; reflections excluded). Used to register example
// poses to the rest pose, and to compare poses up to a rigid motion.
#pragma once

#include <span>

#include <Eigen/Geometry>

#include "shellik/export.h"
#include "shellik/types.h"

namespace shellik {

// Returns T with Σ |T(from_i) − to_i|² minimal over rotations and translations.
// Needs from.size() == to.size() > 0; degenerate sets give some minimiser.
SHELLIK_API Eigen::Isometry3d best_rigid_motion(std::span<const Vec3> from, std::span<const Vec3> to);

}  // namespace shellik

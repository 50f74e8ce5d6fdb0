// The baselines the measured tests compare the shell against.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "shellik/pose_set.h"
#include "shellik/types.h"

namespace shellik::testing {

// The classic linear MeshIK answer: x(α) = rest + Σ α_i (X_i − rest), the
// examples blended with α fitted to the handle targets in least squares (a
// tiny ridge, 1e-3, for conditioning). Pass registered examples: the blend
// depends on where the file placed them.
std::vector<Vec3> linear_blend_fit(const PoseSet& poses, std::span<const std::int32_t> handles,
                                   std::span<const Vec3> targets);

}  // namespace shellik::testing

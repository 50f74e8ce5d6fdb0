// Reproducing an example through the whole runtime: an Instance at α = e_i
// with its handles on example i, solved and upsampled, against example i's
// render mesh. What "the asset reproduces its examples" means in the tests.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "shellik/asset.h"
#include "shellik/instance.h"

namespace shellik::testing {

struct RenderError {
  double mean = 0, max = 0;  // in bbox diagonals
};

RenderError compare(std::span<const Float3> got, std::span<const Vec3> want, double diagonal);

// The handles' targets: each target handle's centroid in `pose` (render
// vertices), through the asset's render-to-shell map.
std::vector<HandleTarget> handle_targets_at(const Asset& asset, std::span<const Vec3> pose);

// Poses an instance of `level` at α = e_i (α not solved), the handles on
// example i, solved to convergence, and compares its render mesh with
// `examples[i]`.
RenderError reproduce_example(const Asset& asset, const std::vector<std::vector<Vec3>>& examples, std::uint32_t level,
                              std::size_t i);

}  // namespace shellik::testing

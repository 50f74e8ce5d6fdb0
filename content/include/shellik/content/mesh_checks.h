// Geometric checks for generated content, beyond MeshTopology's combinatorial
// ones.
#pragma once

#include <cstdint>
#include <span>

#include "shellik/types.h"

namespace shellik::content {

// Pairs of triangles that share no vertex and intersect (an edge of one
// crosses the other). Candidate pairs come from a uniform grid of the
// triangles' bounding boxes, so this is fast for a few thousand triangles.
std::int64_t count_self_intersections(std::span<const Vec3> positions, std::span<const Triangle> triangles);

// The smallest triangle area divided by the mean one (0 for an empty mesh).
double min_relative_triangle_area(std::span<const Vec3> positions, std::span<const Triangle> triangles);

}  // namespace shellik::content

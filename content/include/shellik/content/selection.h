// Vertex selection helpers: pick handle vertices or regions (a bar's bottom
// ring, its top cap, a creature's feet) by position. Results are vertex indices
// in increasing order.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "shellik/types.h"

namespace shellik::content {

// Indices of the vertices for which predicate(position) is true.
std::vector<std::int32_t> select_vertices(std::span<const Vec3> positions,
                                          const std::function<bool(const Vec3&)>& predicate);

// Vertices whose axial coordinate t = p . axis_hat is below (strictly less
// than) / above (strictly greater than) `value`. Pick `value` between two rings,
// e.g. half a ring spacing, to get exactly one ring or cap. A zero axis selects
// nothing.
std::vector<std::int32_t> vertices_with_axis_coord_below(std::span<const Vec3> positions,
                                                         const Vec3& axis, double value);
std::vector<std::int32_t> vertices_with_axis_coord_above(std::span<const Vec3> positions,
                                                         const Vec3& axis, double value);

// The vertex closest to `point` (the lowest index on ties); kNoVertex if empty.
std::int32_t nearest_vertex(std::span<const Vec3> positions, const Vec3& point);

// Mean position of the given vertices (zero if `indices` is empty). Indices
// must be valid.
Vec3 centroid(std::span<const Vec3> positions, std::span<const std::int32_t> indices);

// One vertex per foot of a four-legged creature standing on a ground plane,
// e.g. for the four foot handles of the IK demo. Heights are h = p . up_hat;
// the ground plane's directions are forward (made orthogonal to up) and
// side = up x forward (the creature's left when it faces +forward).
//   1. The ground set is every vertex within ground_fraction of the shape's
//      height range above its lowest vertex. The ground plane is split into
//      four quadrants about the centre of the ground set's extent along
//      forward and side (the midpoint, so a foot with more vertices does not
//      pull the split towards itself).
//   2. In each quadrant, the contact patch is every vertex within
//      contact_fraction of the height range above that quadrant's lowest
//      vertex; the result is the patch vertex nearest the patch's centroid
//      (flat soles have many equally low vertices: this picks the middle one).
// Order: (front-left, front-right, back-left, back-right), front = +forward,
// left = +side. A quadrant with no vertex gives kNoVertex, as does a zero up or
// a forward parallel to up.
std::array<std::int32_t, 4> lowest_vertex_per_quadrant(std::span<const Vec3> positions,
                                                       const Vec3& up, const Vec3& forward,
                                                       double ground_fraction = 0.1,
                                                       double contact_fraction = 0.005);

}  // namespace shellik::content

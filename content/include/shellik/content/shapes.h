// The project's own test shapes, generated procedurally so that the demo and the
// core tests run on a fresh machine with no third-party data.
//
// Every shape is a closed, 2-manifold, genus-0 triangle mesh with consistent
// outward orientation: for every triangle (a, b, c) the normal (b - a) x (c - a)
// points out of the enclosed volume. Tubes are closed at both ends by
// triangulating the rim polygon itself (a zig-zag strip across the rim ring),
// with no extra centre vertex, so every vertex lies on a ring.
//
// Vertex numbering of a tube: ring k (0 = start), segment j (0 at the ring
// frame's normal direction, increasing counter-clockwise about the tangent):
//   index = k * segments + j
#pragma once

#include <cstdint>

#include "shellik/pose_set.h"

namespace shellik::content {

// A straight cylinder along +z from z = 0 to z = length, centred on the z axis.
// Segment j of every ring lies at angle 2*pi*j/segments from +x towards +y.
struct BarParams {
  double length = 4.0;
  double radius = 0.5;
  std::int32_t segments = 12;  // vertices around each ring, >= 3
  std::int32_t rings = 33;     // rings along z including both rims, >= 2 (evenly spaced)
};

// A tube of circular cross-section swept along a helix about +z:
//   centre(u) = (R cos u, R sin u, pitch * u / (2 pi)),  u in [0, 2 pi turns],
// with the cross-section in the centreline's Frenet normal/binormal plane
// (the normal points at the helix axis). The defaults give the paper's helix
// size, 51 rings x 12 segments = 612 vertices, and no self-intersection:
// the tube radius is well below both the centreline's curvature radius
// (R + pitch^2 / (4 pi^2 R)) and half the pitch.
struct HelixParams {
  double helix_radius = 1.0;  // R: centreline distance from the z axis
  double pitch = 1.2;         // rise along z per full turn
  double turns = 2.0;
  double tube_radius = 0.25;
  std::int32_t segments = 12;  // >= 3
  std::int32_t rings = 51;     // >= 2, evenly spaced in arc length
};

// Invalid parameters (counts below the minimum, non-positive or non-finite
// sizes; for the helix also tube_radius >= half the pitch or >= the curvature
// radius, which would self-intersect) give an empty PoseSet, which
// MeshTopology::build rejects as kEmptyMesh. Both return no examples.
PoseSet make_bar(const BarParams& params = {});
PoseSet make_helix(const HelixParams& params = {});

// The bar with example poses (names in PoseSet::names, in this order):
//   "bend_90"     bend towards +x by 90 degrees over z in [L/4, 3L/4]
//   "bend_180"    the same bend by 180 degrees
//   "twist_90"    twist about the z axis, 0 at z = 0 growing to 90 degrees at z = L
//   "stretch_1.3" axial stretch by 1.3 over z in [L/4, 3L/4] (the top moves up 0.15 L)
// (L = params.length). With the default parameters none of them self-intersects;
// a much thicker bar may under "bend_180".
PoseSet make_bar_pose_set(const BarParams& params = {});

// The helix with example poses:
//   "stretch_1.3"  the whole helix stretched along z by 1.3 (pitch x 1.3)
//   "compress_0.7" compressed along z to 0.7
//   "twist_90"     twist about the z axis growing from 0 at the bottom to
//                  90 degrees at the top (the coil winds a quarter turn further)
PoseSet make_helix_pose_set(const HelixParams& params = {});

}  // namespace shellik::content

// Classic space deformers that turn a rest shape into example poses. They work
// on any vertex list (the project's bar and helix, or a static mesh from the
// shared data) and return new positions; connectivity is untouched.
//
// Conventions shared by all three:
//   - `axis` (or `axis_dir`) is normalised internally; only its direction matters.
//   - The axial coordinate of a point is t = (p - origin) . axis_hat.
//   - [t_min, t_max] is the deformed range. Points with t <= t_min are unchanged;
//     points with t >= t_max move rigidly with the end of the range, so the
//     result is continuous (and, for bend and twist, C1 along the axis).
//   - Angles are in radians, positive by the right-hand rule where a rotation
//     axis is involved.
//   - Degenerate input (zero or non-finite axis, t_max <= t_min, bend_dir
//     parallel to the axis, non-finite angle/factor) returns an unchanged copy.
#pragma once

#include <span>
#include <vector>

#include "shellik/types.h"

namespace shellik::content {

// Bends the range [t_min, t_max] into a circular arc of total turning angle
// `angle` in the plane spanned by axis_dir and bend_dir (bend_dir is made
// orthogonal to axis_dir first; only its direction matters). A positive angle
// curls the shape towards +bend_dir. The arc's radius is
// R = (t_max - t_min) / angle, centred at origin + t_min * axis + R * bend.
// The neutral fibre is the line through `origin` along the axis: lengths along
// it (and along any fibre at zero bend_dir offset) are preserved exactly, and a
// fibre at bend_dir offset u is scaled by (R - u) / R (the inside of the bend
// shortens). Beyond t_max the shape continues tangentially: its axis direction
// there is axis_dir rotated by `angle` towards bend_dir. The component of a
// point orthogonal to both directions is unchanged.
std::vector<Vec3> bend(std::span<const Vec3> positions, const Vec3& axis_origin,
                       const Vec3& axis_dir, const Vec3& bend_dir, double angle, double t_min,
                       double t_max);

// Rotates each point about the line (origin, axis) by an angle that grows
// linearly from 0 at t_min to `angle` at t_max (constant `angle` beyond t_max).
// Distances to the axis and axial coordinates are preserved.
std::vector<Vec3> twist(std::span<const Vec3> positions, const Vec3& origin, const Vec3& axis,
                        double angle, double t_min, double t_max);

// Scales the axial coordinate by `factor` inside [t_min, t_max]:
//   t' = t                                   for t <= t_min
//   t' = t_min + factor * (t - t_min)         inside the range
//   t' = t + (factor - 1) * (t_max - t_min)   beyond t_max (shifted)
// The components orthogonal to the axis are unchanged. factor must be > 0.
std::vector<Vec3> stretch(std::span<const Vec3> positions, const Vec3& origin, const Vec3& axis,
                          double factor, double t_min, double t_max);

}  // namespace shellik::content

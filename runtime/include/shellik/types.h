// Basic value types shared by every part of the runtime.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products

namespace shellik {

// The solver works in double precision: Gauss–Newton on thin shells squares the
// condition number (JᵀJ), and float loses the bending terms of short edges.
using Vec3 = Eigen::Vector3d;
using Triangle = std::array<std::int32_t, 3>;
// Two vertices joined by a glue edge (topology.h): a length term, no triangle.
using VertexPair = std::array<std::int32_t, 2>;

// -1 marks "no vertex": the missing fourth vertex of a boundary edge's stencil.
inline constexpr std::int32_t kNoVertex = -1;

}  // namespace shellik

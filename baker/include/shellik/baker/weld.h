// Welding for the shell problem (issue 3, item 1): glTF splits a vertex
// wherever UVs or normals are discontinuous, which cuts the surface open. The
// shell needs the closed surface, the render mesh needs its seams, so the
// baker welds vertices whose positions are bit-identical in the rest pose and
// in every example and keeps the map back to the render vertices.
#pragma once

#include <cstdint>
#include <vector>

#include "shellik/pose_set.h"
#include "shellik/status.h"

namespace shellik::baker {

struct WeldedMesh {
  PoseSet shell;                               // welded poses, triangles in shell indices
  std::vector<std::uint32_t> render_to_shell;  // per render vertex
  std::vector<std::uint32_t> shell_to_render;  // per shell vertex: its first render vertex
  std::vector<std::int32_t> shell_triangle;    // per render triangle: its shell triangle, -1 if dropped
  std::int32_t dropped_triangles = 0;          // triangles that welding made degenerate
};

// Shell vertices are numbered in the order of their first render vertex, so
// the result is deterministic and a mesh without seams keeps its numbering.
Status weld_bit_identical(const PoseSet& render, WeldedMesh* out);

}  // namespace shellik::baker

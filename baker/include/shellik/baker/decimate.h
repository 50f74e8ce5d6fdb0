// Multi-pose mesh decimation (DESIGN.md §5): half-edge collapses ordered by the
// sum over all poses of each pose's quadric error, so the coarse mesh is good
// in every pose at once. Coarse vertices are a subset of the fine vertices
// (a half-edge collapse u -> v removes u and keeps v where it is, in every
// pose). A collapse is refused when it would break the manifold (link
// condition), flip or crush a triangle in any pose, move a locked vertex
// (handles) or a boundary vertex (the boundary shape is kept).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "shellik/pose_set.h"
#include "shellik/status.h"

namespace shellik::baker {

struct DecimateOptions {
  std::int32_t target_vertices = 500;
  std::span<const std::int32_t> locked;  // fine vertices that must survive
  // A surviving triangle must keep at least this fraction of its normal
  // direction (cosine) and this fraction of its smallest area over the poses.
  double min_normal_cosine = 0.2;
  double min_area_ratio = 1e-3;
};

struct DecimatedMesh {
  std::vector<std::int32_t> fine_vertex;  // per coarse vertex: its fine index (ascending)
  std::vector<std::int32_t> coarse_of_fine;  // per fine vertex: coarse index or -1
  // Per pose (rest first, then the examples): the sum of the quadric errors of
  // the collapses, the bake report's "decimation error".
  std::vector<double> pose_error;
  // The coarse rest and example poses; poses.triangles is the coarse
  // connectivity in coarse indices, orientation kept.
  PoseSet poses;
};

// Decimates `fine` (validated first with MeshTopology) towards
// options.target_vertices. Stops early, without error, when no valid collapse
// is left; the result then has more vertices than asked (say so in reports).
// Deterministic: ties are broken by vertex index.
Status decimate(const PoseSet& fine, const DecimateOptions& options, DecimatedMesh* out);

}  // namespace shellik::baker

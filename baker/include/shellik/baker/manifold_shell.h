// A manifold shell for any welded mesh (issue 16, item 2): the least change
// that makes the triangles a manifold, consistently oriented surface, so that
// MeshTopology accepts it. The render mesh is untouched: it stays bound to
// the shell through render_to_shell, which now names one copy of a split
// vertex. What the split cut apart is tied back by glue edges (glue.h).
//
// The rule (docs/DECISIONS.md, "Non-manifold meshes and parts"):
//  - an edge with two triangles that traverse it in opposite directions is
//    kept;
//  - at an edge with three or more triangles (a fin, a T-junction, two closed
//    parts touching along an edge) or two that traverse it the same way, the
//    triangles are sorted by their angle around the edge, and each one that
//    traverses it forwards is paired with its neighbour on the side its normal
//    points away from, when that one traverses it backwards: the two faces of
//    one solid's wedge stay joined, everything else is cut;
//  - then every vertex gets one copy per fan of triangles that the kept edges
//    join: a bow-tie vertex (two parts touching at a point) and the ends of a
//    cut edge are split.
// Repeated until nothing changes (a cut can leave a new bow-tie behind).
#pragma once

#include <cstdint>
#include <vector>

#include "shellik/baker/weld.h"
#include "shellik/status.h"

namespace shellik::baker {

struct ManifoldReport {
  std::int32_t cut_edges = 0;        // non-manifold or wrongly oriented edges, counted in the welded mesh
  std::int32_t split_vertices = 0;   // welded vertices that got more than one copy
  std::int32_t added_vertices = 0;   // copies added (shell vertices after − before)
  std::int32_t passes = 0;           // rounds until nothing changed (1 for a manifold mesh)
};

// Rewrites welded->shell (vertices appended, triangles renumbered),
// render_to_shell (each render vertex to the copy most of its triangles use)
// and shell_to_render (a copy names its original's render vertex).
// `welded_vertex` gets, per shell vertex afterwards, the welded vertex it was
// copied from (the identity where nothing was split): the copy groups glue.h
// ties together. A manifold mesh comes back unchanged.
// kNonManifoldEdge if a configuration survives the passes (the message names
// the edge); the split shell is checked with MeshTopology before returning.
Status make_manifold(const PoseSet& render, WeldedMesh* welded, std::vector<std::int32_t>* welded_vertex,
                     ManifoldReport* report);

}  // namespace shellik::baker

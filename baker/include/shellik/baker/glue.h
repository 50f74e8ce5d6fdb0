// Glue edges for one level of the shell (issue 16, item 2): length terms
// (topology.h) that tie together what the shell's triangles do not.
//  - Split copies (manifold_shell.h): each copy of a vertex is joined to the
//    one-ring of every other copy, so the cut closes the way the examples
//    have it (a zero-length tie has no length to blend).
//  - Parts: every connected piece without a handle is glued to the nearest
//    held piece (or, without handles, the largest), nearest first, so that
//    none floats free in the shell energy. A part is glued at up to
//    `anchors` of its vertices, spread over the side that faces the body,
//    each to its `partners` nearest body vertices: the anchors' distances fix
//    the part's rigid motion, and their example lengths make it follow the
//    body the way the examples do.
// A function of the level's own mesh, so each level of the hierarchy gets its
// own from its decimated mesh (docs/DECISIONS.md, "Non-manifold meshes and
// parts").
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "shellik/status.h"
#include "shellik/types.h"

namespace shellik::baker {

struct GlueOptions {
  std::int32_t anchors = 8;   // per glued part
  std::int32_t partners = 3;  // body vertices per anchor
};

struct GlueResult {
  std::vector<VertexPair> edges;  // copy ties first, then parts, each pair (min, max)
  std::int32_t copy_edges = 0;
  std::int32_t components = 0;     // connected pieces of the triangles alone
  std::int32_t glued_parts = 0;    // pieces glued to another
};

// `copy_group` per vertex: vertices with the same value are copies of one
// point (the welded vertex manifold_shell.h split); `held` lists the handle
// vertices. Deterministic. kInvalidArgument if the spans disagree.
Status build_glue(std::span<const Vec3> rest, std::span<const Triangle> triangles,
                  std::span<const std::int32_t> copy_group, std::span<const std::int32_t> held,
                  const GlueOptions& options, GlueResult* out);

}  // namespace shellik::baker

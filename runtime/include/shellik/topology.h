// Mesh connectivity for the discrete shell: the edges, each with the 4-vertex
// stencil of its dihedral angle, and the checks that make a triangle list a
// usable shell (manifold, consistently oriented, no degenerate or unused parts).
#pragma once

#include <span>
#include <vector>

#include "shellik/export.h"
#include "shellik/status.h"
#include "shellik/types.h"
#include "shellik/allocator.h"

namespace shellik {

// Stencil of one undirected edge (p1, p2), oriented so that the triangle
// (p0, p1, p2) traverses p1 -> p2 and the triangle (p3, p2, p1) traverses p2 -> p1.
// For a boundary edge p3 == kNoVertex and only the length term exists.
struct EdgeStencil {
  std::int32_t p0, p1, p2, p3;
  bool interior() const { return p3 != kNoVertex; }
};

class SHELLIK_API MeshTopology {
 public:
  // Validates the triangle list and builds the edge stencils. Edges are ordered
  // by (min vertex, max vertex), so the result is deterministic.
  static Status build(std::int32_t vertex_count, std::span<const Triangle> triangles,
                      MeshTopology* out);

  std::int32_t vertex_count() const { return vertex_count_; }
  std::span<const Triangle> triangles() const { return triangles_; }
  std::span<const EdgeStencil> edges() const { return edges_; }
  std::int32_t boundary_edge_count() const { return boundary_edge_count_; }

 private:
  std::int32_t vertex_count_ = 0;
  std::int32_t boundary_edge_count_ = 0;
  Vector<Triangle> triangles_;
  Vector<EdgeStencil> edges_;
};

}  // namespace shellik

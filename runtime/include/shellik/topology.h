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
// For a boundary edge p3 == kNoVertex and only the length term exists. A glue
// edge (below) has p0 == p3 == kNoVertex: a length term between two vertices
// that share no triangle.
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
  // The same, plus glue edges: pairs of vertices that share no triangle, held
  // together by a length term only. The baker adds them where it split a
  // non-manifold mesh into a manifold shell, and between parts (separate
  // pieces) so that none floats free (docs/DECISIONS.md, "Non-manifold meshes
  // and parts"). They follow the mesh edges in edges(), in the given order,
  // each stored as (min, max); a pair out of range, repeated, joining a vertex
  // to itself or already joined by a triangle's edge is refused.
  static Status build(std::int32_t vertex_count, std::span<const Triangle> triangles,
                      std::span<const VertexPair> glue, MeshTopology* out);

  std::int32_t vertex_count() const { return vertex_count_; }
  std::span<const Triangle> triangles() const { return triangles_; }
  // Every edge: the triangles' edges first, then the glue edges.
  std::span<const EdgeStencil> edges() const { return edges_; }
  std::int32_t mesh_edge_count() const { return static_cast<std::int32_t>(edges_.size()) - glue_edge_count_; }
  std::span<const EdgeStencil> mesh_edges() const { return {edges_.data(), static_cast<std::size_t>(mesh_edge_count())}; }
  std::int32_t glue_edge_count() const { return glue_edge_count_; }
  std::span<const EdgeStencil> glue_edges() const {
    return {edges_.data() + mesh_edge_count(), static_cast<std::size_t>(glue_edge_count_)};
  }
  std::int32_t boundary_edge_count() const { return boundary_edge_count_; }

 private:
  std::int32_t vertex_count_ = 0;
  std::int32_t boundary_edge_count_ = 0;
  std::int32_t glue_edge_count_ = 0;
  Vector<Triangle> triangles_;
  Vector<EdgeStencil> edges_;
};

}  // namespace shellik

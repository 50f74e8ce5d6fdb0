// The immutable description of one discrete-shell problem (DESIGN.md §3):
// topology, rest and example features, and the dimensionless per-edge weights.
// One ShellModel is shared by any number of solver instances on any threads.
#pragma once

#include <span>
#include <vector>

#include "shellik/export.h"
#include "shellik/pose_set.h"
#include "shellik/status.h"
#include "shellik/topology.h"
#include "shellik/types.h"
#include "shellik/allocator.h"

namespace shellik {

struct ShellModelDesc {
  std::span<const Vec3> rest;
  std::span<const Triangle> triangles;
  // Example poses, each rest.size() vertices. Empty: pure deformation.
  std::span<const std::vector<Vec3>> examples;
  // Optional per-vertex stiffness factor (local stiffness control), > 0.
  // An edge's factor is the mean of its two vertices'. Empty: all 1.
  std::span<const double> vertex_stiffness;
  // A hinge whose angle in some example differs from the rest angle by more
  // than pi - bend_drop_margin gets no bending term: near ±pi the wrapped
  // difference cannot tell a fold forwards from a fold backwards.
  double bend_drop_margin = 0.3;
  // Glue edges (topology.h): length terms between vertices that share no
  // triangle, weighted like an edge (k_e / L_e²) times glue_stiffness.
  std::span<const VertexPair> glue_edges;
  double glue_stiffness = 1.0;
};

// Every table of a ShellModel, as views: what an asset stores per level, so
// the runtime never recomputes features or weights (the baker decides them,
// including the per-vertex stiffness and the ±π rule).
struct ShellModelTables {
  std::span<const Vec3> rest;
  std::span<const Triangle> triangles;
  std::span<const VertexPair> glue_edges;   // after the triangles' edges in every per-edge table
  std::int32_t example_count = 0;
  std::span<const Vec3> example_positions;  // example-major, in the examples' common frame
  std::span<const double> rest_length, stretch_weight;
  std::span<const double> length_delta;     // edge-major, example_count per edge
  std::span<const std::int32_t> bend_edges; // ascending edge indices of interior edges
  std::span<const double> rest_angle, bend_weight;
  std::span<const double> angle_delta;      // term-major, example_count per term
  std::int32_t dropped_bend_count = 0;
};

// Regions (issue 31): the examples mixed per region. Each vertex has a few
// regions with weights that sum to 1 (a smooth partition of unity the baker
// derives from how the examples deform); an edge or hinge takes the mean of
// its edge's two vertices' weights, and its targets from
// α(e) = Σ_r w_r(e) A_r, A the R × k region weights (region-major: A[r·k + i]).
// One region is the global α of the seed's method, bit for bit.
struct RegionWeight {
  std::int32_t region = 0;
  double weight = 0.0;
};

struct ShellRegionsDesc {
  std::int32_t region_count = 1;
  // CSR per vertex: vertex v's weights are weights[vertex_offsets[v] .. vertex_offsets[v + 1]),
  // at most kMaxRegionsPerVertex, distinct regions, each weight in (0, 1], summing to 1.
  std::span<const std::uint32_t> vertex_offsets;
  std::span<const RegionWeight> weights;
  // Pairs (r, s), r < s, ascending and distinct: regions that touch on the mesh
  // (the solver's smoothness term couples them).
  std::span<const VertexPair> adjacency;
};

class SHELLIK_API ShellModel {
 public:
  // Adopts baked tables after checking them completely (counts, index ranges,
  // interior bend edges, finite values, positive weights): an asset loader
  // hands in untrusted bytes. Edges are rebuilt from the triangles (the order
  // is deterministic, so the tables' per-edge order is that order).
  static Status build_from_tables(const ShellModelTables& tables, ShellModel* out);
  // Views of this model's tables (for the baker to write them).
  ShellModelTables tables() const;

  static Status build(const ShellModelDesc& desc, ShellModel* out);
  static Status build(const PoseSet& poses, ShellModel* out, double bend_drop_margin = 0.3);

  static constexpr std::int32_t kMaxRegions = 64;
  static constexpr std::int32_t kMaxRegionsPerVertex = 4;
  // Installs regions after checking them completely (kCorruptAsset naming the
  // vertex or the pair): untrusted bytes from an asset. R = 1 (the default)
  // needs no call; a call with region_count 1 is refused unless every vertex
  // has the one region with weight 1.
  Status set_regions(const ShellRegionsDesc& regions);
  std::int32_t region_count() const { return region_count_; }
  // R · k: the example weights a solve has in example-driven mode.
  std::int32_t weight_count() const { return region_count_ * example_count_; }
  std::span<const RegionWeight> vertex_regions(std::int32_t v) const {
    if (region_count_ == 1) return {};
    const auto b = vertex_region_offsets_[static_cast<std::size_t>(v)], e = vertex_region_offsets_[static_cast<std::size_t>(v) + 1];
    return {vertex_regions_.data() + b, e - b};
  }
  // An edge's regions: the mean of its two vertices' weights (empty for R = 1).
  std::span<const RegionWeight> edge_regions(std::int32_t edge) const {
    if (region_count_ == 1) return {};
    const auto b = edge_region_offsets_[static_cast<std::size_t>(edge)], e = edge_region_offsets_[static_cast<std::size_t>(edge) + 1];
    return {edge_regions_.data() + b, e - b};
  }
  std::span<const VertexPair> region_adjacency() const { return region_adjacency_; }
  // Each region's share of the rest surface area (summing to 1; {1} for R = 1).
  std::span<const double> region_area() const { return region_area_; }
  // The example weights of a vertex or an edge, Σ_r w_r A_r (k values into out),
  // from region weights A (weight_count() values; with R = 1, A itself).
  void vertex_alpha(std::int32_t v, std::span<const double> region_alpha, double* out) const;
  void edge_alpha(std::int32_t edge, std::span<const double> region_alpha, double* out) const;
  // The area-weighted mean of the regions' weights (k values): the global mix.
  void mean_alpha(std::span<const double> region_alpha, double* out) const;

  // The glue edges as given (topology().glue_edges() holds them as stencils).
  std::span<const VertexPair> glue_edges() const { return glue_; }

  const MeshTopology& topology() const { return topology_; }
  std::int32_t vertex_count() const { return topology_.vertex_count(); }
  std::int32_t example_count() const { return example_count_; }
  std::int32_t edge_count() const { return static_cast<std::int32_t>(topology_.edges().size()); }
  std::span<const Vec3> rest_positions() const { return rest_; }
  // Example i's vertex positions as the artist's file placed them, in the
  // frame all poses share (rest included). Until issue 12 they were rigidly
  // registered to the rest pose; that threw away where the body stands in
  // each pose, which the placement anchor and the fitted blend need. The
  // features do not depend on it.
  std::span<const Vec3> example_positions(std::int32_t i) const {
    return {example_positions_.data() + static_cast<std::size_t>(i) * rest_.size(), rest_.size()};
  }

  // The same as offsets from rest, vertex-major: example_offsets(v)[i] =
  // X_iv − rest_v, the placement anchor's D_iv (one vertex's k offsets are
  // contiguous: the anchor's loop over vertices reads them in one run).
  std::span<const Vec3> example_offsets(std::int32_t v) const {
    return {example_offsets_.data() + static_cast<std::size_t>(v) * static_cast<std::size_t>(example_count_),
            static_cast<std::size_t>(example_count_)};
  }

  // Per edge: rest length L_e, stretch weight w_s,e = k_e / L_e² (k_e: local
  // stiffness factor), and the example deltas L_e^(i) − L_e, stored example-major
  // within an edge: length_delta(e)[i].
  std::span<const double> rest_length() const { return rest_length_; }
  std::span<const double> stretch_weight() const { return stretch_weight_; }
  std::span<const double> length_delta(std::int32_t edge) const {
    return {length_delta_.data() + static_cast<std::size_t>(edge) * example_count_,
            static_cast<std::size_t>(example_count_)};
  }

  // Bending terms: the hinges kept, rest angle Θ_e, weight w_b,e = 3 k_e L_e² / (A1 + A2),
  // and wrapped example deltas wrap(Θ_e^(i) − Θ_e), example-major per term.
  std::span<const std::int32_t> bend_edges() const { return bend_edge_; }
  std::span<const double> rest_angle() const { return rest_angle_; }
  std::span<const double> bend_weight() const { return bend_weight_; }
  std::span<const double> angle_delta(std::int32_t term) const {
    return {angle_delta_.data() + static_cast<std::size_t>(term) * example_count_,
            static_cast<std::size_t>(example_count_)};
  }
  // Interior hinges that lost their bending term to the ±pi rule.
  std::int32_t dropped_bend_count() const { return dropped_bend_count_; }

  // Diagonal of the rest pose's bounding box: the length scale of tolerances.
  double bbox_diagonal() const { return bbox_diagonal_; }

 private:
  MeshTopology topology_;
  std::int32_t example_count_ = 0;
  std::int32_t dropped_bend_count_ = 0;
  double bbox_diagonal_ = 0.0;
  Vector<Vec3> rest_;
  Vector<VertexPair> glue_;
  Vector<Vec3> example_positions_;  // example-major, common frame
  Vector<Vec3> example_offsets_;    // vertex-major, X_iv − rest_v (derived: make_example_offsets)
  void make_example_offsets();
  Vector<double> rest_length_, stretch_weight_, length_delta_;
  Vector<std::int32_t> bend_edge_;
  Vector<double> rest_angle_, bend_weight_, angle_delta_;
  std::int32_t region_count_ = 1;
  Vector<std::uint32_t> vertex_region_offsets_, edge_region_offsets_;
  Vector<RegionWeight> vertex_regions_, edge_regions_;
  Vector<VertexPair> region_adjacency_;
  Vector<double> region_area_{1.0};
};

}  // namespace shellik

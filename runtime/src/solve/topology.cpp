#include "shellik/topology.h"

#include <algorithm>
#include <cstdint>
#include <vector>
#include "shellik/allocator.h"

namespace shellik {
namespace {

// One directed half-edge a -> b of triangle t, sortable by its undirected key.
struct HalfEdge {
  std::int32_t lo, hi;  // undirected key
  std::int32_t from, to;
  std::int32_t triangle;
  std::int32_t opposite;  // the third vertex of the triangle
};

// Union-find root with path halving (bow-tie detection).
std::int32_t find_root(Vector<std::int32_t>& parent, std::int32_t i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];
    i = parent[i];
  }
  return i;
}

}  // namespace

Status MeshTopology::build(std::int32_t vertex_count, std::span<const Triangle> triangles,
                           MeshTopology* out) {
  return build(vertex_count, triangles, {}, out);
}

Status MeshTopology::build(std::int32_t vertex_count, std::span<const Triangle> triangles,
                           std::span<const VertexPair> glue, MeshTopology* out) {
  if (out == nullptr) return Status::error(ErrorCode::kInvalidArgument, "output topology is null");
  if (vertex_count <= 0 || triangles.empty())
    return Status::error(ErrorCode::kEmptyMesh, "mesh has %d vertices and %zu triangles",
                         vertex_count, triangles.size());

  Vector<HalfEdge> half_edges;
  half_edges.reserve(triangles.size() * 3);
  Vector<std::uint8_t> used(static_cast<std::size_t>(vertex_count), 0);
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    const Triangle& tri = triangles[t];
    for (int k = 0; k < 3; ++k) {
      if (tri[k] < 0 || tri[k] >= vertex_count)
        return Status::error(ErrorCode::kIndexOutOfRange,
                             "triangle %zu uses vertex %d, but the mesh has %d vertices", t,
                             tri[k], vertex_count);
    }
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[2] == tri[0])
      return Status::error(ErrorCode::kDegenerateTriangle,
                           "triangle %zu (%d, %d, %d) repeats a vertex", t, tri[0], tri[1],
                           tri[2]);
    for (int k = 0; k < 3; ++k) {
      const std::int32_t a = tri[k], b = tri[(k + 1) % 3], c = tri[(k + 2) % 3];
      half_edges.push_back({std::min(a, b), std::max(a, b), a, b, static_cast<std::int32_t>(t), c});
      used[static_cast<std::size_t>(a)] = 1;
    }
  }
  for (std::int32_t v = 0; v < vertex_count; ++v)
    if (!used[static_cast<std::size_t>(v)])
      return Status::error(ErrorCode::kIsolatedVertex, "vertex %d is used by no triangle", v);

  std::sort(half_edges.begin(), half_edges.end(), [](const HalfEdge& x, const HalfEdge& y) {
    if (x.lo != y.lo) return x.lo < y.lo;
    if (x.hi != y.hi) return x.hi < y.hi;
    return x.triangle < y.triangle;
  });

  MeshTopology topo;
  topo.vertex_count_ = vertex_count;
  topo.triangles_.assign(triangles.begin(), triangles.end());
  topo.edges_.reserve(half_edges.size() / 2 + 1);
  for (std::size_t i = 0; i < half_edges.size();) {
    std::size_t j = i;
    while (j < half_edges.size() && half_edges[j].lo == half_edges[i].lo &&
           half_edges[j].hi == half_edges[i].hi)
      ++j;
    const std::size_t count = j - i;
    const HalfEdge& h0 = half_edges[i];
    if (count > 2)
      return Status::error(ErrorCode::kNonManifoldEdge,
                           "edge (%d, %d) is shared by %zu triangles (first: %d, %d, %d)", h0.lo,
                           h0.hi, count, half_edges[i].triangle, half_edges[i + 1].triangle,
                           half_edges[i + 2].triangle);
    if (count == 1) {
      topo.edges_.push_back({h0.opposite, h0.from, h0.to, kNoVertex});
      ++topo.boundary_edge_count_;
    } else {
      const HalfEdge& h1 = half_edges[i + 1];
      if (h0.from == h1.from)
        return Status::error(ErrorCode::kInconsistentOrientation,
                             "triangles %d and %d both traverse edge %d -> %d: flip one of them",
                             h0.triangle, h1.triangle, h0.from, h0.to);
      // h0 traverses p1 -> p2 in (p0, p1, p2); h1 traverses p2 -> p1 in (p3, p2, p1).
      topo.edges_.push_back({h0.opposite, h0.from, h0.to, h1.opposite});
    }
    i = j;
  }

  // Manifold vertices: the triangles around each vertex must form a single fan,
  // connected through the edges at that vertex (otherwise the mesh is a bow-tie).
  {
    Vector<std::int32_t> first(static_cast<std::size_t>(vertex_count) + 1, 0);
    for (const Triangle& tri : triangles)
      for (int k = 0; k < 3; ++k) ++first[static_cast<std::size_t>(tri[k]) + 1];
    for (std::size_t v = 0; v < static_cast<std::size_t>(vertex_count); ++v) first[v + 1] += first[v];
    Vector<std::int32_t> incident(static_cast<std::size_t>(first.back()));
    Vector<std::int32_t> fill(first.begin(), first.end() - 1);
    for (std::size_t t = 0; t < triangles.size(); ++t)
      for (int k = 0; k < 3; ++k)
        incident[static_cast<std::size_t>(fill[static_cast<std::size_t>(triangles[t][k])]++)] =
            static_cast<std::int32_t>(t);
    // Every interior edge joins its two triangles in the fans of both endpoints:
    // union-find over the (vertex, triangle) slots of `incident`.
    Vector<std::int32_t> slot_parent(incident.size());
    for (std::size_t s = 0; s < slot_parent.size(); ++s) slot_parent[s] = static_cast<std::int32_t>(s);
    auto slot_of = [&](std::int32_t v, std::int32_t t) {
      for (std::int32_t s = first[static_cast<std::size_t>(v)]; s < first[static_cast<std::size_t>(v) + 1]; ++s)
        if (incident[static_cast<std::size_t>(s)] == t) return s;
      return std::int32_t{-1};
    };
    for (std::size_t i = 0; i + 1 < half_edges.size(); ++i) {
      const HalfEdge& a = half_edges[i];
      const HalfEdge& b = half_edges[i + 1];
      if (a.lo != b.lo || a.hi != b.hi) continue;
      for (std::int32_t v : {a.lo, a.hi}) {
        const std::int32_t ra = find_root(slot_parent, slot_of(v, a.triangle));
        const std::int32_t rb = find_root(slot_parent, slot_of(v, b.triangle));
        if (ra != rb) slot_parent[static_cast<std::size_t>(ra)] = rb;
      }
    }
    for (std::int32_t v = 0; v < vertex_count; ++v) {
      const std::int32_t begin = first[static_cast<std::size_t>(v)];
      const std::int32_t root = find_root(slot_parent, begin);
      for (std::int32_t s = begin + 1; s < first[static_cast<std::size_t>(v) + 1]; ++s)
        if (find_root(slot_parent, s) != root)
          return Status::error(ErrorCode::kNonManifoldVertex,
                               "vertex %d joins two separate fans of triangles (a bow-tie): "
                               "triangles %d and %d share only this vertex",
                               v, incident[static_cast<std::size_t>(begin)],
                               incident[static_cast<std::size_t>(s)]);
    }
  }

  if (!glue.empty()) {
    // Mesh edges are sorted by (lo, hi): a binary search finds a duplicate.
    const std::size_t mesh_edges = topo.edges_.size();
    auto key = [](const EdgeStencil& e) { return std::pair(std::min(e.p1, e.p2), std::max(e.p1, e.p2)); };
    Vector<std::pair<std::int32_t, std::int32_t>> seen;
    seen.reserve(glue.size());
    for (std::size_t g = 0; g < glue.size(); ++g) {
      const std::int32_t a = std::min(glue[g][0], glue[g][1]), b = std::max(glue[g][0], glue[g][1]);
      if (a < 0 || b >= vertex_count || a == b)
        return Status::error(ErrorCode::kIndexOutOfRange, "glue edge %zu (%d, %d) must join two distinct vertices of %d",
                             g, glue[g][0], glue[g][1], vertex_count);
      const auto found = std::lower_bound(topo.edges_.begin(), topo.edges_.begin() + static_cast<std::ptrdiff_t>(mesh_edges),
                                          std::pair(a, b), [&](const EdgeStencil& e, const std::pair<std::int32_t, std::int32_t>& k) {
                                            return key(e) < k;
                                          });
      if (found != topo.edges_.begin() + static_cast<std::ptrdiff_t>(mesh_edges) && key(*found) == std::pair(a, b))
        return Status::error(ErrorCode::kInvalidArgument, "glue edge %zu (%d, %d) is already an edge of a triangle", g, a, b);
      seen.emplace_back(a, b);
      topo.edges_.push_back({kNoVertex, a, b, kNoVertex});
    }
    std::sort(seen.begin(), seen.end());
    if (const auto twin = std::adjacent_find(seen.begin(), seen.end()); twin != seen.end())
      return Status::error(ErrorCode::kInvalidArgument, "glue edge (%d, %d) is given twice", twin->first, twin->second);
    topo.glue_edge_count_ = static_cast<std::int32_t>(glue.size());
  }

  *out = std::move(topo);
  return Status::ok_status();
}

}  // namespace shellik

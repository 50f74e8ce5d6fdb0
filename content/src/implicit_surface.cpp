#include "implicit_surface.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <unordered_map>

namespace shellik::content::detail {
namespace {

std::size_t idx(std::int32_t i) { return static_cast<std::size_t>(i); }

// ---------------------------------------------------------------------------
// Marching tetrahedra

// Polygon of one tetrahedron, as grid edges (pairs of local corner numbers),
// ordered so that its normal points from the inside corners to the outside
// ones. The orientation is decided on the edge midpoints in lattice
// coordinates (exact), which has the same sign as the interpolated polygon:
// moving a vertex along its edge never turns the polygon over.
struct TetPolygon {
  int count = 0;                      // 0, 3 or 4 vertices
  std::array<std::array<int, 2>, 4> edge{};
};

TetPolygon tet_polygon(const std::array<Eigen::Vector3d, 4>& lattice, const std::array<bool, 4>& inside) {
  std::array<int, 4> in{}, out{};
  int n_in = 0, n_out = 0;
  for (int c = 0; c < 4; ++c) {
    if (inside[static_cast<std::size_t>(c)]) {
      in[static_cast<std::size_t>(n_in++)] = c;
    } else {
      out[static_cast<std::size_t>(n_out++)] = c;
    }
  }
  TetPolygon poly;
  if (n_in == 0 || n_out == 0) return poly;
  if (n_in == 1) {
    poly.count = 3;
    for (int k = 0; k < 3; ++k) poly.edge[static_cast<std::size_t>(k)] = {in[0], out[static_cast<std::size_t>(k)]};
  } else if (n_out == 1) {
    poly.count = 3;
    for (int k = 0; k < 3; ++k) poly.edge[static_cast<std::size_t>(k)] = {in[static_cast<std::size_t>(k)], out[0]};
  } else {
    // inside {a, b}, outside {c, d}: the cycle ac, ad, bd, bc.
    poly.count = 4;
    poly.edge = {{{in[0], out[0]}, {in[0], out[1]}, {in[1], out[1]}, {in[1], out[0]}}};
  }
  Eigen::Vector3d mid[4];
  for (int k = 0; k < poly.count; ++k) {
    const auto& e = poly.edge[static_cast<std::size_t>(k)];
    mid[k] = 0.5 * (lattice[static_cast<std::size_t>(e[0])] + lattice[static_cast<std::size_t>(e[1])]);
  }
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // Newell
  for (int k = 0; k < poly.count; ++k) normal += mid[k].cross(mid[(k + 1) % poly.count]);
  Eigen::Vector3d in_c = Eigen::Vector3d::Zero(), out_c = Eigen::Vector3d::Zero();
  for (int k = 0; k < n_in; ++k) in_c += lattice[static_cast<std::size_t>(in[static_cast<std::size_t>(k)])];
  for (int k = 0; k < n_out; ++k) out_c += lattice[static_cast<std::size_t>(out[static_cast<std::size_t>(k)])];
  const Eigen::Vector3d dir = out_c / n_out - in_c / n_in;
  if (normal.dot(dir) < 0) std::reverse(poly.edge.begin(), poly.edge.begin() + poly.count);
  return poly;
}

// ---------------------------------------------------------------------------
// Remeshing helpers

struct Edge {
  std::int32_t a, b, c, d;  // triangle t1 = (a, b, c) runs a -> b; t2 = (b, a, d)
  std::int32_t t1, t2;
  double length;
};

struct HalfEdge {
  std::int32_t lo, hi, tri, k;
};

// Every edge of a closed manifold mesh with its two triangles.
std::vector<Edge> build_edges(const TriangleMesh& m) {
  std::vector<HalfEdge> he;
  he.reserve(m.triangles.size() * 3);
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const std::int32_t u = m.triangles[t][static_cast<std::size_t>(k)];
      const std::int32_t v = m.triangles[t][static_cast<std::size_t>((k + 1) % 3)];
      he.push_back({std::min(u, v), std::max(u, v), static_cast<std::int32_t>(t), k});
    }
  }
  std::sort(he.begin(), he.end(), [](const HalfEdge& x, const HalfEdge& y) {
    if (x.lo != y.lo) return x.lo < y.lo;
    if (x.hi != y.hi) return x.hi < y.hi;
    return x.tri < y.tri;
  });
  std::vector<Edge> edges;
  edges.reserve(he.size() / 2);
  for (std::size_t i = 0; i + 1 < he.size(); i += 2) {
    const HalfEdge& h1 = he[i];
    const HalfEdge& h2 = he[i + 1];
    const Triangle& t1 = m.triangles[idx(h1.tri)];
    const Triangle& t2 = m.triangles[idx(h2.tri)];
    Edge e;
    e.t1 = h1.tri;
    e.t2 = h2.tri;
    e.a = t1[static_cast<std::size_t>(h1.k)];
    e.b = t1[static_cast<std::size_t>((h1.k + 1) % 3)];
    e.c = t1[static_cast<std::size_t>((h1.k + 2) % 3)];
    e.d = t2[static_cast<std::size_t>((h2.k + 2) % 3)];
    e.length = (m.vertices[idx(e.a)] - m.vertices[idx(e.b)]).norm();
    edges.push_back(e);
  }
  return edges;
}

// Compressed adjacency lists: list[offset[v] .. offset[v + 1]).
struct Adjacency {
  std::vector<std::int32_t> offset, list;
  std::span<const std::int32_t> of(std::int32_t v) const {
    return {list.data() + offset[idx(v)], list.data() + offset[idx(v) + 1]};
  }
};

Adjacency vertex_neighbours(std::size_t vertex_count, const std::vector<Edge>& edges) {
  Adjacency adj;
  adj.offset.assign(vertex_count + 1, 0);
  for (const Edge& e : edges) {
    ++adj.offset[idx(e.a) + 1];
    ++adj.offset[idx(e.b) + 1];
  }
  for (std::size_t v = 0; v < vertex_count; ++v) adj.offset[v + 1] += adj.offset[v];
  adj.list.resize(idx(adj.offset.back()));
  std::vector<std::int32_t> fill(adj.offset.begin(), adj.offset.end() - 1);
  for (const Edge& e : edges) {
    adj.list[idx(fill[idx(e.a)]++)] = e.b;
    adj.list[idx(fill[idx(e.b)]++)] = e.a;
  }
  return adj;
}

Adjacency vertex_triangles(std::size_t vertex_count, const std::vector<Triangle>& triangles) {
  Adjacency adj;
  adj.offset.assign(vertex_count + 1, 0);
  for (const Triangle& t : triangles)
    for (std::int32_t v : t) ++adj.offset[idx(v) + 1];
  for (std::size_t v = 0; v < vertex_count; ++v) adj.offset[v + 1] += adj.offset[v];
  adj.list.resize(idx(adj.offset.back()));
  std::vector<std::int32_t> fill(adj.offset.begin(), adj.offset.end() - 1);
  for (std::size_t t = 0; t < triangles.size(); ++t)
    for (std::int32_t v : triangles[t]) adj.list[idx(fill[idx(v)]++)] = static_cast<std::int32_t>(t);
  return adj;
}

// Whether the triangle (p, q, r) is well formed and faces the way the field
// grows (outwards), with a margin: `min_cos` of the angle between its normal
// and the field's gradient at its centroid.
bool faces_outwards(const ScalarField& field, const Vec3& p, const Vec3& q, const Vec3& r, double step,
                    double min_cos) {
  const Vec3 n = (q - p).cross(r - p);
  const double len = n.norm();
  const double scale = std::max({(q - p).squaredNorm(), (r - p).squaredNorm(), (r - q).squaredNorm()});
  if (!(len > 1e-6 * scale)) return false;
  const Vec3 g = field_gradient(field, (p + q + r) / 3.0, step);
  const double gl = g.norm();
  if (!(gl > 0)) return false;
  return n.dot(g) > min_cos * len * gl;
}

int split_long_edges(const ScalarField& field, double high, double step, TriangleMesh* m) {
  int total = 0;
  for (int pass = 0; pass < 16; ++pass) {
    std::vector<Edge> edges = build_edges(*m);
    std::vector<const Edge*> long_edges;
    for (const Edge& e : edges)
      if (e.length > high) long_edges.push_back(&e);
    if (long_edges.empty()) break;
    std::stable_sort(long_edges.begin(), long_edges.end(),
                     [](const Edge* x, const Edge* y) { return x->length > y->length; });
    std::vector<char> touched(m->triangles.size(), 0);
    int splits = 0;
    for (const Edge* e : long_edges) {
      if (touched[idx(e->t1)] || touched[idx(e->t2)]) continue;
      touched[idx(e->t1)] = touched[idx(e->t2)] = 1;
      const auto mid = static_cast<std::int32_t>(m->vertices.size());
      m->vertices.push_back(
          project_to_surface(field, 0.5 * (m->vertices[idx(e->a)] + m->vertices[idx(e->b)]), step));
      m->triangles[idx(e->t1)] = {e->a, mid, e->c};
      m->triangles.push_back({mid, e->b, e->c});
      m->triangles[idx(e->t2)] = {e->b, mid, e->d};
      m->triangles.push_back({mid, e->a, e->d});
      ++splits;
    }
    total += splits;
  }
  return total;
}

int collapse_short_edges(const ScalarField& field, double low, double high, double step, TriangleMesh* m) {
  int total = 0;
  for (int pass = 0; pass < 32; ++pass) {
    const std::vector<Edge> edges = build_edges(*m);
    const Adjacency nb = vertex_neighbours(m->vertices.size(), edges);
    const Adjacency vt = vertex_triangles(m->vertices.size(), m->triangles);
    std::vector<const Edge*> short_edges;
    for (const Edge& e : edges)
      if (e.length < low) short_edges.push_back(&e);
    if (short_edges.empty()) break;
    std::stable_sort(short_edges.begin(), short_edges.end(),
                     [](const Edge* x, const Edge* y) { return x->length < y->length; });
    std::vector<char> touched(m->vertices.size(), 0);
    std::vector<char> dead(m->triangles.size(), 0);
    int collapses = 0;
    for (const Edge* e : short_edges) {
      const std::int32_t a = e->a, b = e->b;
      if (touched[idx(a)] || touched[idx(b)]) continue;
      // Link condition: a and b share exactly the two opposite vertices.
      int common = 0;
      for (std::int32_t x : nb.of(a))
        for (std::int32_t y : nb.of(b)) common += x == y ? 1 : 0;
      if (common != 2) continue;
      if (nb.of(e->c).size() <= 3 || nb.of(e->d).size() <= 3) continue;
      const Vec3 target = project_to_surface(field, 0.5 * (m->vertices[idx(a)] + m->vertices[idx(b)]), step);
      bool ok = true;
      for (std::int32_t x : nb.of(a))
        if (x != b && (m->vertices[idx(x)] - target).norm() > high) ok = false;
      for (std::int32_t x : nb.of(b))
        if (x != a && (m->vertices[idx(x)] - target).norm() > high) ok = false;
      for (std::int32_t v : {a, b}) {
        for (std::int32_t t : vt.of(v)) {
          if (!ok) break;
          const Triangle& tri = m->triangles[idx(t)];
          const bool has_a = tri[0] == a || tri[1] == a || tri[2] == a;
          const bool has_b = tri[0] == b || tri[1] == b || tri[2] == b;
          if (has_a && has_b) continue;
          std::array<Vec3, 3> p;
          for (int k = 0; k < 3; ++k) {
            const std::int32_t w = tri[static_cast<std::size_t>(k)];
            p[static_cast<std::size_t>(k)] = (w == a || w == b) ? target : m->vertices[idx(w)];
          }
          ok = faces_outwards(field, p[0], p[1], p[2], step, 0.3);
        }
      }
      if (!ok) continue;
      m->vertices[idx(a)] = target;
      for (std::int32_t t : vt.of(b)) {
        Triangle& tri = m->triangles[idx(t)];
        const bool has_a = tri[0] == a || tri[1] == a || tri[2] == a;
        if (has_a) {
          dead[idx(t)] = 1;
        } else {
          for (std::int32_t& w : tri)
            if (w == b) w = a;
        }
      }
      touched[idx(a)] = touched[idx(b)] = 1;
      for (std::int32_t x : nb.of(a)) touched[idx(x)] = 1;
      for (std::int32_t x : nb.of(b)) touched[idx(x)] = 1;
      ++collapses;
    }
    std::vector<Triangle> kept;
    kept.reserve(m->triangles.size());
    for (std::size_t t = 0; t < m->triangles.size(); ++t)
      if (!dead[t]) kept.push_back(m->triangles[t]);
    m->triangles = std::move(kept);
    total += collapses;
    if (collapses == 0) break;
  }
  return total;
}

int flip_towards_valence_six(const ScalarField& field, double step, TriangleMesh* m) {
  const std::vector<Edge> edges = build_edges(*m);
  const Adjacency nb = vertex_neighbours(m->vertices.size(), edges);
  std::vector<int> valence(m->vertices.size());
  for (std::size_t v = 0; v < valence.size(); ++v)
    valence[v] = static_cast<int>(nb.of(static_cast<std::int32_t>(v)).size());
  std::vector<char> touched(m->vertices.size(), 0);
  int flips = 0;
  for (const Edge& e : edges) {
    const std::int32_t a = e.a, b = e.b, c = e.c, d = e.d;
    if (touched[idx(a)] || touched[idx(b)] || touched[idx(c)] || touched[idx(d)] || c == d) continue;
    auto dev = [](int v) { return std::abs(v - 6); };
    const int before = dev(valence[idx(a)]) + dev(valence[idx(b)]) + dev(valence[idx(c)]) + dev(valence[idx(d)]);
    const int after = dev(valence[idx(a)] - 1) + dev(valence[idx(b)] - 1) + dev(valence[idx(c)] + 1) +
                      dev(valence[idx(d)] + 1);
    if (after >= before || valence[idx(a)] <= 3 || valence[idx(b)] <= 3) continue;
    bool exists = false;
    for (std::int32_t x : nb.of(c)) exists = exists || x == d;
    if (exists) continue;
    const Vec3 &pa = m->vertices[idx(a)], &pb = m->vertices[idx(b)], &pc = m->vertices[idx(c)],
               &pd = m->vertices[idx(d)];
    if (!faces_outwards(field, pa, pd, pc, step, 0.3) || !faces_outwards(field, pd, pb, pc, step, 0.3)) continue;
    const Vec3 n1 = (pd - pa).cross(pc - pa).normalized();
    const Vec3 n2 = (pb - pd).cross(pc - pd).normalized();
    if (n1.dot(n2) < 0.5) continue;
    m->triangles[idx(e.t1)] = {a, d, c};
    m->triangles[idx(e.t2)] = {d, b, c};
    --valence[idx(a)];
    --valence[idx(b)];
    ++valence[idx(c)];
    ++valence[idx(d)];
    touched[idx(a)] = touched[idx(b)] = touched[idx(c)] = touched[idx(d)] = 1;
    ++flips;
  }
  return flips;
}

// One round of tangential relaxation: each vertex moves towards the centroid
// of its neighbours within its tangent plane, then back onto the surface.
void relax(const ScalarField& field, double step, TriangleMesh* m) {
  const std::vector<Edge> edges = build_edges(*m);
  const Adjacency nb = vertex_neighbours(m->vertices.size(), edges);
  std::vector<Vec3> normal(m->vertices.size(), Vec3::Zero());
  for (const Triangle& t : m->triangles) {
    const Vec3 n = (m->vertices[idx(t[1])] - m->vertices[idx(t[0])])
                       .cross(m->vertices[idx(t[2])] - m->vertices[idx(t[0])]);
    for (std::int32_t v : t) normal[idx(v)] += n;
  }
  std::vector<Vec3> moved = m->vertices;
  for (std::size_t v = 0; v < m->vertices.size(); ++v) {
    const auto ring = nb.of(static_cast<std::int32_t>(v));
    if (ring.empty() || !(normal[v].norm() > 0)) continue;
    Vec3 centre = Vec3::Zero();
    for (std::int32_t w : ring) centre += m->vertices[idx(w)];
    centre /= static_cast<double>(ring.size());
    const Vec3 n = normal[v].normalized();
    Vec3 delta = centre - m->vertices[v];
    delta -= n * n.dot(delta);
    moved[v] = project_to_surface(field, m->vertices[v] + delta, step);
  }
  m->vertices = std::move(moved);
}

void drop_unused_vertices(TriangleMesh* m) {
  std::vector<std::int32_t> remap(m->vertices.size(), -1);
  std::vector<Vec3> kept;
  for (Triangle& t : m->triangles) {
    for (std::int32_t& v : t) {
      if (remap[idx(v)] < 0) {
        remap[idx(v)] = static_cast<std::int32_t>(kept.size());
        kept.push_back(m->vertices[idx(v)]);
      }
      v = remap[idx(v)];
    }
  }
  m->vertices = std::move(kept);
}

}  // namespace

TriangleMesh polygonize_tetrahedra(const ScalarField& field, const Vec3& lo, const Vec3& hi, double h) {
  const Vec3 extent = hi - lo;
  const auto nx = static_cast<std::int32_t>(std::ceil(extent.x() / h));
  const auto ny = static_cast<std::int32_t>(std::ceil(extent.y() / h));
  const auto nz = static_cast<std::int32_t>(std::ceil(extent.z() / h));
  const auto px = static_cast<std::int64_t>(nx) + 1, py = static_cast<std::int64_t>(ny) + 1,
             pz = static_cast<std::int64_t>(nz) + 1;
  auto point = [&](std::int64_t i, std::int64_t j, std::int64_t k) { return (k * py + j) * px + i; };
  auto position = [&](std::int64_t id) {
    const std::int64_t i = id % px, j = (id / px) % py, k = id / (px * py);
    return Vec3(lo.x() + h * static_cast<double>(i), lo.y() + h * static_cast<double>(j),
                lo.z() + h * static_cast<double>(k));
  };
  std::vector<double> value(static_cast<std::size_t>(px * py * pz));
  const double nudge = 1e-9 * h;  // no sample exactly on the surface
  for (std::int64_t id = 0; id < px * py * pz; ++id) {
    double f = field(position(id));
    if (std::abs(f) < nudge) f = nudge;
    value[static_cast<std::size_t>(id)] = f;
  }

  // The six Kuhn tetrahedra of a cube: paths 0 -> e_a -> e_a + e_b -> 7 over
  // the permutations (a, b, c) of the axes. Corners are bit masks (x, y, z).
  std::array<std::array<int, 4>, 6> tets{};
  {
    const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    for (int p = 0; p < 6; ++p)
      tets[static_cast<std::size_t>(p)] = {0, 1 << perms[p][0], (1 << perms[p][0]) | (1 << perms[p][1]), 7};
  }

  TriangleMesh mesh;
  std::unordered_map<std::uint64_t, std::int32_t> edge_vertex;
  auto vertex_on = [&](std::int64_t p, std::int64_t q) {
    const std::int64_t a = std::min(p, q), b = std::max(p, q);
    const std::uint64_t key = static_cast<std::uint64_t>(a) * static_cast<std::uint64_t>(px * py * pz) +
                              static_cast<std::uint64_t>(b);
    auto [it, inserted] = edge_vertex.try_emplace(key, static_cast<std::int32_t>(mesh.vertices.size()));
    if (inserted) {
      const double fa = value[static_cast<std::size_t>(a)], fb = value[static_cast<std::size_t>(b)];
      const double t = fa / (fa - fb);
      mesh.vertices.push_back(position(a) + t * (position(b) - position(a)));
    }
    return it->second;
  };

  for (std::int64_t k = 0; k < nz; ++k) {
    for (std::int64_t j = 0; j < ny; ++j) {
      for (std::int64_t i = 0; i < nx; ++i) {
        for (const auto& tet : tets) {
          std::array<std::int64_t, 4> id{};
          std::array<Eigen::Vector3d, 4> lattice;
          std::array<bool, 4> inside{};
          int n_in = 0;
          for (std::size_t c = 0; c < 4; ++c) {
            const int bits = tet[c];
            const std::int64_t ci = i + (bits & 1), cj = j + ((bits >> 1) & 1), ck = k + ((bits >> 2) & 1);
            id[c] = point(ci, cj, ck);
            lattice[c] = Eigen::Vector3d(static_cast<double>(ci), static_cast<double>(cj), static_cast<double>(ck));
            inside[c] = value[static_cast<std::size_t>(id[c])] < 0;
            n_in += inside[c] ? 1 : 0;
          }
          if (n_in == 0 || n_in == 4) continue;
          const TetPolygon poly = tet_polygon(lattice, inside);
          std::array<std::int32_t, 4> v{};
          for (int q = 0; q < poly.count; ++q) {
            const auto& e = poly.edge[static_cast<std::size_t>(q)];
            v[static_cast<std::size_t>(q)] = vertex_on(id[static_cast<std::size_t>(e[0])], id[static_cast<std::size_t>(e[1])]);
          }
          if (poly.count == 3) {
            mesh.triangles.push_back({v[0], v[1], v[2]});
          } else {
            // Split the quad along its shorter diagonal.
            const double d02 = (mesh.vertices[idx(v[0])] - mesh.vertices[idx(v[2])]).squaredNorm();
            const double d13 = (mesh.vertices[idx(v[1])] - mesh.vertices[idx(v[3])]).squaredNorm();
            if (d02 <= d13) {
              mesh.triangles.push_back({v[0], v[1], v[2]});
              mesh.triangles.push_back({v[0], v[2], v[3]});
            } else {
              mesh.triangles.push_back({v[0], v[1], v[3]});
              mesh.triangles.push_back({v[1], v[2], v[3]});
            }
          }
        }
      }
    }
  }
  return mesh;
}

Vec3 field_gradient(const ScalarField& field, const Vec3& p, double step) {
  Vec3 g;
  for (int a = 0; a < 3; ++a) {
    Vec3 d = Vec3::Zero();
    d[a] = step;
    g[a] = (field(p + d) - field(p - d)) / (2.0 * step);
  }
  return g;
}

Vec3 project_to_surface(const ScalarField& field, const Vec3& p, double step) {
  Vec3 x = p;
  for (int it = 0; it < 8; ++it) {
    const double f = field(x);
    if (std::abs(f) < 1e-12) break;
    const Vec3 g = field_gradient(field, x, step);
    const double g2 = g.squaredNorm();
    if (!(g2 > 1e-12)) break;
    x -= (f / g2) * g;
  }
  return x;
}

void remesh_isotropic(const ScalarField& field, double edge_length, int iterations, TriangleMesh* mesh) {
  const double low = 0.8 * edge_length, high = 4.0 / 3.0 * edge_length;
  const double step = 1e-4 * edge_length;
  // Marching tetrahedra's slivers first: collapse everything short.
  collapse_short_edges(field, low, high, step, mesh);
  for (int it = 0; it < iterations; ++it) {
    split_long_edges(field, high, step, mesh);
    collapse_short_edges(field, low, high, step, mesh);
    flip_towards_valence_six(field, step, mesh);
    relax(field, step, mesh);
  }
  relax(field, step, mesh);
  drop_unused_vertices(mesh);
}

}  // namespace shellik::content::detail

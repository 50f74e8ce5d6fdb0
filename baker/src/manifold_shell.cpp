#include "shellik/baker/manifold_shell.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "shellik/topology.h"
#include "union_find.h"

namespace shellik::baker {
namespace {

// One triangle's side along an undirected edge (lo, hi).
struct Side {
  std::int32_t lo, hi;
  std::int32_t triangle;
  std::int32_t opposite;  // the triangle's third vertex
  bool forward;           // the triangle traverses lo -> hi
};

std::int32_t corner_of(const Triangle& t, std::int32_t v) { return t[0] == v ? 0 : t[1] == v ? 1 : 2; }

// The sides of one bad edge that stay joined (see the header): sorted by
// angle around the edge, a forward side with a backward one just before it.
void pair_around_edge(std::span<const Vec3> rest, std::span<const Side> sides,
                      std::vector<std::pair<std::int32_t, std::int32_t>>* pairs) {
  const Vec3& a = rest[static_cast<std::size_t>(sides[0].lo)];
  const Vec3 d = (rest[static_cast<std::size_t>(sides[0].hi)] - a).normalized();
  auto wing = [&](const Side& s) {
    const Vec3 w = rest[static_cast<std::size_t>(s.opposite)] - a;
    return Vec3(w - d * w.dot(d));
  };
  Vec3 u = wing(sides[0]);
  u = u.squaredNorm() > 0 ? Vec3(u.normalized()) : Vec3(d.unitOrthogonal());
  const Vec3 v = d.cross(u);
  std::vector<std::pair<double, std::size_t>> by_angle;
  for (std::size_t i = 0; i < sides.size(); ++i) {
    const Vec3 w = wing(sides[i]);
    by_angle.emplace_back(std::atan2(w.dot(v), w.dot(u)), i);
  }
  std::sort(by_angle.begin(), by_angle.end());  // ties by side order: deterministic
  const std::size_t m = by_angle.size();
  for (std::size_t i = 0; i < m; ++i) {
    const Side& f = sides[by_angle[i].second];
    const Side& g = sides[by_angle[(i + m - 1) % m].second];
    // A forward side's normal points towards larger angles, so its solid lies
    // towards smaller ones: the side just before it closes that wedge.
    if (f.forward && !g.forward) pairs->emplace_back(f.triangle, g.triangle);
  }
}

struct PassResult {
  std::int32_t bad_edges = 0;
  std::int32_t added = 0;
  VertexPair first_bad{-1, -1};
};

// One round: keeps the good edges and the paired sides of the bad ones, then
// gives each vertex one copy per fan. Appends the copies' sources to `source`
// (indexed by the new vertex minus the old count).
PassResult split_pass(std::span<const Vec3> rest, std::int32_t vertex_count, std::vector<Triangle>* triangles,
                      std::vector<std::int32_t>* copied_from) {
  PassResult result;
  const auto& tris = *triangles;
  std::vector<Side> sides;
  sides.reserve(tris.size() * 3);
  for (std::size_t t = 0; t < tris.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const std::int32_t from = tris[t][static_cast<std::size_t>(k)], to = tris[t][static_cast<std::size_t>((k + 1) % 3)];
      sides.push_back({std::min(from, to), std::max(from, to), static_cast<std::int32_t>(t),
                       tris[t][static_cast<std::size_t>((k + 2) % 3)], from < to});
    }
  std::sort(sides.begin(), sides.end(), [](const Side& x, const Side& y) {
    return std::tie(x.lo, x.hi, x.triangle) < std::tie(y.lo, y.hi, y.triangle);
  });
  std::vector<std::pair<std::int32_t, std::int32_t>> pairs;
  detail::UnionFind fans(tris.size() * 3);
  for (std::size_t i = 0; i < sides.size();) {
    std::size_t j = i;
    while (j < sides.size() && sides[j].lo == sides[i].lo && sides[j].hi == sides[i].hi) ++j;
    const std::span<const Side> group(sides.data() + i, j - i);
    pairs.clear();
    if (group.size() == 2 && group[0].forward != group[1].forward) {
      pairs.emplace_back(group[0].triangle, group[1].triangle);
    } else if (group.size() >= 2) {
      if (result.bad_edges++ == 0) result.first_bad = {group[0].lo, group[0].hi};
      pair_around_edge(rest, group, &pairs);
    }
    for (const auto& [f, g] : pairs)
      for (const std::int32_t v : {group[0].lo, group[0].hi}) {
        const std::int32_t cf = 3 * f + corner_of(tris[static_cast<std::size_t>(f)], v);
        const std::int32_t cg = 3 * g + corner_of(tris[static_cast<std::size_t>(g)], v);
        fans.join(cf, cg);
      }
    i = j;
  }
  // Each fan (a class of corners at one vertex) becomes one vertex: the fan of
  // the vertex's first corner keeps its index, the others are appended.
  std::vector<std::int32_t> vertex_of_root(tris.size() * 3, -1);
  std::vector<std::uint8_t> taken(static_cast<std::size_t>(vertex_count), 0);
  std::vector<Triangle> out = tris;
  std::int32_t next = vertex_count + static_cast<std::int32_t>(copied_from->size());
  const std::int32_t base = next;
  for (std::size_t c = 0; c < vertex_of_root.size(); ++c) {
    const std::int32_t v = tris[c / 3][c % 3];
    const auto root = static_cast<std::size_t>(fans.root(static_cast<std::int32_t>(c)));
    if (vertex_of_root[root] < 0) {
      if (!taken[static_cast<std::size_t>(v)]) {
        taken[static_cast<std::size_t>(v)] = 1;
        vertex_of_root[root] = v;
      } else {
        vertex_of_root[root] = next++;
        copied_from->push_back(v);
      }
    }
    out[c / 3][c % 3] = vertex_of_root[root];
  }
  result.added = next - base;
  *triangles = std::move(out);
  return result;
}

}  // namespace

Status make_manifold(const PoseSet& render, WeldedMesh* welded, std::vector<std::int32_t>* welded_vertex,
                     ManifoldReport* report) {
  PoseSet& shell = welded->shell;
  const auto original_count = static_cast<std::int32_t>(shell.rest.size());
  std::vector<std::int32_t> source(static_cast<std::size_t>(original_count));
  std::iota(source.begin(), source.end(), 0);
  ManifoldReport r;
  for (;;) {
    if (r.passes == 8)
      return Status::error(ErrorCode::kNonManifoldEdge, "the mesh is still not manifold after %d rounds of splitting",
                           r.passes);
    const auto count = static_cast<std::int32_t>(shell.rest.size());
    std::vector<std::int32_t> copied_from;
    const PassResult pass = split_pass(shell.rest, count, &shell.triangles, &copied_from);
    ++r.passes;
    if (r.passes == 1) r.cut_edges = pass.bad_edges;
    for (const std::int32_t v : copied_from) {
      source.push_back(source[static_cast<std::size_t>(v)]);
      shell.rest.push_back(shell.rest[static_cast<std::size_t>(v)]);
      for (auto& example : shell.examples) example.push_back(example[static_cast<std::size_t>(v)]);
    }
    if (pass.added == 0) {
      if (pass.bad_edges > 0)
        return Status::error(ErrorCode::kNonManifoldEdge,
                             "edge (%u, %u) cannot be made manifold by splitting: its triangles are joined around both "
                             "ends (render vertices)",
                             welded->shell_to_render[static_cast<std::size_t>(source[static_cast<std::size_t>(pass.first_bad[0])])],
                             welded->shell_to_render[static_cast<std::size_t>(source[static_cast<std::size_t>(pass.first_bad[1])])]);
      break;
    }
  }
  r.added_vertices = static_cast<std::int32_t>(shell.rest.size()) - original_count;
  {
    std::vector<std::int32_t> copies(static_cast<std::size_t>(original_count), 0);
    for (const std::int32_t s : source) ++copies[static_cast<std::size_t>(s)];
    r.split_vertices = static_cast<std::int32_t>(std::count_if(copies.begin(), copies.end(), [](std::int32_t c) { return c > 1; }));
  }
  if (r.added_vertices > 0) {
    // Each render vertex to the copy most of its triangles use (ties: the lower).
    std::vector<std::pair<std::uint32_t, std::int32_t>> votes;
    for (std::size_t i = 0; i < render.triangles.size() && i < welded->shell_triangle.size(); ++i) {
      const std::int32_t t = welded->shell_triangle[i];
      if (t < 0) continue;
      for (int k = 0; k < 3; ++k)
        votes.emplace_back(static_cast<std::uint32_t>(render.triangles[i][static_cast<std::size_t>(k)]),
                           shell.triangles[static_cast<std::size_t>(t)][static_cast<std::size_t>(k)]);
    }
    std::sort(votes.begin(), votes.end());
    for (std::size_t i = 0; i < votes.size();) {
      std::size_t best_count = 0, j = i;
      std::int32_t best = -1;
      while (j < votes.size() && votes[j].first == votes[i].first) {
        std::size_t e = j;
        while (e < votes.size() && votes[e] == votes[j]) ++e;
        if (e - j > best_count) best_count = e - j, best = votes[j].second;
        j = e;
      }
      welded->render_to_shell[votes[i].first] = static_cast<std::uint32_t>(best);
      i = j;
    }
    std::vector<std::uint32_t> shell_to_render(shell.rest.size(), UINT32_MAX);
    for (std::size_t rv = 0; rv < welded->render_to_shell.size(); ++rv)
      if (shell_to_render[welded->render_to_shell[rv]] == UINT32_MAX)
        shell_to_render[welded->render_to_shell[rv]] = static_cast<std::uint32_t>(rv);
    for (std::size_t v = 0; v < shell.rest.size(); ++v)
      if (shell_to_render[v] == UINT32_MAX)
        shell_to_render[v] = welded->shell_to_render[static_cast<std::size_t>(source[v])];
    welded->shell_to_render = std::move(shell_to_render);
  }
  MeshTopology check;
  if (Status s = MeshTopology::build(static_cast<std::int32_t>(shell.rest.size()), shell.triangles, &check); !s.ok())
    return Status::error(s.code(), "splitting the mesh into a manifold shell left it unusable: %s", s.message());
  if (welded_vertex != nullptr) *welded_vertex = std::move(source);
  if (report != nullptr) *report = r;
  return Status::ok_status();
}

}  // namespace shellik::baker

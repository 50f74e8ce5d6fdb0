#include "shellik/baker/glue.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include <Eigen/Geometry>

#include "union_find.h"

namespace shellik::baker {

Status build_glue(std::span<const Vec3> rest, std::span<const Triangle> triangles,
                  std::span<const std::int32_t> copy_group, std::span<const std::int32_t> held,
                  const GlueOptions& options, GlueResult* out) {
  if (out == nullptr) return Status::error(ErrorCode::kInvalidArgument, "glue: output is null");
  const std::size_t n = rest.size();
  if (copy_group.size() != n || options.anchors < 1 || options.partners < 1)
    return Status::error(ErrorCode::kInvalidArgument, "glue: %zu copy groups for %zu vertices, %d anchors, %d partners",
                         copy_group.size(), n, options.anchors, options.partners);
  for (const Triangle& t : triangles)
    for (const std::int32_t v : t)
      if (v < 0 || static_cast<std::size_t>(v) >= n)
        return Status::error(ErrorCode::kIndexOutOfRange, "glue: a triangle names vertex %d of %zu", v, n);
  for (const std::int32_t v : held)
    if (v < 0 || static_cast<std::size_t>(v) >= n)
      return Status::error(ErrorCode::kIndexOutOfRange, "glue: held vertex %d of %zu", v, n);

  GlueResult result;
  std::vector<std::vector<std::int32_t>> ring(n);
  for (const Triangle& t : triangles)
    for (int k = 0; k < 3; ++k) {
      ring[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])].push_back(t[static_cast<std::size_t>((k + 1) % 3)]);
      ring[static_cast<std::size_t>(t[static_cast<std::size_t>((k + 1) % 3)])].push_back(t[static_cast<std::size_t>(k)]);
    }
  for (auto& r : ring) {
    std::sort(r.begin(), r.end());
    r.erase(std::unique(r.begin(), r.end()), r.end());
  }
  Eigen::AlignedBox3d box;
  for (const Vec3& p : rest) box.extend(p);
  // Shorter ties than this carry no length to keep (coincident copies).
  const double min_length = 1e-6 * box.diagonal().norm();
  std::set<std::pair<std::int32_t, std::int32_t>> seen;
  auto add = [&](std::int32_t a, std::int32_t b) {
    if (a == b || std::binary_search(ring[static_cast<std::size_t>(a)].begin(), ring[static_cast<std::size_t>(a)].end(), b))
      return;
    if (!((rest[static_cast<std::size_t>(a)] - rest[static_cast<std::size_t>(b)]).norm() > min_length)) return;
    const std::pair key(std::min(a, b), std::max(a, b));
    if (seen.insert(key).second) result.edges.push_back({key.first, key.second});
  };

  // Copies: each to the other copies' rings.
  std::vector<std::pair<std::int32_t, std::int32_t>> by_group;
  for (std::size_t v = 0; v < n; ++v) by_group.emplace_back(copy_group[v], static_cast<std::int32_t>(v));
  std::sort(by_group.begin(), by_group.end());
  for (std::size_t i = 0; i < by_group.size();) {
    std::size_t j = i;
    while (j < by_group.size() && by_group[j].first == by_group[i].first) ++j;
    for (std::size_t a = i; a < j && j - i > 1; ++a)
      for (std::size_t b = i; b < j; ++b) {
        if (a == b) continue;
        for (const std::int32_t neighbour : ring[static_cast<std::size_t>(by_group[b].second)])
          if (copy_group[static_cast<std::size_t>(neighbour)] != by_group[a].first) add(by_group[a].second, neighbour);
      }
    i = j;
  }
  result.copy_edges = static_cast<std::int32_t>(result.edges.size());

  // Pieces: of the triangles alone (reported), then with the copy ties.
  detail::UnionFind sets(n);
  for (const Triangle& t : triangles) sets.join(t[0], t[1]), sets.join(t[1], t[2]);
  for (std::size_t v = 0; v < n; ++v) result.components += sets.root(static_cast<std::int32_t>(v)) == static_cast<std::int32_t>(v);
  for (const VertexPair& e : result.edges) sets.join(e[0], e[1]);
  std::vector<std::int32_t> piece(n), piece_size;
  {
    std::vector<std::int32_t> id_of_root(n, -1);
    for (std::size_t v = 0; v < n; ++v) {
      const auto root = static_cast<std::size_t>(sets.root(static_cast<std::int32_t>(v)));
      if (id_of_root[root] < 0) {
        id_of_root[root] = static_cast<std::int32_t>(piece_size.size());
        piece_size.push_back(0);
      }
      piece[v] = id_of_root[root];
      ++piece_size[static_cast<std::size_t>(piece[v])];
    }
  }
  const std::size_t pieces = piece_size.size();
  std::vector<std::uint8_t> in_body(pieces, 0);
  for (const std::int32_t v : held) in_body[static_cast<std::size_t>(piece[static_cast<std::size_t>(v)])] = 1;
  if (held.empty())
    in_body[static_cast<std::size_t>(std::max_element(piece_size.begin(), piece_size.end()) - piece_size.begin())] = 1;

  // Parts, nearest first; `dist2` is each free vertex's squared distance to the body so far.
  std::vector<std::int32_t> body;
  for (std::size_t v = 0; v < n; ++v)
    if (in_body[static_cast<std::size_t>(piece[v])]) body.push_back(static_cast<std::int32_t>(v));
  std::vector<double> dist2(n, std::numeric_limits<double>::infinity());
  auto closer_to = [&](std::span<const std::int32_t> targets) {
    for (std::size_t v = 0; v < n; ++v) {
      if (in_body[static_cast<std::size_t>(piece[v])]) continue;
      for (const std::int32_t b : targets)
        dist2[v] = std::min(dist2[v], (rest[v] - rest[static_cast<std::size_t>(b)]).squaredNorm());
    }
  };
  closer_to(body);
  for (;;) {
    std::int32_t part = -1;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t v = 0; v < n; ++v)
      if (!in_body[static_cast<std::size_t>(piece[v])] && (part < 0 || dist2[v] < best))
        part = piece[v], best = dist2[v];
    if (part < 0) break;
    std::vector<std::int32_t> members;
    Eigen::AlignedBox3d part_box;
    for (std::size_t v = 0; v < n; ++v)
      if (piece[v] == part) members.push_back(static_cast<std::int32_t>(v)), part_box.extend(rest[v]);
    // The side that faces the body: within a quarter of the part's size of its nearest point.
    const double reach = std::sqrt(best) + 0.25 * part_box.diagonal().norm();
    std::vector<std::int32_t> near;
    for (const std::int32_t v : members)
      if (std::sqrt(dist2[static_cast<std::size_t>(v)]) <= reach) near.push_back(v);
    // Anchors spread over it: farthest-point sampling from the nearest vertex.
    std::vector<std::int32_t> anchors;
    std::vector<double> spread(near.size(), std::numeric_limits<double>::infinity());
    std::int32_t next = *std::min_element(near.begin(), near.end(), [&](std::int32_t a, std::int32_t b) {
      return dist2[static_cast<std::size_t>(a)] < dist2[static_cast<std::size_t>(b)];
    });
    while (static_cast<std::int32_t>(anchors.size()) < options.anchors) {
      const std::int32_t anchor = next;
      anchors.push_back(anchor);
      double farthest = 0;
      for (std::size_t i = 0; i < near.size(); ++i) {
        spread[i] = std::min(spread[i], (rest[static_cast<std::size_t>(near[i])] - rest[static_cast<std::size_t>(anchor)]).squaredNorm());
        if (spread[i] > farthest) farthest = spread[i], next = near[i];
      }
      if (!(farthest > min_length * min_length)) break;
    }
    for (const std::int32_t a : anchors) {
      std::vector<std::pair<double, std::int32_t>> by_distance;
      for (const std::int32_t b : body) {
        const double d2 = (rest[static_cast<std::size_t>(a)] - rest[static_cast<std::size_t>(b)]).squaredNorm();
        if (d2 > min_length * min_length) by_distance.emplace_back(d2, b);
      }
      const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(options.partners), by_distance.size());
      std::partial_sort(by_distance.begin(), by_distance.begin() + static_cast<std::ptrdiff_t>(k), by_distance.end());
      for (std::size_t i = 0; i < k; ++i) add(a, by_distance[i].second);
    }
    in_body[static_cast<std::size_t>(part)] = 1;
    body.insert(body.end(), members.begin(), members.end());
    closer_to(members);
    ++result.glued_parts;
  }
  *out = std::move(result);
  return Status::ok_status();
}

}  // namespace shellik::baker

#include "gpu_layout.h"

#include <algorithm>
#include <cstring>
#include <limits>

namespace shellik::gpu::detail {
namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

// The rest bounding box's centre (UpsampleData::rest_box_centre), in double
// then rounded once to float.
void rest_centre(const UpsampleData& data, double o[3]) {
  data.rest_box_centre(o);
  for (int k = 0; k < 3; ++k) o[k] = static_cast<float>(o[k]);
}

// One triangle around a vertex p: its other corners b → c, in order.
struct Edge {
  std::uint32_t b, c;
  bool used;
};

// The fan's edges chained into strips: each strip starts where no unused
// edge ends (a boundary of the fan) if it can, then follows c → the next
// edge's b. A strip that comes back to its first vertex drops that repeat
// and flags its new last entry kRingEnd, so a closed manifold fan of m edges
// becomes m entries.
void append_strips(std::vector<Edge>& edges, std::vector<std::uint32_t>* strips) {
  if (edges.size() > kMaxChainedValence) {
    for (const Edge& e : edges) {
      strips->push_back(e.b | kStripStart);
      strips->push_back(e.c);
    }
    return;
  }
  std::size_t left = edges.size();
  while (left > 0) {
    std::size_t start = edges.size();
    for (std::size_t i = 0; i < edges.size() && start == edges.size(); ++i) {
      if (edges[i].used) continue;
      bool continues_another = false;
      for (const Edge& e : edges) continues_another |= !e.used && e.c == edges[i].b && &e != &edges[i];
      if (!continues_another) start = i;
    }
    if (start == edges.size())  // every remaining edge continues another: a closed loop
      for (std::size_t i = 0; i < edges.size() && start == edges.size(); ++i)
        if (!edges[i].used) start = i;
    const std::size_t first = strips->size();
    strips->push_back(edges[start].b | kStripStart);
    std::size_t at = start;
    while (at != edges.size()) {
      edges[at].used = true;
      --left;
      strips->push_back(edges[at].c);
      const std::uint32_t next_b = edges[at].c;
      at = edges.size();
      for (std::size_t i = 0; i < edges.size() && at == edges.size(); ++i)
        if (!edges[i].used && edges[i].b == next_b) at = i;
    }
    if (strips->back() == ((*strips)[first] & kEntryIndex)) {
      strips->pop_back();
      strips->back() |= kRingEnd;
    }
  }
}

Float4 relative(const Float4& p, const double o[3]) {
  return {static_cast<float>(p.x - o[0]), static_cast<float>(p.y - o[1]), static_cast<float>(p.z - o[2]), 0.0f};
}

}  // namespace

Status build_gpu_layout(const UpsampleData& data, GpuLayout* out) {
  GpuLayout& g = *out;
  const std::uint32_t nr = data.render_vertex_count, ns = data.shell_vertex_count;
  g = GpuLayout{};
  g.render_count = nr;
  g.coarse_count = data.coarse_vertex_count;
  g.example_count = data.example_count;

  // Each shell vertex's layout vertex: its first render vertex, else an extra
  // one after the render vertices when a fan needs it.
  std::vector<std::uint32_t> layout_of(ns, kNone);
  std::vector<std::uint32_t> shell_of(data.render_to_shell.begin(), data.render_to_shell.end());
  for (std::uint32_t r = 0; r < nr; ++r)
    if (layout_of[shell_of[r]] == kNone) layout_of[shell_of[r]] = r;
  std::uint64_t pair_count = 0;
  for (std::uint32_t r = 0; r < nr; ++r) {
    const std::uint32_t s = data.render_to_shell[r];
    for (std::uint32_t t = data.vertex_triangle_offsets[s]; t < data.vertex_triangle_offsets[s + 1]; ++t) {
      const std::uint32_t* tri = &data.shell_triangles[3 * std::size_t{data.vertex_triangles[t]}];
      pair_count += (tri[0] == s || tri[1] == s || tri[2] == s) ? 1 : 3;
      for (int c = 0; c < 3; ++c)
        if (layout_of[tri[c]] == kNone) {
          layout_of[tri[c]] = static_cast<std::uint32_t>(shell_of.size());
          shell_of.push_back(tri[c]);
        }
    }
  }
  if (pair_count > std::numeric_limits<std::uint32_t>::max() / 2 || shell_of.size() > kEntryIndex ||
      shell_of.size() * std::size_t{data.example_count} > std::numeric_limits<std::uint32_t>::max())
    return Status::error(ErrorCode::kInvalidArgument, "create_binding: the binding's triangle fans (%llu pairs) or "
                         "detail overflow 32-bit indices", static_cast<unsigned long long>(pair_count));
  const auto nl = static_cast<std::uint32_t>(shell_of.size());
  g.layout_count = nl;

  double o[3];
  rest_centre(data, o);
  g.rest.resize(nl);
  g.influence_index.resize(8 * std::size_t{nl});
  g.influence_weight.resize(8 * std::size_t{nl});
  g.detail.resize(std::size_t{data.example_count} * nl);
  for (std::uint32_t v = 0; v < nl; ++v) {
    const std::uint32_t s = shell_of[v];
    g.rest[v] = relative(data.shell_rest[s], o);
    std::memcpy(&g.influence_index[8 * std::size_t{v}], data.influences[s].index, 8 * sizeof(std::uint32_t));
    std::memcpy(&g.influence_weight[8 * std::size_t{v}], data.influences[s].weight, 8 * sizeof(float));
    for (std::uint32_t i = 0; i < data.example_count; ++i)
      g.detail[std::size_t{i} * nl + v] = data.detail[std::size_t{i} * ns + s];
  }
  g.coarse_rest.resize(data.coarse_vertex_count);
  for (std::uint32_t j = 0; j < data.coarse_vertex_count; ++j) g.coarse_rest[j] = relative(data.coarse_rest[j], o);

  g.fan_offsets.resize(std::size_t{nr} + 1);
  g.fan_strips.reserve(2 * pair_count);
  std::vector<Edge> edges;
  for (std::uint32_t r = 0; r < nr; ++r) {
    g.fan_offsets[r] = static_cast<std::uint32_t>(g.fan_strips.size());
    const std::uint32_t s = data.render_to_shell[r];
    edges.clear();
    for (std::uint32_t t = data.vertex_triangle_offsets[s]; t < data.vertex_triangle_offsets[s + 1]; ++t) {
      const std::uint32_t* tri = &data.shell_triangles[3 * std::size_t{data.vertex_triangles[t]}];
      const auto edge = [&](std::uint32_t b, std::uint32_t c) { edges.push_back({layout_of[b], layout_of[c], false}); };
      // (b − a) × (c − a) turned to start at s; a triangle without s is the
      // sum over its edges of (x − p_s) × (y − p_s), which is the same vector.
      if (tri[0] == s) {
        edge(tri[1], tri[2]);
      } else if (tri[1] == s) {
        edge(tri[2], tri[0]);
      } else if (tri[2] == s) {
        edge(tri[0], tri[1]);
      } else {
        edge(tri[0], tri[1]);
        edge(tri[1], tri[2]);
        edge(tri[2], tri[0]);
      }
    }
    append_strips(edges, &g.fan_strips);
  }
  g.fan_offsets[nr] = static_cast<std::uint32_t>(g.fan_strips.size());
  return Status::ok_status();
}

}  // namespace shellik::gpu::detail

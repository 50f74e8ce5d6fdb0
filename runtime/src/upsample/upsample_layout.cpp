// UpsampleLayout::create: the binding of upsample.h rearranged for the fast
// upsampler's phase 2 (fast_upsample.h, upsample_kernels.h), what phase 1
// needs to align the quaternions' signs, and phase 3's triangle fans.
#include <algorithm>
#include <cmath>
#include <utility>

#include "shellik/fast_upsample.h"
#include "upsample_kernels.h"

namespace shellik {
namespace {

// Breadth-first order over the pairs (first influence, weighted other
// influence) of every shell vertex: phase 1 gives each coarse vertex the sign
// that puts it in its parent's hemisphere, then checks every pair.
void sign_graph(const UpsampleData& d, Vector<std::uint32_t>* order, Vector<std::uint32_t>* parent,
                Vector<std::uint32_t>* pair_a, Vector<std::uint32_t>* pair_b) {
  const std::uint32_t nc = d.coarse_vertex_count;
  Vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  for (const Influences& in : d.influences)
    for (std::uint32_t k = 1; k < kMaxInfluences; ++k)
      if (in.weight[k] != 0.0f && in.index[k] != in.index[0])
        pairs.emplace_back(std::min(in.index[0], in.index[k]), std::max(in.index[0], in.index[k]));
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  pair_a->resize(pairs.size());
  pair_b->resize(pairs.size());
  Vector<std::uint32_t> offsets(nc + 1, 0), neighbours(2 * pairs.size());
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    (*pair_a)[i] = pairs[i].first;
    (*pair_b)[i] = pairs[i].second;
    ++offsets[pairs[i].first + 1];
    ++offsets[pairs[i].second + 1];
  }
  for (std::uint32_t j = 0; j < nc; ++j) offsets[j + 1] += offsets[j];
  Vector<std::uint32_t> fill(offsets.begin(), offsets.end() - 1);
  for (const auto& [a, b] : pairs) {
    neighbours[fill[a]++] = b;
    neighbours[fill[b]++] = a;
  }
  order->clear();
  order->reserve(nc);
  parent->assign(nc, detail::kNoParent);
  Vector<bool> seen(nc, false);
  for (std::uint32_t root = 0; root < nc; ++root) {
    if (seen[root]) continue;
    seen[root] = true;
    std::size_t head = order->size();
    order->push_back(root);
    for (; head < order->size(); ++head) {
      const std::uint32_t j = (*order)[head];
      for (std::uint32_t e = offsets[j]; e < offsets[j + 1]; ++e) {
        const std::uint32_t n = neighbours[e];
        if (seen[n]) continue;
        seen[n] = true;
        (*parent)[n] = j;
        order->push_back(n);
      }
    }
  }
}

// Phase 3's input: per render vertex, the corners of the triangles around its
// shell vertex, as render vertices (each shell vertex's first), so that the
// normals read phase 2's output directly.
Status fans(const UpsampleData& d, Vector<std::uint32_t>* offsets, Vector<std::uint32_t>* corners) {
  constexpr std::uint32_t kNone = 0xffffffffu;
  Vector<std::uint32_t> first_render(d.shell_vertex_count, kNone);
  for (std::uint32_t r = d.render_vertex_count; r-- > 0;) first_render[d.render_to_shell[r]] = r;
  offsets->assign(d.render_vertex_count + 1, 0);
  for (std::uint32_t r = 0; r < d.render_vertex_count; ++r) {
    const std::uint32_t v = d.render_to_shell[r];
    (*offsets)[r + 1] = (*offsets)[r] + (d.vertex_triangle_offsets[v + 1] - d.vertex_triangle_offsets[v]);
  }
  corners->resize(3 * static_cast<std::size_t>(offsets->back()));
  std::size_t out = 0;
  for (std::uint32_t r = 0; r < d.render_vertex_count; ++r) {
    const std::uint32_t v = d.render_to_shell[r];
    for (std::uint32_t t = d.vertex_triangle_offsets[v]; t < d.vertex_triangle_offsets[v + 1]; ++t)
      for (std::size_t c = 0; c < 3; ++c) {
        const std::uint32_t s = d.shell_triangles[3 * static_cast<std::size_t>(d.vertex_triangles[t]) + c];
        if (first_render[s] == kNone)
          return Status::error(ErrorCode::kCorruptAsset,
                               "upsample layout: shell vertex %u (a corner of triangle %u) has no render vertex", s,
                               d.vertex_triangles[t]);
        (*corners)[out++] = first_render[s];
      }
  }
  return Status::ok_status();
}

}  // namespace

Status UpsampleLayout::create(const UpsampleData& data, UpsampleLayout* out) {
  if (out == nullptr) return Status::error(ErrorCode::kInvalidArgument, "upsample layout: no output");
  if (Status s = data.validate(); !s.ok()) return s;
  UpsampleLayout l;
  const std::uint32_t nr = data.render_vertex_count, ns = data.shell_vertex_count, e = data.example_count;
  l.render_count_ = nr;
  l.coarse_count_ = data.coarse_vertex_count;
  l.example_count_ = e;

  // Origin: the rest bounding box's centre (UpsampleData::rest_box_centre).
  double origin[3];
  data.rest_box_centre(origin);
  for (int k = 0; k < 3; ++k) l.origin_[k] = static_cast<float>(origin[k]);
  l.coarse_rest_.resize(data.coarse_vertex_count);
  for (std::uint32_t j = 0; j < data.coarse_vertex_count; ++j) {
    const Float4& c = data.coarse_rest[j];
    l.coarse_rest_[j] = {static_cast<float>(c.x - origin[0]), static_cast<float>(c.y - origin[1]),
                         static_cast<float>(c.z - origin[2]), 0.0f};
  }

  const std::size_t rows = detail::block_rows(e);
  const std::size_t block_count = (static_cast<std::size_t>(nr) + detail::kBlock - 1) / detail::kBlock;
  l.index_.assign(block_count * detail::kBlock, Index8{});
  l.weight_.assign(block_count * detail::kBlock, Lane8{});
  l.blocks_.assign(block_count * rows, Lane8{});
  for (std::uint32_t r = 0; r < nr; ++r) {
    const std::uint32_t v = data.render_to_shell[r];
    const Influences& in = data.influences[v];
    for (std::uint32_t k = 0; k < kMaxInfluences; ++k) {
      l.index_[r].v[k] = in.index[k];
      l.weight_[r].v[k] = in.weight[k];
    }
    Lane8* block = &l.blocks_[(r / detail::kBlock) * rows];
    const std::uint32_t lane = r % detail::kBlock;
    const Float4& p = data.shell_rest[v];
    block[0].v[lane] = static_cast<float>(p.x - origin[0]);
    block[1].v[lane] = static_cast<float>(p.y - origin[1]);
    block[2].v[lane] = static_cast<float>(p.z - origin[2]);
    for (std::uint32_t i = 0; i < e; ++i) {
      const Float4& dv = data.detail[static_cast<std::size_t>(i) * ns + v];
      block[3 + 3 * i].v[lane] = dv.x;
      block[4 + 3 * i].v[lane] = dv.y;
      block[5 + 3 * i].v[lane] = dv.z;
    }
  }
  if (Status s = fans(data, &l.fan_offsets_, &l.fan_corners_); !s.ok()) return s;
  sign_graph(data, &l.order_, &l.parent_, &l.pair_a_, &l.pair_b_);
  *out = std::move(l);
  return Status::ok_status();
}

std::size_t UpsampleLayout::memory_bytes() const {
  return sizeof(*this) + sizeof(Index8) * index_.size() + sizeof(Lane8) * (weight_.size() + blocks_.size()) +
         sizeof(Float4) * coarse_rest_.size() +
         sizeof(std::uint32_t) * (order_.size() + parent_.size() + pair_a_.size() + pair_b_.size() +
                                  fan_offsets_.size() + fan_corners_.size());
}

}  // namespace shellik

// UpsampleLayout::create: the binding of upsample.h rearranged for the fast
// upsampler's phase 2 (fast_upsample.h, upsample_kernels.h), and what phase 1
// needs to align the quaternions' signs.
#include <algorithm>
#include <cmath>
#include <utility>

#include "shellik/fast_upsample.h"
#include "upsample_kernels.h"

namespace shellik {
namespace {

struct Vec3d {
  double x = 0, y = 0, z = 0;
};
Vec3d operator-(const Vec3d& a, const Vec3d& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
Vec3d cross(const Vec3d& a, const Vec3d& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
double length(const Vec3d& a) { return std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z); }

// The area-weighted normal of shell vertex v (twice the area, unnormalised)
// over the CSR's triangles, with every shell position moved by `offset`
// (example i's detail, or nothing): the reference's normal with the detail
// added in the rest frame.
Vec3d one_ring_normal(const UpsampleData& d, std::uint32_t v, const Float4* offset) {
  const auto at = [&](std::uint32_t s) {
    Vec3d p{d.shell_rest[s].x, d.shell_rest[s].y, d.shell_rest[s].z};
    if (offset != nullptr) p = {p.x + offset[s].x, p.y + offset[s].y, p.z + offset[s].z};
    return p;
  };
  Vec3d n;
  for (std::uint32_t t = d.vertex_triangle_offsets[v]; t < d.vertex_triangle_offsets[v + 1]; ++t) {
    const std::uint32_t* tri = &d.shell_triangles[3 * static_cast<std::size_t>(d.vertex_triangles[t])];
    const Vec3d a = at(tri[0]);
    const Vec3d f = cross(at(tri[1]) - a, at(tri[2]) - a);
    n = {n.x + f.x, n.y + f.y, n.z + f.z};
  }
  return n;
}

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

}  // namespace

Status UpsampleLayout::create(const UpsampleData& data, UpsampleLayout* out) {
  if (out == nullptr) return Status::error(ErrorCode::kInvalidArgument, "upsample layout: no output");
  if (Status s = data.validate(); !s.ok()) return s;
  UpsampleLayout l;
  const std::uint32_t nr = data.render_vertex_count, ns = data.shell_vertex_count, e = data.example_count;
  l.render_count_ = nr;
  l.coarse_count_ = data.coarse_vertex_count;
  l.example_count_ = e;

  // Origin: the rest bounding box's centre, so that R P + t does not cancel
  // digits for a mesh modelled far from 0.
  double lo[3] = {data.shell_rest[0].x, data.shell_rest[0].y, data.shell_rest[0].z};
  double hi[3] = {lo[0], lo[1], lo[2]};
  for (const Float4& p : data.shell_rest) {
    const double c[3] = {p.x, p.y, p.z};
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], c[k]);
      hi[k] = std::max(hi[k], c[k]);
    }
  }
  double origin[3];
  for (int k = 0; k < 3; ++k) {
    origin[k] = 0.5 * (lo[k] + hi[k]);
    l.origin_[k] = static_cast<float>(origin[k]);
  }
  l.coarse_rest_.resize(data.coarse_vertex_count);
  for (std::uint32_t j = 0; j < data.coarse_vertex_count; ++j) {
    const Float4& c = data.coarse_rest[j];
    l.coarse_rest_[j] = {static_cast<float>(c.x - origin[0]), static_cast<float>(c.y - origin[1]),
                         static_cast<float>(c.z - origin[2]), 0.0f};
  }

  // Per shell vertex: the rest normal and each example's change of it, scaled
  // so that the largest has length 1 (any positive factor: the runtime
  // normalises), which keeps huge or tiny triangles in float range.
  const std::size_t rows = detail::block_rows(e);
  Vector<float> shell_normals(static_cast<std::size_t>(ns) * 3 * (1 + e));
  Vector<Vec3d> change(e);
  for (std::uint32_t v = 0; v < ns; ++v) {
    const Vec3d n0 = one_ring_normal(data, v, nullptr);
    double largest = length(n0);
    for (std::uint32_t i = 0; i < e; ++i) {
      change[i] = one_ring_normal(data, v, &data.detail[static_cast<std::size_t>(i) * ns]) - n0;
      largest = std::max(largest, length(change[i]));
    }
    const double s = largest > 0.0 ? 1.0 / largest : 1.0;
    float* dst = &shell_normals[static_cast<std::size_t>(v) * 3 * (1 + e)];
    dst[0] = static_cast<float>(n0.x * s);
    dst[1] = static_cast<float>(n0.y * s);
    dst[2] = static_cast<float>(n0.z * s);
    for (std::uint32_t i = 0; i < e; ++i) {
      dst[3 + 3 * i] = static_cast<float>(change[i].x * s);
      dst[4 + 3 * i] = static_cast<float>(change[i].y * s);
      dst[5 + 3 * i] = static_cast<float>(change[i].z * s);
    }
  }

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
    const float* n = &shell_normals[static_cast<std::size_t>(v) * 3 * (1 + e)];
    for (int c = 0; c < 3; ++c) block[3 + c].v[lane] = n[c];
    for (std::uint32_t i = 0; i < e; ++i) {
      const Float4& dv = data.detail[static_cast<std::size_t>(i) * ns + v];
      block[6 + 3 * i].v[lane] = dv.x;
      block[7 + 3 * i].v[lane] = dv.y;
      block[8 + 3 * i].v[lane] = dv.z;
      for (std::uint32_t c = 0; c < 3; ++c) block[6 + 3 * e + 3 * i + c].v[lane] = n[3 + 3 * i + c];
    }
  }
  sign_graph(data, &l.order_, &l.parent_, &l.pair_a_, &l.pair_b_);
  *out = std::move(l);
  return Status::ok_status();
}

std::size_t UpsampleLayout::memory_bytes() const {
  return sizeof(*this) + sizeof(Index8) * index_.size() + sizeof(Lane8) * (weight_.size() + blocks_.size()) +
         sizeof(Float4) * coarse_rest_.size() +
         sizeof(std::uint32_t) * (order_.size() + parent_.size() + pair_a_.size() + pair_b_.size());
}

}  // namespace shellik

// ShellModel's regions (issue 31, shell_model.h): the checks an asset's
// region section must pass, and the per-vertex and per-edge mixes of the
// region weights that every energy term and the upsampler use.
#include <algorithm>
#include <cmath>

#include "shellik/shell_model.h"

namespace shellik {

Status ShellModel::set_regions(const ShellRegionsDesc& d) {
  const auto n = static_cast<std::size_t>(vertex_count());
  const std::int32_t R = d.region_count;
  if (R < 1 || R > kMaxRegions)
    return Status::error(ErrorCode::kCorruptAsset, "regions: %d regions; 1 to %d are allowed", R, kMaxRegions);
  if (d.vertex_offsets.size() != n + 1 || d.vertex_offsets[0] != 0 || d.vertex_offsets[n] != d.weights.size())
    return Status::error(ErrorCode::kCorruptAsset,
                         "regions: the per-vertex table has %zu offsets and %zu weights for %zu vertices",
                         d.vertex_offsets.size(), d.weights.size(), n);
  Vector<double> coverage(static_cast<std::size_t>(R), 0.0);
  for (std::size_t v = 0; v < n; ++v) {
    const std::uint32_t b = d.vertex_offsets[v], e = d.vertex_offsets[v + 1];
    if (e < b || e > d.weights.size() || e - b < 1 || e - b > static_cast<std::uint32_t>(kMaxRegionsPerVertex))
      return Status::error(ErrorCode::kCorruptAsset, "regions: vertex %zu has %d region weights; 1 to %d are allowed", v,
                           static_cast<int>(e) - static_cast<int>(b), kMaxRegionsPerVertex);
    double sum = 0.0;
    for (std::uint32_t p = b; p < e; ++p) {
      const RegionWeight& w = d.weights[p];
      if (w.region < 0 || w.region >= R)
        return Status::error(ErrorCode::kCorruptAsset, "regions: vertex %zu names region %d of %d", v, w.region, R);
      if (!std::isfinite(w.weight) || !(w.weight > 0.0) || w.weight > 1.0 + 1e-6)
        return Status::error(ErrorCode::kCorruptAsset, "regions: vertex %zu has weight %g for region %d; (0, 1] is allowed",
                             v, w.weight, w.region);
      for (std::uint32_t q = b; q < p; ++q)
        if (d.weights[q].region == w.region)
          return Status::error(ErrorCode::kCorruptAsset, "regions: vertex %zu names region %d twice", v, w.region);
      sum += w.weight;
      coverage[static_cast<std::size_t>(w.region)] += w.weight;
    }
    if (!(std::abs(sum - 1.0) <= 1e-4))
      return Status::error(ErrorCode::kCorruptAsset, "regions: the weights of vertex %zu sum to %.9g, not 1", v, sum);
  }
  for (std::int32_t r = 0; r < R; ++r)
    if (!(coverage[static_cast<std::size_t>(r)] > 0.0))
      return Status::error(ErrorCode::kCorruptAsset, "regions: region %d has no vertex", r);
  for (std::size_t p = 0; p < d.adjacency.size(); ++p) {
    const VertexPair& a = d.adjacency[p];
    if (a[0] < 0 || a[1] >= R || a[0] >= a[1] || (p > 0 && !(d.adjacency[p - 1] < a)))
      return Status::error(ErrorCode::kCorruptAsset,
                           "regions: adjacency pair %zu (%d, %d) is not an ascending pair r < s of %d regions", p, a[0],
                           a[1], R);
  }

  region_count_ = R;
  vertex_region_offsets_.assign(d.vertex_offsets.begin(), d.vertex_offsets.end());
  vertex_regions_.assign(d.weights.begin(), d.weights.end());
  // Renormalised in double: the asset stores floats.
  for (std::size_t v = 0; v < n; ++v) {
    double sum = 0.0;
    for (std::uint32_t p = vertex_region_offsets_[v]; p < vertex_region_offsets_[v + 1]; ++p) sum += vertex_regions_[p].weight;
    for (std::uint32_t p = vertex_region_offsets_[v]; p < vertex_region_offsets_[v + 1]; ++p) vertex_regions_[p].weight /= sum;
  }
  region_adjacency_.assign(d.adjacency.begin(), d.adjacency.end());
  // An edge: the mean of its two vertices' weights, regions ascending.
  const auto edges = topology_.edges();
  edge_region_offsets_.assign(1, 0);
  edge_regions_.clear();
  for (const EdgeStencil& s : edges) {
    RegionWeight merged[2 * kMaxRegionsPerVertex];
    int count = 0;
    for (const std::int32_t v : {s.p1, s.p2})
      for (const RegionWeight& w : vertex_regions(v)) {
        int at = 0;
        while (at < count && merged[at].region != w.region) ++at;
        if (at == count) merged[count++] = {w.region, 0.0};
        merged[at].weight += 0.5 * w.weight;
      }
    // Insertion sort by region (a handful; std::sort trips GCC 12's -Warray-bounds here).
    for (int a = 1; a < count; ++a)
      for (int b = a; b > 0 && merged[b].region < merged[b - 1].region; --b) std::swap(merged[b], merged[b - 1]);
    edge_regions_.insert(edge_regions_.end(), merged, merged + count);
    edge_region_offsets_.push_back(static_cast<std::uint32_t>(edge_regions_.size()));
  }
  // Each region's share of the rest area (a third of each triangle per corner).
  region_area_.assign(static_cast<std::size_t>(R), 0.0);
  double total = 0.0;
  for (const Triangle& t : topology_.triangles()) {
    const double a = 0.5 * (rest_[static_cast<std::size_t>(t[1])] - rest_[static_cast<std::size_t>(t[0])])
                               .cross(rest_[static_cast<std::size_t>(t[2])] - rest_[static_cast<std::size_t>(t[0])])
                               .norm();
    total += a;
    for (int c = 0; c < 3; ++c)
      for (const RegionWeight& w : vertex_regions(t[c])) region_area_[static_cast<std::size_t>(w.region)] += w.weight * a / 3.0;
  }
  for (double& a : region_area_) a = total > 0.0 ? a / total : 1.0 / R;
  return Status::ok_status();
}

namespace {

void mix(std::span<const RegionWeight> regions, std::int32_t k, std::span<const double> region_alpha, double* out) {
  std::fill(out, out + k, 0.0);
  for (const RegionWeight& w : regions) {
    const double* a = region_alpha.data() + static_cast<std::size_t>(w.region) * static_cast<std::size_t>(k);
    for (std::int32_t i = 0; i < k; ++i) out[i] += w.weight * a[i];
  }
}

}  // namespace

void ShellModel::vertex_alpha(std::int32_t v, std::span<const double> region_alpha, double* out) const {
  if (region_count_ == 1) {
    std::copy(region_alpha.begin(), region_alpha.begin() + example_count_, out);
    return;
  }
  mix(vertex_regions(v), example_count_, region_alpha, out);
}

void ShellModel::edge_alpha(std::int32_t edge, std::span<const double> region_alpha, double* out) const {
  if (region_count_ == 1) {
    std::copy(region_alpha.begin(), region_alpha.begin() + example_count_, out);
    return;
  }
  mix(edge_regions(edge), example_count_, region_alpha, out);
}

void ShellModel::mean_alpha(std::span<const double> region_alpha, double* out) const {
  const auto k = static_cast<std::size_t>(example_count_);
  std::fill(out, out + k, 0.0);
  for (std::int32_t r = 0; r < region_count_; ++r)
    for (std::size_t i = 0; i < k; ++i)
      out[i] += region_area_[static_cast<std::size_t>(r)] * region_alpha[static_cast<std::size_t>(r) * k + i];
}

}  // namespace shellik

#include "regions.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <vector>

namespace shellik::baker {

bool parse_region_method(const std::string& name, RegionMethod* out) {
  if (name == "motion") *out = RegionMethod::kMotion;
  else if (name == "rest") *out = RegionMethod::kRest;
  else return false;
  return true;
}

const char* region_method_name(RegionMethod method) { return method == RegionMethod::kMotion ? "motion" : "rest"; }

namespace {

using Descriptor = std::vector<double>;  // row-major: n rows of `dims`

// Each vertex's features: the rest position and, for kMotion, its
// displacement in every example; each group standardised (centred, unit mean
// squared norm) so that neither the mesh's size nor a body-wide translation
// of an example decides the clusters.
Descriptor describe(const ShellModel& m, const RegionOptions& o, std::int32_t* dims) {
  const auto n = static_cast<std::size_t>(m.vertex_count());
  const std::int32_t k = o.method == RegionMethod::kMotion ? m.example_count() : 0;
  *dims = 3 + 3 * k;
  Descriptor d(n * static_cast<std::size_t>(*dims), 0.0);
  const auto rest = m.rest_positions();
  for (std::size_t v = 0; v < n; ++v) {
    double* row = d.data() + v * static_cast<std::size_t>(*dims);
    for (int c = 0; c < 3; ++c) row[c] = rest[v][c];
    for (std::int32_t i = 0; i < k; ++i)
      for (int c = 0; c < 3; ++c) row[3 + 3 * i + c] = m.example_positions(i)[v][c] - rest[v][c];
  }
  auto standardise = [&](std::int32_t first, std::int32_t count, double weight) {
    if (count == 0) return;
    std::vector<double> mean(static_cast<std::size_t>(count), 0.0);
    for (std::size_t v = 0; v < n; ++v)
      for (std::int32_t c = 0; c < count; ++c) mean[static_cast<std::size_t>(c)] += d[v * *dims + first + c] / static_cast<double>(n);
    double spread = 0.0;
    for (std::size_t v = 0; v < n; ++v)
      for (std::int32_t c = 0; c < count; ++c) {
        double& x = d[v * *dims + first + c];
        x -= mean[static_cast<std::size_t>(c)];
        spread += x * x / static_cast<double>(n);
      }
    const double scale = spread > 0.0 ? weight / std::sqrt(spread) : 0.0;
    for (std::size_t v = 0; v < n; ++v)
      for (std::int32_t c = 0; c < count; ++c) d[v * *dims + first + c] *= scale;
  };
  standardise(0, 3, 1.0);
  standardise(3, 3 * k, o.motion_weight);
  return d;
}

double distance2(const double* a, const double* b, std::int32_t dims) {
  double s = 0.0;
  for (std::int32_t c = 0; c < dims; ++c) s += (a[c] - b[c]) * (a[c] - b[c]);
  return s;
}

// Lloyd's k-means from a farthest-point start (the first centre: the vertex
// nearest the mean), ties to the lower index: deterministic.
std::vector<std::int32_t> cluster(const Descriptor& d, std::size_t n, std::int32_t dims, std::int32_t count) {
  std::vector<double> centres;
  std::vector<double> nearest(n, std::numeric_limits<double>::infinity());
  std::size_t first = 0;
  {
    std::vector<double> mean(static_cast<std::size_t>(dims), 0.0);
    for (std::size_t v = 0; v < n; ++v)
      for (std::int32_t c = 0; c < dims; ++c) mean[static_cast<std::size_t>(c)] += d[v * dims + c] / static_cast<double>(n);
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t v = 0; v < n; ++v)
      if (const double e = distance2(&d[v * dims], mean.data(), dims); e < best) best = e, first = v;
  }
  std::size_t pick = first;
  for (std::int32_t r = 0; r < count; ++r) {
    centres.insert(centres.end(), d.begin() + static_cast<std::ptrdiff_t>(pick * dims),
                   d.begin() + static_cast<std::ptrdiff_t>((pick + 1) * dims));
    double far = -1.0;
    for (std::size_t v = 0; v < n; ++v) {
      nearest[v] = std::min(nearest[v], distance2(&d[v * dims], &centres[static_cast<std::size_t>(r) * dims], dims));
      if (nearest[v] > far) far = nearest[v], pick = v;
    }
  }
  std::vector<std::int32_t> label(n, 0);
  for (int iteration = 0; iteration < 50; ++iteration) {
    bool changed = false;
    for (std::size_t v = 0; v < n; ++v) {
      std::int32_t best_r = 0;
      double best = std::numeric_limits<double>::infinity();
      for (std::int32_t r = 0; r < count; ++r)
        if (const double e = distance2(&d[v * dims], &centres[static_cast<std::size_t>(r) * dims], dims); e < best)
          best = e, best_r = r;
      if (label[v] != best_r || iteration == 0) changed = changed || label[v] != best_r;
      label[v] = best_r;
    }
    if (!changed && iteration > 0) break;
    std::vector<double> sum(centres.size(), 0.0);
    std::vector<std::size_t> size(static_cast<std::size_t>(count), 0);
    for (std::size_t v = 0; v < n; ++v) {
      ++size[static_cast<std::size_t>(label[v])];
      for (std::int32_t c = 0; c < dims; ++c) sum[static_cast<std::size_t>(label[v]) * dims + c] += d[v * dims + c];
    }
    for (std::int32_t r = 0; r < count; ++r)
      if (size[static_cast<std::size_t>(r)] > 0)
        for (std::int32_t c = 0; c < dims; ++c)
          centres[static_cast<std::size_t>(r) * dims + c] =
              sum[static_cast<std::size_t>(r) * dims + c] / static_cast<double>(size[static_cast<std::size_t>(r)]);
  }
  return label;
}

// Every region one connected piece of the mesh: each label keeps its largest
// component (ties: the one with the lowest vertex), the other pieces join the
// neighbouring region they share most edges with. Labels then renumbered in
// order of their first vertex.
std::int32_t make_connected(const std::vector<std::vector<std::int32_t>>& neighbours, std::vector<std::int32_t>* label) {
  const std::size_t n = label->size();
  std::vector<std::int32_t> piece(n, -1);
  std::vector<std::size_t> piece_size;
  std::vector<std::int32_t> piece_label;
  for (std::size_t s = 0; s < n; ++s) {
    if (piece[s] >= 0) continue;
    const auto id = static_cast<std::int32_t>(piece_size.size());
    std::vector<std::size_t> stack{s};
    piece[s] = id;
    std::size_t size = 0;
    while (!stack.empty()) {
      const std::size_t v = stack.back();
      stack.pop_back();
      ++size;
      for (std::int32_t u : neighbours[v])
        if (piece[static_cast<std::size_t>(u)] < 0 && (*label)[static_cast<std::size_t>(u)] == (*label)[s]) {
          piece[static_cast<std::size_t>(u)] = id;
          stack.push_back(static_cast<std::size_t>(u));
        }
    }
    piece_size.push_back(size);
    piece_label.push_back((*label)[s]);
  }
  std::map<std::int32_t, std::int32_t> keep;  // label → its largest piece (pieces numbered by lowest vertex)
  for (std::size_t p = 0; p < piece_size.size(); ++p) {
    auto it = keep.find(piece_label[p]);
    if (it == keep.end() || piece_size[p] > piece_size[static_cast<std::size_t>(it->second)])
      keep[piece_label[p]] = static_cast<std::int32_t>(p);
  }
  std::vector<std::int32_t> out(n, -1);
  for (std::size_t v = 0; v < n; ++v)
    if (keep[(*label)[v]] == piece[v]) out[v] = (*label)[v];
  for (bool progress = true; progress;) {
    progress = false;
    for (std::size_t v = 0; v < n; ++v) {
      if (out[v] >= 0) continue;
      std::map<std::int32_t, int> votes;
      for (std::int32_t u : neighbours[v])
        if (out[static_cast<std::size_t>(u)] >= 0) ++votes[out[static_cast<std::size_t>(u)]];
      if (votes.empty()) continue;
      std::int32_t best = -1;
      int most = 0;
      for (const auto& [l, c] : votes)
        if (c > most) most = c, best = l;
      out[v] = best;
      progress = true;
    }
  }
  // A vertex with no labelled neighbour at all (a piece cut off from every
  // kept region, e.g. a free part): its own label.
  for (std::size_t v = 0; v < n; ++v)
    if (out[v] < 0) out[v] = (*label)[v];
  std::map<std::int32_t, std::int32_t> renumber;
  for (std::size_t v = 0; v < n; ++v)
    if (!renumber.count(out[v])) {
      const auto next = static_cast<std::int32_t>(renumber.size());
      renumber[out[v]] = next;
    }
  for (std::size_t v = 0; v < n; ++v) (*label)[v] = renumber[out[v]];
  return static_cast<std::int32_t>(renumber.size());
}

}  // namespace

Status assign_regions(const RegionOptions& o, ShellModel* model) {
  if (o.count < 1 || o.count > ShellModel::kMaxRegions)
    return Status::error(ErrorCode::kInvalidArgument, "regions: %d requested; 1 to %d are allowed", o.count,
                         ShellModel::kMaxRegions);
  if (o.blend_rings < -1 || o.blend_rings > 16 || !std::isfinite(o.motion_weight) || o.motion_weight < 0.0)
    return Status::error(ErrorCode::kInvalidArgument, "regions: blend rings %d (0 to 16) or motion weight %g (>= 0)",
                         o.blend_rings, o.motion_weight);
  const auto n = static_cast<std::size_t>(model->vertex_count());
  // At least ~8 vertices a region, so that a region has an interior.
  const std::int32_t count = std::min<std::int32_t>(o.count, static_cast<std::int32_t>(n / 8));
  if (count <= 1 || model->example_count() == 0) return Status::ok_status();

  std::vector<std::vector<std::int32_t>> neighbours(n);
  for (const EdgeStencil& e : model->topology().edges()) {
    neighbours[static_cast<std::size_t>(e.p1)].push_back(e.p2);
    neighbours[static_cast<std::size_t>(e.p2)].push_back(e.p1);
  }
  std::int32_t dims = 0;
  const Descriptor d = describe(*model, o, &dims);
  std::vector<std::int32_t> label = cluster(d, n, dims, count);
  const std::int32_t R = make_connected(neighbours, &label);
  if (R <= 1) return Status::ok_status();

  // Smooth borders: each region's indicator averaged over the one-ring,
  // blend_rings times; then the kMaxRegionsPerVertex largest kept, renormalised.
  const std::int32_t rings =
      o.blend_rings >= 0 ? o.blend_rings
                         : std::max(2, static_cast<std::int32_t>(std::lround(0.5 * std::sqrt(static_cast<double>(n) / R))));
  std::vector<double> w(n * static_cast<std::size_t>(R), 0.0), next(w.size());
  for (std::size_t v = 0; v < n; ++v) w[v * R + static_cast<std::size_t>(label[v])] = 1.0;
  for (std::int32_t round = 0; round < rings; ++round) {
    for (std::size_t v = 0; v < n; ++v)
      for (std::int32_t r = 0; r < R; ++r) {
        double s = w[v * R + r];
        for (std::int32_t u : neighbours[v]) s += w[static_cast<std::size_t>(u) * R + r];
        next[v * R + r] = s / (1.0 + static_cast<double>(neighbours[v].size()));
      }
    w.swap(next);
  }
  std::vector<std::uint32_t> offsets{0};
  std::vector<RegionWeight> weights;
  for (std::size_t v = 0; v < n; ++v) {
    std::vector<RegionWeight> mine;
    for (std::int32_t r = 0; r < R; ++r)
      if (w[v * R + r] > 0.0) mine.push_back({r, w[v * R + r]});
    // The vertex's own region first (so that every region keeps its
    // vertices), then by weight.
    const std::int32_t own = label[v];
    std::stable_sort(mine.begin(), mine.end(), [own](const RegionWeight& a, const RegionWeight& b) {
      return (a.region == own) != (b.region == own) ? a.region == own : a.weight > b.weight;
    });
    mine.resize(std::min<std::size_t>(mine.size(), ShellModel::kMaxRegionsPerVertex));
    // Slivers under 2% are dropped: they cost a region's columns for nothing.
    double sum = 0.0;
    for (const RegionWeight& x : mine) sum += x.weight;
    std::erase_if(mine, [&](const RegionWeight& x) { return x.region != own && x.weight < 0.02 * sum; });
    sum = 0.0;
    for (const RegionWeight& x : mine) sum += x.weight;
    // Rounded to float, as the asset stores them (the runtime renormalises in double).
    for (RegionWeight& x : mine) x.weight = static_cast<double>(static_cast<float>(x.weight / sum));
    std::sort(mine.begin(), mine.end(), [](const RegionWeight& a, const RegionWeight& b) { return a.region < b.region; });
    weights.insert(weights.end(), mine.begin(), mine.end());
    offsets.push_back(static_cast<std::uint32_t>(weights.size()));
  }
  std::vector<VertexPair> adjacency;
  for (const EdgeStencil& e : model->topology().edges()) {
    const std::int32_t a = label[static_cast<std::size_t>(e.p1)], b = label[static_cast<std::size_t>(e.p2)];
    if (a != b) adjacency.push_back({std::min(a, b), std::max(a, b)});
  }
  std::sort(adjacency.begin(), adjacency.end());
  adjacency.erase(std::unique(adjacency.begin(), adjacency.end()), adjacency.end());
  ShellRegionsDesc desc;
  desc.region_count = R;
  desc.vertex_offsets = offsets;
  desc.weights = weights;
  desc.adjacency = adjacency;
  return model->set_regions(desc);
}

}  // namespace shellik::baker

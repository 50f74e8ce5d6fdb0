#include "synthetic_binding.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <random>

namespace shellik::testing {
namespace {

Float4 to_float4(const Vec3& p) {
  return {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()), 0.0f};
}

}  // namespace

UpsampleData SyntheticBinding::data() const {
  UpsampleData d;
  d.shell_vertex_count = static_cast<std::uint32_t>(shell_rest.size());
  d.render_vertex_count = static_cast<std::uint32_t>(render_to_shell.size());
  d.coarse_vertex_count = static_cast<std::uint32_t>(coarse_rest.size());
  d.example_count = example_count;
  d.shell_rest = shell_rest;
  d.coarse_rest = coarse_rest;
  d.influences = influences;
  d.detail = detail;
  d.shell_triangles = shell_triangles;
  d.vertex_triangle_offsets = vertex_triangle_offsets;
  d.vertex_triangles = vertex_triangles;
  d.render_to_shell = render_to_shell;
  return d;
}

SyntheticBinding make_synthetic_binding(std::span<const Vec3> rest, std::span<const Triangle> triangles,
                                        const SyntheticBindingOptions& options) {
  SyntheticBinding b;
  const std::size_t n = rest.size();
  b.example_count = options.example_count;
  Vec3 lo = rest[0], hi = rest[0];
  for (const Vec3& p : rest) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  b.diagonal = (hi - lo).norm();

  b.shell_rest.resize(n);
  for (std::size_t v = 0; v < n; ++v) b.shell_rest[v] = to_float4(rest[v]);

  // Coarse vertices: every k-th vertex.
  const std::size_t stride = std::max<std::size_t>(1, n / std::max<std::uint32_t>(1, options.coarse_count));
  std::vector<std::size_t> coarse;
  for (std::size_t v = 0; v < n; v += stride) coarse.push_back(v);
  for (std::size_t c : coarse) b.coarse_rest.push_back(to_float4(rest[c]));

  // Influences: the nearest coarse vertices, inverse-distance weighted.
  const std::size_t k = std::min<std::size_t>(kMaxInfluences, coarse.size());
  const double eps = 1e-3 * b.diagonal;
  b.influences.resize(n);
  std::vector<std::pair<double, std::uint32_t>> nearest(coarse.size());
  for (std::size_t v = 0; v < n; ++v) {
    for (std::size_t j = 0; j < coarse.size(); ++j)
      nearest[j] = {(rest[v] - rest[coarse[j]]).squaredNorm(), static_cast<std::uint32_t>(j)};
    std::partial_sort(nearest.begin(), nearest.begin() + static_cast<std::ptrdiff_t>(k), nearest.end());
    double w[kMaxInfluences] = {};
    double sum = 0;
    for (std::size_t s = 0; s < k; ++s) sum += (w[s] = 1.0 / (std::sqrt(nearest[s].first) + eps));
    Influences& inf = b.influences[v];
    for (std::uint32_t s = 0; s < kMaxInfluences; ++s) {
      inf.index[s] = s < k ? nearest[s].second : 0u;
      inf.weight[s] = s < k ? static_cast<float>(w[s] / sum) : 0.0f;
    }
  }

  std::mt19937 rng(options.seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  b.detail.resize(static_cast<std::size_t>(options.example_count) * n);
  const double amplitude = options.detail_scale * b.diagonal;
  for (Float4& d : b.detail)
    d = {static_cast<float>(amplitude * unit(rng)), static_cast<float>(amplitude * unit(rng)),
         static_cast<float>(amplitude * unit(rng)), 0.0f};

  // Triangles and the CSR vertex→triangle table.
  for (const Triangle& t : triangles)
    for (int c = 0; c < 3; ++c) b.shell_triangles.push_back(static_cast<std::uint32_t>(t[static_cast<std::size_t>(c)]));
  b.vertex_triangle_offsets.assign(n + 1, 0);
  for (std::uint32_t v : b.shell_triangles) ++b.vertex_triangle_offsets[v + 1];
  std::partial_sum(b.vertex_triangle_offsets.begin(), b.vertex_triangle_offsets.end(),
                   b.vertex_triangle_offsets.begin());
  b.vertex_triangles.resize(b.shell_triangles.size());
  std::vector<std::uint32_t> fill(b.vertex_triangle_offsets.begin(), b.vertex_triangle_offsets.end() - 1);
  for (std::size_t i = 0; i < b.shell_triangles.size(); ++i)
    b.vertex_triangles[fill[b.shell_triangles[i]]++] = static_cast<std::uint32_t>(i / 3);

  // Render vertices: every shell vertex, some twice, shuffled.
  b.render_to_shell.resize(n);
  std::iota(b.render_to_shell.begin(), b.render_to_shell.end(), 0u);
  std::uniform_int_distribution<std::uint32_t> pick(0, static_cast<std::uint32_t>(n - 1));
  for (std::uint32_t i = 0; i < options.duplicated_render_vertices; ++i) b.render_to_shell.push_back(pick(rng));
  std::shuffle(b.render_to_shell.begin(), b.render_to_shell.end(), rng);
  return b;
}

std::vector<CoarseFrame> random_frames(const SyntheticBinding& binding, std::uint32_t seed, double max_angle,
                                       double max_shift) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), positive(0.0, 1.0);
  std::vector<CoarseFrame> frames(binding.coarse_rest.size());
  for (std::size_t j = 0; j < frames.size(); ++j) {
    Vec3 axis(unit(rng), unit(rng), unit(rng));
    if (axis.norm() < 1e-3) axis = Vec3::UnitZ();
    axis.normalize();
    const double angle = max_angle * positive(rng);
    const double sign = (j % 2 == 0) ? 1.0 : -1.0;
    const Vec3 u = sign * std::sin(0.5 * angle) * axis;
    const double w = sign * std::cos(0.5 * angle);
    CoarseFrame& f = frames[j];
    f.rotation[0] = static_cast<float>(u.x());
    f.rotation[1] = static_cast<float>(u.y());
    f.rotation[2] = static_cast<float>(u.z());
    f.rotation[3] = static_cast<float>(w);
    const Float4& c = binding.coarse_rest[j];
    const double shift = max_shift * binding.diagonal;
    f.translation[0] = c.x + static_cast<float>(shift * unit(rng));
    f.translation[1] = c.y + static_cast<float>(shift * unit(rng));
    f.translation[2] = c.z + static_cast<float>(shift * unit(rng));
    f.translation[3] = 0.0f;
  }
  return frames;
}

std::vector<float> random_alpha(const SyntheticBinding& binding, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> dist(-0.5, 1.0);
  std::vector<float> alpha(binding.example_count);
  for (std::size_t i = 0; i < alpha.size(); ++i)
    alpha[i] = (i + seed) % 4 == 0 ? 0.0f : static_cast<float>(dist(rng));
  return alpha;
}

std::vector<float> random_coarse_alpha(const SyntheticBinding& binding, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> dist(-0.5, 1.0);
  std::vector<float> alpha(binding.coarse_rest.size() * binding.example_count);
  for (std::size_t e = 0; e < alpha.size(); ++e)
    alpha[e] = (e + seed) % 5 == 0 ? 0.0f : static_cast<float>(dist(rng));
  return alpha;
}

}  // namespace shellik::testing

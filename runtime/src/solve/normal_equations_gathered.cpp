// The gathered assembly of the stretch and bending terms (gather_kernels.h
// says why): a term pass that evaluates every residual and writes its
// gradients once per incidence, then each JᵀJ block and each vertex's α
// border rows as one sum. Used by every kernel set but the reference one,
// with one region; the matrix and gradient equal the scattered assembly's
// to rounding (tests/test_energy.cpp, DirectAssembly).
#include <algorithm>
#include <cmath>

#include "normal_equations.h"
#include "shell_terms.h"

namespace shellik::detail {

void NormalEquations::build_gather() {
  const ShellModel& m = *model_;
  const auto edges = m.topology().edges();
  const auto bend_count = static_cast<std::int32_t>(m.bend_edges().size());
  // Incidences grouped by free vertex: its edges first, then its hinges, each in term order.
  incidence_start_.assign(static_cast<std::size_t>(free_count_) + 1, 0);
  auto count = [&](std::int32_t v) {
    if (const std::int32_t f = free_index_[static_cast<std::size_t>(v)]; f >= 0)
      ++incidence_start_[static_cast<std::size_t>(f) + 1];
  };
  for (const EdgeStencil& s : edges) {
    count(s.p1);
    count(s.p2);
  }
  for (std::int32_t e : m.bend_edges()) {
    const EdgeStencil& s = edges[static_cast<std::size_t>(e)];
    for (std::int32_t v : {s.p0, s.p1, s.p2, s.p3}) count(v);
  }
  for (std::size_t f = 0; f < static_cast<std::size_t>(free_count_); ++f) incidence_start_[f + 1] += incidence_start_[f];
  const auto total = static_cast<std::size_t>(incidence_start_.back());
  incidence_gradient_.assign(4 * total, 0.0);
  incidence_weight_.assign(2 * total, 0.0);
  incidence_delta_.assign(border_ > 0 ? total : 0, nullptr);
  term_alpha_weight_.assign(border_ > 0 ? edges.size() + static_cast<std::size_t>(bend_count) : 0, 0.0);
  term_target_.assign(edges.size() + static_cast<std::size_t>(bend_count), 0.0);
  term_scale_.assign(edges.size() + static_cast<std::size_t>(bend_count), 0.0);
  scale_lambda_ = scale_mu_ = -1.0;
  Vector<std::int32_t> next(incidence_start_.begin(), incidence_start_.end() - 1);
  auto place = [&](std::int32_t v, const double* delta) -> std::int32_t {
    const std::int32_t f = free_index_[static_cast<std::size_t>(v)];
    if (f < 0) return -1;
    const std::int32_t j = next[static_cast<std::size_t>(f)]++;
    if (border_ > 0) incidence_delta_[static_cast<std::size_t>(j)] = delta;
    return j;
  };
  stretch_incidence_.resize(2 * edges.size());
  for (std::int32_t e = 0; e < m.edge_count(); ++e) {
    const EdgeStencil& s = edges[static_cast<std::size_t>(e)];
    const double* delta = m.example_count() > 0 ? m.length_delta(e).data() : nullptr;
    stretch_incidence_[2 * static_cast<std::size_t>(e)] = place(s.p1, delta);
    stretch_incidence_[2 * static_cast<std::size_t>(e) + 1] = place(s.p2, delta);
  }
  bend_incidence_.resize(4 * static_cast<std::size_t>(bend_count));
  for (std::int32_t t = 0; t < bend_count; ++t) {
    const EdgeStencil& s = edges[static_cast<std::size_t>(m.bend_edges()[static_cast<std::size_t>(t)])];
    const double* delta = m.example_count() > 0 ? m.angle_delta(t).data() : nullptr;
    const std::int32_t verts[4] = {s.p0, s.p1, s.p2, s.p3};
    for (int a = 0; a < 4; ++a) bend_incidence_[4 * static_cast<std::size_t>(t) + a] = place(verts[a], delta);
  }

  // Each block's pairs, in term order: the pair (a, b) of a term's stencil
  // lands in block slots[pair] as G_a G_bᵀ with a the lower unknown (the
  // scatter's rule), so (lower's incidence, higher's incidence).
  const std::size_t slot_count = pattern_.row.size();
  block_pair_start_.assign(slot_count + 1, 0);
  auto for_each_pair = [&](auto&& visit) {
    auto term = [&](const std::int32_t* incidences, const std::int32_t* verts, int n, const std::int32_t* slots) {
      int pair = 0;
      for (int a = 0; a < n; ++a)
        for (int b = a; b < n; ++b, ++pair) {
          const std::int32_t slot = slots[pair];
          if (slot < 0) continue;
          const std::int32_t fa = free_index_[static_cast<std::size_t>(verts[a])];
          const std::int32_t fb = free_index_[static_cast<std::size_t>(verts[b])];
          if (fa <= fb) visit(slot, incidences[a], incidences[b]);
          else visit(slot, incidences[b], incidences[a]);
        }
    };
    for (std::int32_t e = 0; e < m.edge_count(); ++e) {
      const EdgeStencil& s = edges[static_cast<std::size_t>(e)];
      const std::int32_t verts[2] = {s.p1, s.p2};
      term(&stretch_incidence_[2 * static_cast<std::size_t>(e)], verts, 2, &stretch_slot_[3 * static_cast<std::size_t>(e)]);
    }
    for (std::int32_t t = 0; t < bend_count; ++t) {
      const EdgeStencil& s = edges[static_cast<std::size_t>(m.bend_edges()[static_cast<std::size_t>(t)])];
      const std::int32_t verts[4] = {s.p0, s.p1, s.p2, s.p3};
      term(&bend_incidence_[4 * static_cast<std::size_t>(t)], verts, 4, &bend_slot_[10 * static_cast<std::size_t>(t)]);
    }
  };
  for_each_pair([&](std::int32_t slot, std::int32_t, std::int32_t) { ++block_pair_start_[static_cast<std::size_t>(slot) + 1]; });
  for (std::size_t s = 0; s < slot_count; ++s) block_pair_start_[s + 1] += block_pair_start_[s];
  block_pairs_.assign(2 * static_cast<std::size_t>(block_pair_start_.back()), 0);
  Vector<std::int32_t> fill(block_pair_start_.begin(), block_pair_start_.end() - 1);
  for_each_pair([&](std::int32_t slot, std::int32_t a, std::int32_t b) {
    const auto p = static_cast<std::size_t>(fill[static_cast<std::size_t>(slot)]++);
    block_pairs_[2 * p] = a;
    block_pairs_[2 * p + 1] = b;
  });
}

void NormalEquations::prepare_terms(std::span<const double> alpha, const EnergyParams& params) const {
  const ShellModel& m = *model_;
  const auto edge_count = static_cast<Eigen::Index>(m.edge_count());
  const auto bend_count = static_cast<Eigen::Index>(m.bend_edges().size());
  if (params.lambda != scale_lambda_ || params.mu != scale_mu_) {
    for (Eigen::Index e = 0; e < edge_count; ++e)
      term_scale_[static_cast<std::size_t>(e)] = std::sqrt(params.lambda * m.stretch_weight()[static_cast<std::size_t>(e)]);
    for (Eigen::Index t = 0; t < bend_count; ++t)
      term_scale_[static_cast<std::size_t>(edge_count + t)] = std::sqrt(params.mu * m.bend_weight()[static_cast<std::size_t>(t)]);
    scale_lambda_ = params.lambda;
    scale_mu_ = params.mu;
  }
  using RowTable = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const auto k = static_cast<Eigen::Index>(alpha.size());
  Eigen::Map<Eigen::VectorXd> lengths(term_target_.data(), edge_count), angles(term_target_.data() + edge_count, bend_count);
  lengths = Eigen::Map<const Eigen::VectorXd>(m.rest_length().data(), edge_count);
  angles = Eigen::Map<const Eigen::VectorXd>(m.rest_angle().data(), bend_count);
  if (k == 0) return;
  const Eigen::Map<const Eigen::VectorXd> a(alpha.data(), k);
  if (edge_count > 0) lengths.noalias() += Eigen::Map<const RowTable>(m.length_delta(0).data(), edge_count, k) * a;
  if (bend_count > 0) angles.noalias() += Eigen::Map<const RowTable>(m.angle_delta(0).data(), bend_count, k) * a;
}

void NormalEquations::assemble_terms_gathered(std::span<const Vec3> x, std::span<const double> alpha,
                                              const EnergyParams& params, EnergyBreakdown* energy) {
  const ShellModel& m = *model_;
  const auto edges = m.topology().edges();
  const bool border = border_ > 0;
  prepare_terms(alpha, params);
  Vec3 g[4];
  // One term's incidences: its gradients, residual and α scale kept for the gathers.
  auto keep = [&](const std::int32_t* incidences, int n, double r, double scale) {
    for (int a = 0; a < n; ++a) {
      const std::int32_t j = incidences[a];
      if (j < 0) continue;
      double* gj = &incidence_gradient_[4 * static_cast<std::size_t>(j)];
      for (int c = 0; c < 3; ++c) gj[c] = g[a][c];
      incidence_weight_[2 * static_cast<std::size_t>(j)] = r;
      incidence_weight_[2 * static_cast<std::size_t>(j) + 1] = -scale;
    }
  };

  // The residuals of shell_terms.h, with their targets and scales from
  // prepare_terms. The sums in locals: through `energy` every term would
  // wait on the last one's store.
  double stretch = 0.0, bend = 0.0;
  for (std::int32_t e = 0; e < m.edge_count(); ++e) {
    const EdgeStencil& s = edges[static_cast<std::size_t>(e)];
    const double scale = term_scale_[static_cast<std::size_t>(e)];
    const Vec3 d = x[static_cast<std::size_t>(s.p2)] - x[static_cast<std::size_t>(s.p1)];
    const double l = d.norm();
    const double r = scale * (l - term_target_[static_cast<std::size_t>(e)]);
    g[1] = l > 0.0 ? Vec3((scale / l) * d) : Vec3::Zero();
    g[0] = -g[1];
    stretch += r * r;
    keep(&stretch_incidence_[2 * static_cast<std::size_t>(e)], 2, r, scale);
    if (border) term_alpha_weight_[static_cast<std::size_t>(e)] = -scale * r;
  }
  const auto bend_count = static_cast<std::int32_t>(m.bend_edges().size());
  const std::size_t bend_base = edges.size();
  double theta[4], dtheta[48];
  for (std::int32_t t0 = 0; t0 < bend_count; t0 += 4) {
    const int lanes = hinge_batch(x, t0, theta, dtheta);
    for (int lane = 0; lane < lanes; ++lane) {
      const auto t = static_cast<std::size_t>(t0 + lane);
      const double scale = term_scale_[bend_base + t];
      const double r = scale * wrap_angle(theta[lane] - term_target_[bend_base + t]);
      const double* dt = dtheta + 12 * lane;
      for (int a = 0; a < 4; ++a) g[a] = scale * Vec3(dt[3 * a], dt[3 * a + 1], dt[3 * a + 2]);
      bend += r * r;
      keep(&bend_incidence_[4 * t], 4, r, scale);
      if (border) term_alpha_weight_[bend_base + t] = -scale * r;
    }
  }
  energy->stretch += stretch;
  energy->bend += bend;

  kernels_->gather_blocks(reinterpret_cast<double*>(blocks_.data()), static_cast<std::int32_t>(blocks_.size()),
                          block_pair_start_.data(), block_pairs_.data(), incidence_gradient_.data());
  // Per free vertex its Jₓᵀr and its α border rows.
  const std::int32_t k = border_;
  for (std::int32_t f = 0; f < free_count_; ++f) {
    const std::int32_t begin = incidence_start_[static_cast<std::size_t>(f)];
    kernels_->gather_vertex(gradient_.data() + 3 * f, k > 0 ? border_cols_.data() + static_cast<std::ptrdiff_t>(3 * f) * k : nullptr, k,
                            incidence_gradient_.data() + 4 * static_cast<std::ptrdiff_t>(begin),
                            incidence_weight_.data() + 2 * static_cast<std::ptrdiff_t>(begin),
                            border ? incidence_delta_.data() + begin : nullptr,
                            incidence_start_[static_cast<std::size_t>(f) + 1] - begin);
  }
  if (!border) return;
  // Jαᵀr = Σ_t r_t c_t = Σ_t (−√w_t r_t) Δ_t: the delta tables (term-major)
  // transposed, times the weights.
  using RowTable = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  auto alpha_gradient = gradient_.tail(border_);
  const Eigen::Index edge_count = m.edge_count();
  if (edge_count > 0)
    alpha_gradient.noalias() += Eigen::Map<const RowTable>(m.length_delta(0).data(), edge_count, border_).transpose() *
                                Eigen::Map<const Eigen::VectorXd>(term_alpha_weight_.data(), edge_count);
  if (bend_count > 0)
    alpha_gradient.noalias() += Eigen::Map<const RowTable>(m.angle_delta(0).data(), bend_count, border_).transpose() *
                                Eigen::Map<const Eigen::VectorXd>(term_alpha_weight_.data() + edge_count, bend_count);
}

void NormalEquations::evaluate_terms_gathered(std::span<const Vec3> x, std::span<const double> alpha,
                                              const EnergyParams& params, EnergyBreakdown* energy) const {
  const ShellModel& m = *model_;
  const auto edges = m.topology().edges();
  prepare_terms(alpha, params);
  double stretch = 0.0, bend = 0.0;  // in locals, as in the assembly
  for (std::size_t e = 0; e < edges.size(); ++e) {
    const EdgeStencil& s = edges[e];
    const double l = (x[static_cast<std::size_t>(s.p2)] - x[static_cast<std::size_t>(s.p1)]).norm();
    const double r = term_scale_[e] * (l - term_target_[e]);
    stretch += r * r;
  }
  const auto bend_count = static_cast<std::int32_t>(m.bend_edges().size());
  double theta[4];
  for (std::int32_t t0 = 0; t0 < bend_count; t0 += 4) {
    const int lanes = hinge_batch(x, t0, theta, nullptr);
    for (int lane = 0; lane < lanes; ++lane) {
      const std::size_t t = edges.size() + static_cast<std::size_t>(t0 + lane);
      const double r = term_scale_[t] * wrap_angle(theta[lane] - term_target_[t]);
      bend += r * r;
    }
  }
  energy->stretch += stretch;
  energy->bend += bend;
  if (params.anchor > 0.0 && m.example_count() > 0) {
    // x − B(α) for every vertex at once: the rest positions and the
    // examples' offsets (vertex-major, 3 x k per vertex) times α.
    const auto k = static_cast<Eigen::Index>(alpha.size());
    const Eigen::Map<const Eigen::VectorXd> a(alpha.data(), k);
    const auto rest = m.rest_positions();
    double sum = 0.0;
    for (std::int32_t v = 0; v < m.vertex_count(); ++v) {
      const Eigen::Map<const Eigen::Matrix<double, 3, Eigen::Dynamic>> offsets(m.example_offsets(v).data()->data(), 3, k);
      const Vec3 d = x[static_cast<std::size_t>(v)] - rest[static_cast<std::size_t>(v)] - offsets * a;
      sum += anchor_weight_[static_cast<std::size_t>(v)] * d.squaredNorm();
    }
    energy->anchor += params.anchor * sum;
  }
}

void NormalEquations::assemble_anchor_gathered(std::span<const Vec3> x, std::span<const double> alpha,
                                               const EnergyParams& params, EnergyBreakdown* energy) {
  const ShellModel& m = *model_;
  if (!(params.anchor > 0.0 && m.example_count() > 0)) return;
  // Residual √(η a_v) (x_v − B_v(α)): ∂/∂x_v = √(η a_v) I, ∂/∂α = −√(η a_v) D_v,
  // D_v the vertex's 3 x k offsets. Handles are data, but still inform α.
  const auto k = static_cast<Eigen::Index>(alpha.size());
  const Eigen::Map<const Eigen::VectorXd> a(alpha.data(), k);
  const auto rest = m.rest_positions();
  const Eigen::Index nx = 3 * free_count_;
  using BorderRows = Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor>;
  double anchor = 0.0;
  for (std::int32_t v = 0; v < m.vertex_count(); ++v) {
    const double w = params.anchor * anchor_weight_[static_cast<std::size_t>(v)];
    const Eigen::Map<const Eigen::Matrix<double, 3, Eigen::Dynamic>> offsets(m.example_offsets(v).data()->data(), 3, k);
    const Vec3 d = x[static_cast<std::size_t>(v)] - rest[static_cast<std::size_t>(v)] - offsets * a;
    anchor += w * d.squaredNorm();
    const std::int32_t f = free_index_[static_cast<std::size_t>(v)];
    if (f >= 0) {
      blocks_[static_cast<std::size_t>(diag_slot_[static_cast<std::size_t>(f)])].diagonal().array() += w;
      gradient_.segment<3>(3 * f) += w * d;
    }
    if (border_ == 0) continue;
    gradient_.segment(nx, k).noalias() -= (w * offsets.transpose()) * d;
    if (f >= 0) Eigen::Map<BorderRows>(border_cols_.data() + static_cast<std::ptrdiff_t>(3 * f) * k, 3, k) -= w * offsets;
  }
  energy->anchor += anchor;
}

}  // namespace shellik::detail

// The normal equations with the examples mixed per region (issue 31,
// shell_model.h): every stretch and bending term takes its targets from
// α(e) = Σ_r w_r(e) A_r, so ∂r/∂A_{r,i} = w_r(e) ∂r/∂α_i, and the placement
// anchor's blend B_v uses the vertex's own α_v. The α border has R · k
// columns; a term writes only the k columns of each of its (few) regions,
// so assembly grows with the regions per term, not with R. With one region
// the plain assembly (normal_equations.cpp) runs instead, bit for bit the
// global solve.
#include <algorithm>

#include "normal_equations.h"
#include "shell_terms.h"

namespace shellik::detail {

void NormalEquations::build_regional_grams() {
  const ShellModel& m = *model_;
  const std::int32_t k = k_, R = m.region_count(), n = m.vertex_count();
  region_smooth_.setZero(border_, border_);
  region_prior_.setZero(border_, border_);
  region_quadratic_.setZero(border_, border_);
  region_work_.assign(static_cast<std::size_t>(border_), 0.0);
  if (border_ == 0) return;
  // A constant Gram block Σ w (w_r w_s) d dᵀ into (r, s) over a term's regions.
  auto add_gram = [&](DenseMatrix* gram, std::span<const RegionWeight> regions, double w, const double* delta) {
    for (const RegionWeight& a : regions)
      for (const RegionWeight& b : regions)
        for (std::int32_t i = 0; i < k; ++i)
          for (std::int32_t j = 0; j < k; ++j)
            (*gram)(a.region * k + i, b.region * k + j) += w * a.weight * b.weight * delta[i] * delta[j];
  };
  for (std::int32_t e = 0; e < m.edge_count(); ++e)
    add_gram(&alpha_gram_stretch_, m.edge_regions(e), m.stretch_weight()[static_cast<std::size_t>(e)],
             m.length_delta(e).data());
  for (std::int32_t t = 0; t < static_cast<std::int32_t>(m.bend_edges().size()); ++t)
    add_gram(&alpha_gram_bend_, m.edge_regions(m.bend_edges()[static_cast<std::size_t>(t)]),
             m.bend_weight()[static_cast<std::size_t>(t)], m.angle_delta(t).data());
  // (Plain loops: Eigen's temporaries would allocate outside the allocator hook.)
  for (std::int32_t v = 0; v < n; ++v)
    for (std::int32_t i = 0; i < k; ++i)
      for (std::int32_t j = 0; j < k; ++j) {
        const double g = anchor_weight_[static_cast<std::size_t>(v)] * example_offset(v, i).dot(example_offset(v, j));
        for (const RegionWeight& a : m.vertex_regions(v))
          for (const RegionWeight& b : m.vertex_regions(v))
            alpha_gram_anchor_(a.region * k + i, b.region * k + j) += a.weight * b.weight * g;
      }
  // Smoothness (n/R) Σ_{r~s} |A_r − A_s|²: a graph Laplacian of the regions, per example.
  const double smooth_scale = static_cast<double>(n) / R;
  for (const VertexPair& p : m.region_adjacency())
    for (std::int32_t i = 0; i < k; ++i) {
      const std::int32_t a = p[0] * k + i, b = p[1] * k + i;
      region_smooth_(a, a) += smooth_scale;
      region_smooth_(b, b) += smooth_scale;
      region_smooth_(a, b) -= smooth_scale;
      region_smooth_(b, a) -= smooth_scale;
    }
  // Prior n Σ_r m_r |A_r − Ā|² = n Aᵀ ((diag(m) − m mᵀ) ⊗ I) A.
  const auto area = m.region_area();
  for (std::int32_t r = 0; r < R; ++r)
    for (std::int32_t s = 0; s < R; ++s) {
      const double h = n * ((r == s ? area[static_cast<std::size_t>(r)] : 0.0) -
                            area[static_cast<std::size_t>(r)] * area[static_cast<std::size_t>(s)]);
      for (std::int32_t i = 0; i < k; ++i) region_prior_(r * k + i, s * k + i) = h;
    }
}

void NormalEquations::scatter_regions(std::span<const RegionWeight> regions, const std::int32_t* verts, int count,
                                      const Vec3* g, double r, const double* coeff) {
  const std::int32_t k = k_;
  for (int a = 0; a < count; ++a) {
    const std::int32_t f = free_index_[static_cast<std::size_t>(verts[a])];
    if (f < 0) continue;
    for (const RegionWeight& w : regions)
      for (int c = 0; c < 3; ++c) {
        double* row = border_cols_.data() + static_cast<std::ptrdiff_t>(3 * f + c) * border_ + w.region * k;
        const double gc = g[a][c] * w.weight;
        for (std::int32_t i = 0; i < k; ++i) row[i] += gc * coeff[i];
      }
  }
  double* grad = gradient_.data() + 3 * free_count_;
  for (const RegionWeight& w : regions) {
    const double rw = r * w.weight;
    for (std::int32_t i = 0; i < k; ++i) grad[w.region * k + i] += rw * coeff[i];
  }
}

EnergyBreakdown NormalEquations::assemble_regional(std::span<const Vec3> x, std::span<const double> alpha,
                                                   const EnergyParams& params) {
  const ShellModel& m = *model_;
  const std::int32_t k = k_;
  for (Block3& b : blocks_) b.setZero();
  gradient_.setZero();
  if (border_ > 0) border_cols_.setZero();
  EnergyBreakdown energy;
  const auto edges = m.topology().edges();
  Vec3 g[4];
  double* coeff = border_ > 0 ? coeff_.data() : nullptr;
  const std::span<const double> term_alpha(term_alpha_.data(), static_cast<std::size_t>(k));
  // The x blocks and x gradient through the kernels (a border of 0), the
  // regions' columns by scatter_regions.
  const TermScatter scatter{reinterpret_cast<double*>(blocks_.data()), border_cols_.data(), gradient_.data(), 0,
                            3 * free_count_};
  const auto scatter_term = kernels_->scatter_term;
  auto accumulate = [&](std::int32_t edge, const std::int32_t* verts, int count, const std::int32_t* slots, double r) {
    std::int32_t f[4];
    for (int a = 0; a < count; ++a) f[a] = free_index_[static_cast<std::size_t>(verts[a])];
    scatter_term(scatter, g[0].data(), f, slots, count, r, coeff);
    if (coeff != nullptr) scatter_regions(m.edge_regions(edge), verts, count, g, r, coeff);
  };
  for (std::int32_t e = 0; e < m.edge_count(); ++e) {
    m.edge_alpha(e, alpha, term_alpha_.data());
    const double r = stretch_residual(m, e, x, term_alpha, params.lambda, g, coeff);
    energy.stretch += r * r;
    const EdgeStencil& s = edges[static_cast<std::size_t>(e)];
    const std::int32_t verts[2] = {s.p1, s.p2};
    accumulate(e, verts, 2, &stretch_slot_[static_cast<std::size_t>(e) * 3], r);
  }
  const auto bend_count = static_cast<std::int32_t>(m.bend_edges().size());
  double theta[4], dtheta[48];
  for (std::int32_t t0 = 0; t0 < bend_count; t0 += 4) {
    const int lanes = hinge_batch(x, t0, theta, dtheta);
    for (int lane = 0; lane < lanes; ++lane) {
      const std::int32_t t = t0 + lane;
      const std::int32_t e = m.bend_edges()[static_cast<std::size_t>(t)];
      m.edge_alpha(e, alpha, term_alpha_.data());
      const double r = bend_residual_at(m, t, term_alpha, params.mu, theta[lane], dtheta + 12 * lane, g, coeff);
      energy.bend += r * r;
      const EdgeStencil& s = edges[static_cast<std::size_t>(e)];
      const std::int32_t verts[4] = {s.p0, s.p1, s.p2, s.p3};
      accumulate(e, verts, 4, &bend_slot_[static_cast<std::size_t>(t) * 10], r);
    }
  }
  assemble_soft(x, params, &energy);
  const Eigen::Index nx = 3 * free_count_;
  if (params.anchor > 0.0 && k > 0) {
    for (std::int32_t v = 0; v < m.vertex_count(); ++v) {
      const double w = params.anchor * anchor_weight_[static_cast<std::size_t>(v)];
      m.vertex_alpha(v, alpha, term_alpha_.data());
      const Vec3 d = anchor_offset(v, x, term_alpha);
      energy.anchor += w * d.squaredNorm();
      const std::int32_t f = free_index_[static_cast<std::size_t>(v)];
      if (f >= 0) {
        blocks_[static_cast<std::size_t>(diag_slot_[static_cast<std::size_t>(f)])].diagonal().array() += w;
        gradient_.segment<3>(3 * f) += w * d;
      }
      if (border_ == 0) continue;
      for (std::int32_t i = 0; i < k; ++i) {
        const Vec3 offset = example_offset(v, i);
        const double along = offset.dot(d);
        for (const RegionWeight& rw : m.vertex_regions(v)) {
          const std::int32_t col = rw.region * k + i;
          gradient_[nx + col] -= w * rw.weight * along;
          if (f >= 0) border_cols_.block<3, 1>(3 * f, col) -= (w * rw.weight) * offset;
        }
      }
    }
  }
  assemble_inertia_and_regularizer(x, alpha, params, &energy);
  if (border_ > 0) {
    // The region terms: energy Aᵀ Q A, gradient Q A (Q = JᵀJ of their residuals).
    const auto a = Eigen::Map<const Eigen::VectorXd>(alpha.data(), border_);
    auto qa = Eigen::Map<Eigen::VectorXd>(region_work_.data(), border_);
    qa.noalias() = region_quadratic_ * a;
    gradient_.tail(border_) += qa;
    energy.regions = a.dot(qa);
  }
  return energy;
}

EnergyBreakdown NormalEquations::evaluate_regional(std::span<const Vec3> x, std::span<const double> alpha,
                                                   const EnergyParams& params) const {
  const ShellModel& m = *model_;
  const std::int32_t k = k_;
  const std::span<const double> term_alpha(term_alpha_.data(), static_cast<std::size_t>(k));
  EnergyBreakdown energy;
  for (std::int32_t e = 0; e < m.edge_count(); ++e) {
    m.edge_alpha(e, alpha, term_alpha_.data());
    const double r = stretch_residual(m, e, x, term_alpha, params.lambda, nullptr, nullptr);
    energy.stretch += r * r;
  }
  const auto bend_count = static_cast<std::int32_t>(m.bend_edges().size());
  double theta[4];
  for (std::int32_t t0 = 0; t0 < bend_count; t0 += 4) {
    const int lanes = hinge_batch(x, t0, theta, nullptr);
    for (int lane = 0; lane < lanes; ++lane) {
      m.edge_alpha(m.bend_edges()[static_cast<std::size_t>(t0 + lane)], alpha, term_alpha_.data());
      const double r = bend_residual_at(m, t0 + lane, term_alpha, params.mu, theta[lane], nullptr, nullptr, nullptr);
      energy.bend += r * r;
    }
  }
  if (params.anchor > 0.0 && k > 0)
    for (std::int32_t v = 0; v < m.vertex_count(); ++v) {
      m.vertex_alpha(v, alpha, term_alpha_.data());
      energy.anchor += params.anchor * anchor_weight_[static_cast<std::size_t>(v)] * anchor_offset(v, x, term_alpha).squaredNorm();
    }
  evaluate_point_terms(x, alpha, params, &energy);
  if (border_ > 0) {
    const auto a = Eigen::Map<const Eigen::VectorXd>(alpha.data(), border_);
    auto qa = Eigen::Map<Eigen::VectorXd>(region_work_.data(), border_);
    qa.noalias() = region_quadratic_ * a;
    energy.regions = a.dot(qa);
  }
  return energy;
}

}  // namespace shellik::detail

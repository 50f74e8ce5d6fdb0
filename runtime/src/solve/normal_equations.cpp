#include "normal_equations.h"

#include <algorithm>
#include <cmath>

#include "shell_terms.h"
#include "shellik/allocator.h"

namespace shellik::detail {
namespace {

// Finds block (i, j), i <= j, in the pattern.
std::int32_t find_slot(const BlockPattern& p, std::int32_t i, std::int32_t j) {
  const auto begin = p.row.begin() + p.col_start[static_cast<std::size_t>(j)];
  const auto end = p.row.begin() + p.col_start[static_cast<std::size_t>(j) + 1];
  const auto it = std::lower_bound(begin, end, i);
  return static_cast<std::int32_t>(it - p.row.begin());
}

}  // namespace

void NormalEquations::build(const ShellModel& model, std::span<const std::uint8_t> fixed,
                            std::span<const std::int32_t> soft_handles, bool solve_alpha,
                            const BlockKernels* kernels) {
  model_ = &model;
  kernels_ = kernels != nullptr ? kernels : find_block_kernels(KernelIsa::kBest);
  const std::int32_t n = model.vertex_count();
  regional_ = model.region_count() > 1;
  k_ = model.example_count();
  border_ = solve_alpha ? model.weight_count() : 0;
  term_alpha_.assign(static_cast<std::size_t>(k_), 0.0);
  free_index_.assign(static_cast<std::size_t>(n), -1);
  free_vertex_.clear();
  for (std::int32_t v = 0; v < n; ++v)
    if (!fixed[static_cast<std::size_t>(v)]) {
      free_index_[static_cast<std::size_t>(v)] = static_cast<std::int32_t>(free_vertex_.size());
      free_vertex_.push_back(v);
    }
  free_count_ = static_cast<std::int32_t>(free_vertex_.size());
  soft_.assign(soft_handles.begin(), soft_handles.end());

  // Pattern: every pair of free vertices that share a stencil.
  const auto edges = model.topology().edges();
  Vector<Vector<std::int32_t>> rows(static_cast<std::size_t>(free_count_));
  for (std::int32_t f = 0; f < free_count_; ++f) rows[static_cast<std::size_t>(f)].push_back(f);
  auto add_stencil = [&](const std::int32_t* verts, int count) {
    for (int a = 0; a < count; ++a)
      for (int b = 0; b < count; ++b) {
        const std::int32_t fa = free_index_[static_cast<std::size_t>(verts[a])];
        const std::int32_t fb = free_index_[static_cast<std::size_t>(verts[b])];
        if (fa >= 0 && fb >= 0 && fa < fb) rows[static_cast<std::size_t>(fb)].push_back(fa);
      }
  };
  for (const EdgeStencil& s : edges) {
    const std::int32_t verts[2] = {s.p1, s.p2};
    add_stencil(verts, 2);
  }
  for (std::int32_t e : model.bend_edges()) {
    const EdgeStencil& s = edges[static_cast<std::size_t>(e)];
    const std::int32_t verts[4] = {s.p0, s.p1, s.p2, s.p3};
    add_stencil(verts, 4);
  }
  pattern_.block_count = free_count_;
  pattern_.col_start.assign(static_cast<std::size_t>(free_count_) + 1, 0);
  pattern_.row.clear();
  for (std::int32_t j = 0; j < free_count_; ++j) {
    auto& r = rows[static_cast<std::size_t>(j)];
    std::sort(r.begin(), r.end());
    r.erase(std::unique(r.begin(), r.end()), r.end());
    pattern_.row.insert(pattern_.row.end(), r.begin(), r.end());
    pattern_.col_start[static_cast<std::size_t>(j) + 1] = static_cast<std::int32_t>(pattern_.row.size());
  }
  diag_slot_.resize(static_cast<std::size_t>(free_count_));
  for (std::int32_t f = 0; f < free_count_; ++f) diag_slot_[static_cast<std::size_t>(f)] = find_slot(pattern_, f, f);

  // Scatter slots of every stencil pair (a <= b in stencil order).
  auto slots_of = [&](const std::int32_t* verts, int count, Vector<std::int32_t>* out) {
    for (int a = 0; a < count; ++a)
      for (int b = a; b < count; ++b) {
        const std::int32_t fa = free_index_[static_cast<std::size_t>(verts[a])];
        const std::int32_t fb = free_index_[static_cast<std::size_t>(verts[b])];
        out->push_back(fa < 0 || fb < 0 ? -1 : find_slot(pattern_, std::min(fa, fb), std::max(fa, fb)));
      }
  };
  stretch_slot_.clear();
  for (const EdgeStencil& s : edges) {
    const std::int32_t verts[2] = {s.p1, s.p2};
    slots_of(verts, 2, &stretch_slot_);
  }
  bend_slot_.clear();
  for (std::int32_t e : model.bend_edges()) {
    const EdgeStencil& s = edges[static_cast<std::size_t>(e)];
    const std::int32_t verts[4] = {s.p0, s.p1, s.p2, s.p3};
    slots_of(verts, 4, &bend_slot_);
  }

  gather_ = !regional_ && kernels_->gather_blocks != nullptr;
  if (gather_) build_gather();  // normal_equations_gathered.cpp

  blocks_.assign(pattern_.row.size(), Block3::Zero());
  border_cols_.setZero(3 * free_count_, border_);
  border_diag_.setZero(border_, border_);
  gradient_.setZero(3 * free_count_ + border_);
  coeff_.assign(static_cast<std::size_t>(model.example_count()), 0.0);

  // JαᵀJα is constant: Σ_e w ΔΔᵀ per term kind, scaled by λ, μ at solve time.
  const auto k = model.example_count();
  alpha_gram_stretch_.setZero(border_, border_);
  alpha_gram_bend_.setZero(border_, border_);
  if (border_ > 0 && !regional_) {
    for (std::int32_t e = 0; e < model.edge_count(); ++e) {
      const auto d = Eigen::Map<const Eigen::VectorXd>(model.length_delta(e).data(), k);
      alpha_gram_stretch_.noalias() += model.stretch_weight()[static_cast<std::size_t>(e)] * d * d.transpose();
    }
    for (std::int32_t t = 0; t < static_cast<std::int32_t>(model.bend_edges().size()); ++t) {
      const auto d = Eigen::Map<const Eigen::VectorXd>(model.angle_delta(t).data(), k);
      alpha_gram_bend_.noalias() += model.bend_weight()[static_cast<std::size_t>(t)] * d * d.transpose();
    }
  }

  const auto rest = model.rest_positions();
  anchor_weight_.assign(static_cast<std::size_t>(n), 0.0);
  double total_area = 0.0;
  for (const Triangle& t : model.topology().triangles()) {
    const double a = 0.5 * (rest[static_cast<std::size_t>(t[1])] - rest[static_cast<std::size_t>(t[0])])
                               .cross(rest[static_cast<std::size_t>(t[2])] - rest[static_cast<std::size_t>(t[0])])
                               .norm();
    total_area += a;
    for (int c = 0; c < 3; ++c) anchor_weight_[static_cast<std::size_t>(t[c])] += a / 3.0;
  }
  const double diag = model.bbox_diagonal();
  const double scale = total_area > 0.0 && diag > 0.0 ? n / (total_area * diag * diag) : 0.0;
  for (double& w : anchor_weight_) w *= scale;
  inertia_weight_ = anchor_weight_;
  alpha_gram_anchor_.setZero(border_, border_);
  for (std::int32_t v = 0; v < n && border_ > 0 && !regional_; ++v)
    for (std::int32_t i = 0; i < k; ++i)
      for (std::int32_t j = i; j < k; ++j) {
        const double g = anchor_weight_[static_cast<std::size_t>(v)] * example_offset(v, i).dot(example_offset(v, j));
        alpha_gram_anchor_(i, j) += g;
        if (j != i) alpha_gram_anchor_(j, i) += g;
      }
  if (regional_) build_regional_grams();
}

Vec3 NormalEquations::example_offset(std::int32_t v, std::int32_t i) const {
  return model_->example_offsets(v)[static_cast<std::size_t>(i)];
}

Vec3 NormalEquations::anchor_offset(std::int32_t v, std::span<const Vec3> x, std::span<const double> alpha) const {
  Vec3 d = x[static_cast<std::size_t>(v)] - model_->rest_positions()[static_cast<std::size_t>(v)];
  const std::span<const Vec3> offsets = model_->example_offsets(v);
  for (std::size_t i = 0; i < alpha.size(); ++i) d -= alpha[i] * offsets[i];
  return d;
}

void NormalEquations::set_stiffness(const EnergyParams& params) {
  if (border_ == 0) return;
  border_diag_ = params.lambda * alpha_gram_stretch_ + params.mu * alpha_gram_bend_ + params.anchor * alpha_gram_anchor_;
  border_diag_.diagonal().array() += params.rho;
  if (regional_) {
    region_quadratic_ = params.region_smoothness * region_smooth_ + params.region_prior * region_prior_;
    border_diag_ += region_quadratic_;
  }
}

void NormalEquations::set_inertia(std::span<const float> inertia) {
  inertia_weight_ = anchor_weight_;
  for (std::size_t v = 0; v < inertia.size() && v < inertia_weight_.size(); ++v) inertia_weight_[v] *= inertia[v];
}

EnergyBreakdown NormalEquations::assemble(std::span<const Vec3> x, std::span<const double> alpha,
                                          const EnergyParams& params) {
  if (regional_) return assemble_regional(x, alpha, params);
  EnergyBreakdown energy;
  gradient_.setZero();
  if (gather_) {
    assemble_terms_gathered(x, alpha, params, &energy);  // normal_equations_gathered.cpp
  } else {
    for (Block3& b : blocks_) b.setZero();
    if (border_ > 0) border_cols_.setZero();
    assemble_terms_scattered(x, alpha, params, &energy);
  }
  assemble_soft(x, params, &energy);
  if (gather_) assemble_anchor_gathered(x, alpha, params, &energy);
  else assemble_anchor(x, alpha, params, &energy);
  assemble_inertia_and_regularizer(x, alpha, params, &energy);
  return energy;
}

// The reference assembly: each term's contributions scattered as it is
// evaluated (the kernel set's scatter_term).
void NormalEquations::assemble_terms_scattered(std::span<const Vec3> x, std::span<const double> alpha,
                                               const EnergyParams& params, EnergyBreakdown* energy_out) {
  const ShellModel& m = *model_;
  EnergyBreakdown& energy = *energy_out;
  const auto edges = m.topology().edges();
  Vec3 g[4];
  double* coeff = border_ > 0 ? coeff_.data() : nullptr;

  static_assert(sizeof(Block3) == 9 * sizeof(double) && sizeof(Vec3) == 3 * sizeof(double),
                "the scatter kernels address blocks and gradients as packed doubles");
  const TermScatter scatter{reinterpret_cast<double*>(blocks_.data()), border_cols_.data(), gradient_.data(), border_,
                            3 * free_count_};
  const auto scatter_term = kernels_->scatter_term;
  auto accumulate = [&](const std::int32_t* verts, int count, const std::int32_t* slots, double r) {
    std::int32_t f[4];
    for (int a = 0; a < count; ++a) f[a] = free_index_[static_cast<std::size_t>(verts[a])];
    scatter_term(scatter, g[0].data(), f, slots, count, r, coeff);
  };

  for (std::int32_t e = 0; e < m.edge_count(); ++e) {
    const double r = stretch_residual(m, e, x, alpha, params.lambda, g, coeff);
    energy.stretch += r * r;
    const EdgeStencil& s = edges[static_cast<std::size_t>(e)];
    const std::int32_t verts[2] = {s.p1, s.p2};
    accumulate(verts, 2, &stretch_slot_[static_cast<std::size_t>(e) * 3], r);
  }
  // Bending terms four at a time: their hinge angles and gradients come from
  // one kernel call (AVX2 lanes where the CPU has them).
  const auto bend_count = static_cast<std::int32_t>(m.bend_edges().size());
  double theta[4], dtheta[48];
  for (std::int32_t t0 = 0; t0 < bend_count; t0 += 4) {
    const int lanes = hinge_batch(x, t0, theta, dtheta);
    for (int lane = 0; lane < lanes; ++lane) {
      const std::int32_t t = t0 + lane;
      const double r = bend_residual_at(m, t, alpha, params.mu, theta[lane], dtheta + 12 * lane, g, coeff);
      energy.bend += r * r;
      const EdgeStencil& s = edges[static_cast<std::size_t>(m.bend_edges()[static_cast<std::size_t>(t)])];
      const std::int32_t verts[4] = {s.p0, s.p1, s.p2, s.p3};
      accumulate(verts, 4, &bend_slot_[static_cast<std::size_t>(t) * 10], r);
    }
  }
}

void NormalEquations::assemble_anchor(std::span<const Vec3> x, std::span<const double> alpha,
                                      const EnergyParams& params, EnergyBreakdown* energy_out) {
  const ShellModel& m = *model_;
  EnergyBreakdown& energy = *energy_out;
  auto gradient_block = [&](std::int32_t f) { return gradient_.segment<3>(3 * f); };
  if (params.anchor > 0.0 && m.example_count() > 0) {
    // Residual √(η a_v) (x_v − B_v(α)): ∂/∂x_v = √(η a_v) I, ∂/∂α_i = −√(η a_v) D_iv.
    // Handles are data, but their residuals still inform α.
    const Eigen::Index nx = 3 * free_count_;
    for (std::int32_t v = 0; v < m.vertex_count(); ++v) {
      const double w = params.anchor * anchor_weight_[static_cast<std::size_t>(v)];
      const Vec3 d = anchor_offset(v, x, alpha);
      energy.anchor += w * d.squaredNorm();
      const std::int32_t f = free_index_[static_cast<std::size_t>(v)];
      if (f >= 0) {
        blocks_[static_cast<std::size_t>(diag_slot_[static_cast<std::size_t>(f)])].diagonal().array() += w;
        gradient_block(f) += w * d;
      }
      for (std::int32_t i = 0; i < border_; ++i) {
        const Vec3 offset = example_offset(v, i);
        gradient_[nx + i] -= w * offset.dot(d);
        if (f >= 0) border_cols_.block<3, 1>(3 * f, i) -= w * offset;
      }
    }
  }
}

// The terms both assemblies share, in the order each adds them (the sums on
// shared entries keep their bits): the soft targets before the anchor, the
// dynamic mode's inertia and the α regulariser after it.
void NormalEquations::assemble_soft(std::span<const Vec3> x, const EnergyParams& params, EnergyBreakdown* energy) {
  for (std::size_t i = 0; i < params.soft_targets.size(); ++i) {
    const double w = params.soft_weights[i];
    const std::int32_t v = soft_[i];
    const Vec3 d = x[static_cast<std::size_t>(v)] - params.soft_targets[i];
    energy->soft += w * d.squaredNorm();
    const std::int32_t f = free_index_[static_cast<std::size_t>(v)];
    blocks_[static_cast<std::size_t>(diag_slot_[static_cast<std::size_t>(f)])].diagonal().array() += w;
    gradient_.segment<3>(3 * f) += w * d;
  }
}

void NormalEquations::assemble_inertia_and_regularizer(std::span<const Vec3> x, std::span<const double> alpha,
                                                       const EnergyParams& params, EnergyBreakdown* energy) {
  if (params.inertia > 0.0) {
    // Residual √(m a_v) (x_v − x̂_v) on each free vertex: diagonal, no fill.
    for (std::int32_t f = 0; f < free_count_; ++f) {
      const auto v = static_cast<std::size_t>(free_vertex_[static_cast<std::size_t>(f)]);
      const double w = params.inertia * inertia_weight_[v];
      const Vec3 d = x[v] - params.inertial_targets[v];
      energy->inertia += w * d.squaredNorm();
      blocks_[static_cast<std::size_t>(diag_slot_[static_cast<std::size_t>(f)])].diagonal().array() += w;
      gradient_.segment<3>(3 * f) += w * d;
    }
  }
  for (std::int32_t i = 0; i < border_; ++i) {
    const double d = alpha[static_cast<std::size_t>(i)] - params.alpha_prev[static_cast<std::size_t>(i)];
    energy->regularizer += params.rho * d * d;
    gradient_[3 * free_count_ + i] += params.rho * d;
  }
}

void NormalEquations::evaluate_point_terms(std::span<const Vec3> x, std::span<const double> alpha,
                                           const EnergyParams& params, EnergyBreakdown* energy) const {
  for (std::size_t i = 0; i < params.soft_targets.size(); ++i)
    energy->soft += params.soft_weights[i] *
                    (x[static_cast<std::size_t>(soft_[i])] - params.soft_targets[i]).squaredNorm();
  if (params.inertia > 0.0)
    for (std::int32_t f = 0; f < free_count_; ++f) {
      const auto v = static_cast<std::size_t>(free_vertex_[static_cast<std::size_t>(f)]);
      energy->inertia += params.inertia * inertia_weight_[v] * (x[v] - params.inertial_targets[v]).squaredNorm();
    }
  for (std::int32_t i = 0; i < border_; ++i) {
    const double d = alpha[static_cast<std::size_t>(i)] - params.alpha_prev[static_cast<std::size_t>(i)];
    energy->regularizer += params.rho * d * d;
  }
}

EnergyBreakdown NormalEquations::evaluate(std::span<const Vec3> x, std::span<const double> alpha,
                                          const EnergyParams& params) const {
  if (regional_) return evaluate_regional(x, alpha, params);
  const ShellModel& m = *model_;
  EnergyBreakdown energy;
  if (gather_) {
    evaluate_terms_gathered(x, alpha, params, &energy);
    evaluate_point_terms(x, alpha, params, &energy);
    return energy;
  }
  for (std::int32_t e = 0; e < m.edge_count(); ++e) {
    const double r = stretch_residual(m, e, x, alpha, params.lambda, nullptr, nullptr);
    energy.stretch += r * r;
  }
  const auto bend_count = static_cast<std::int32_t>(m.bend_edges().size());
  double theta[4];
  for (std::int32_t t0 = 0; t0 < bend_count; t0 += 4) {
    const int lanes = hinge_batch(x, t0, theta, nullptr);
    for (int lane = 0; lane < lanes; ++lane) {
      const double r = bend_residual_at(m, t0 + lane, alpha, params.mu, theta[lane], nullptr, nullptr, nullptr);
      energy.bend += r * r;
    }
  }
  if (params.anchor > 0.0 && m.example_count() > 0)
    for (std::int32_t v = 0; v < m.vertex_count(); ++v)
      energy.anchor += params.anchor * anchor_weight_[static_cast<std::size_t>(v)] * anchor_offset(v, x, alpha).squaredNorm();
  evaluate_point_terms(x, alpha, params, &energy);
  return energy;
}

int NormalEquations::hinge_batch(std::span<const Vec3> x, std::int32_t first, double* theta,
                                 double* dtheta) const {
  const ShellModel& m = *model_;
  const auto edges = m.topology().edges();
  const int lanes = static_cast<int>(std::min<std::size_t>(4, m.bend_edges().size() - static_cast<std::size_t>(first)));
  const double* points[16];
  for (int lane = 0; lane < 4; ++lane) {
    // Lanes past the last term repeat it (computed, then ignored).
    const std::int32_t t = first + std::min(lane, lanes - 1);
    const EdgeStencil& s = edges[static_cast<std::size_t>(m.bend_edges()[static_cast<std::size_t>(t)])];
    const std::int32_t verts[4] = {s.p0, s.p1, s.p2, s.p3};
    for (int v = 0; v < 4; ++v) points[4 * lane + v] = x[static_cast<std::size_t>(verts[v])].data();
  }
  kernels_->hinge_angles_x4(points, theta, dtheta);
  return lanes;
}

void NormalEquations::damping_shift(double damping, Eigen::Ref<Eigen::VectorXd> shift) const {
  double mean = 0.0;
  for (std::int32_t f = 0; f < free_count_; ++f)
    mean += blocks_[static_cast<std::size_t>(diag_slot_[static_cast<std::size_t>(f)])].trace();
  mean += border_diag_.trace();
  mean /= std::max(1, unknown_count());
  // The floor keeps rigid motions (no handles) and unused examples regular.
  const double floor = 1e-6 * mean + 1e-300;
  for (std::int32_t f = 0; f < free_count_; ++f) {
    const Block3& d = blocks_[static_cast<std::size_t>(diag_slot_[static_cast<std::size_t>(f)])];
    for (int c = 0; c < 3; ++c) shift[3 * f + c] = damping * std::max(d(c, c), floor);
  }
  for (std::int32_t i = 0; i < border_; ++i)
    shift[3 * free_count_ + i] = damping * std::max(border_diag_(i, i), floor);
}

void NormalEquations::multiply(Eigen::Ref<const Eigen::VectorXd> shift, Eigen::Ref<const Eigen::VectorXd> in,
                               Eigen::Ref<Eigen::VectorXd> out_ref) const {
  Eigen::Ref<Eigen::VectorXd>* out = &out_ref;
  out->noalias() = shift.cwiseProduct(in);
  for (std::int32_t j = 0; j < free_count_; ++j) {
    const auto xj = in.segment<3>(3 * j);
    for (std::int32_t p = pattern_.col_start[static_cast<std::size_t>(j)];
         p < pattern_.col_start[static_cast<std::size_t>(j) + 1]; ++p) {
      const std::int32_t i = pattern_.row[static_cast<std::size_t>(p)];
      const Block3& a = blocks_[static_cast<std::size_t>(p)];
      out->segment<3>(3 * i).noalias() += a * xj;
      if (i != j) out->segment<3>(3 * j).noalias() += a.transpose() * in.segment<3>(3 * i);
    }
  }
  if (border_ > 0) {
    const Eigen::Index nx = 3 * free_count_;
    out->head(nx).noalias() += border_cols_ * in.tail(border_);
    out->tail(border_).noalias() += border_cols_.transpose() * in.head(nx);
    out->tail(border_).noalias() += border_diag_ * in.tail(border_);
  }
}

void NormalEquations::apply_step(Eigen::Ref<const Eigen::VectorXd> step, double h, std::span<const Vec3> x,
                                 std::span<const double> alpha, Vector<Vec3>* x_out,
                                 Vector<double>* alpha_out) const {
  std::copy(x.begin(), x.end(), x_out->begin());
  for (std::int32_t f = 0; f < free_count_; ++f)
    (*x_out)[static_cast<std::size_t>(free_vertex_[static_cast<std::size_t>(f)])] += h * step.segment<3>(3 * f);
  std::copy(alpha.begin(), alpha.end(), alpha_out->begin());
  for (std::int32_t i = 0; i < border_; ++i)
    (*alpha_out)[static_cast<std::size_t>(i)] += h * step[3 * free_count_ + i];
}

double NormalEquations::max_position_step(Eigen::Ref<const Eigen::VectorXd> step) const {
  return free_count_ > 0 ? step.head(3 * free_count_).cwiseAbs().maxCoeff() : 0.0;
}

double NormalEquations::max_alpha_step(Eigen::Ref<const Eigen::VectorXd> step) const {
  return border_ > 0 ? step.tail(border_).cwiseAbs().maxCoeff() : 0.0;
}

void NormalEquations::build_scalar_pattern(Eigen::SparseMatrix<double>* matrix,
                                           Vector<std::int32_t>* diag_pos) {
  // Each nonzero's value is first set to its source code (exact in a double),
  // then read back after compression to learn where every source landed.
  const std::int32_t size = unknown_count();
  const std::int32_t border_base = static_cast<std::int32_t>(blocks_.size()) * 9;
  const std::int32_t diag_base = border_base + 3 * free_count_ * border_;
  Vector<Eigen::Triplet<double>> entries;
  for (std::int32_t j = 0; j < free_count_; ++j)
    for (std::int32_t p = pattern_.col_start[static_cast<std::size_t>(j)];
         p < pattern_.col_start[static_cast<std::size_t>(j) + 1]; ++p) {
      const std::int32_t i = pattern_.row[static_cast<std::size_t>(p)];
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b)
          if (i < j || a <= b) entries.emplace_back(3 * i + a, 3 * j + b, p * 9 + a * 3 + b);
    }
  for (std::int32_t i = 0; i < border_; ++i) {
    for (std::int32_t r = 0; r < 3 * free_count_; ++r)
      entries.emplace_back(r, 3 * free_count_ + i, border_base + r * border_ + i);
    for (std::int32_t r = 0; r <= i; ++r)
      entries.emplace_back(3 * free_count_ + r, 3 * free_count_ + i, diag_base + r * border_ + i);
  }
  matrix->resize(size, size);
  matrix->setFromTriplets(entries.begin(), entries.end());
  matrix->makeCompressed();
  scalar_source_.resize(static_cast<std::size_t>(matrix->nonZeros()));
  diag_pos->assign(static_cast<std::size_t>(size), 0);
  for (Eigen::Index c = 0; c < matrix->outerSize(); ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it(*matrix, c); it; ++it) {
      const auto pos = static_cast<std::size_t>(&it.valueRef() - matrix->valuePtr());
      scalar_source_[pos] = static_cast<std::int32_t>(it.value());
      if (it.row() == it.col()) (*diag_pos)[static_cast<std::size_t>(c)] = static_cast<std::int32_t>(pos);
    }
}

void NormalEquations::fill_scalar_values(Eigen::SparseMatrix<double>* matrix) const {
  const std::int32_t border_base = static_cast<std::int32_t>(blocks_.size()) * 9;
  const std::int32_t diag_base = border_base + 3 * free_count_ * border_;
  double* values = matrix->valuePtr();
  for (std::size_t p = 0; p < scalar_source_.size(); ++p) {
    const std::int32_t code = scalar_source_[p];
    if (code < border_base) {
      values[p] = blocks_[static_cast<std::size_t>(code / 9)](code % 9 / 3, code % 3);
    } else if (code < diag_base) {
      const std::int32_t c = code - border_base;
      values[p] = border_cols_(c / border_, c % border_);
    } else {
      const std::int32_t c = code - diag_base;
      values[p] = border_diag_(c / border_, c % border_);
    }
  }
}

std::size_t NormalEquations::memory_bytes() const {
  return sizeof(std::int32_t) * (free_index_.size() + free_vertex_.size() + soft_.size() +
                                 pattern_.col_start.size() + pattern_.row.size() + diag_slot_.size() +
                                 stretch_slot_.size() + bend_slot_.size() + scalar_source_.size() +
                                 incidence_start_.size() + stretch_incidence_.size() + bend_incidence_.size() +
                                 block_pair_start_.size() + block_pairs_.size()) +
         sizeof(const double*) * incidence_delta_.size() +
         sizeof(double) * (incidence_gradient_.size() + incidence_weight_.size() + term_alpha_weight_.size() +
                           term_target_.size() + term_scale_.size()) +
         sizeof(Block3) * blocks_.size() +
         sizeof(double) * static_cast<std::size_t>(border_cols_.size() + border_diag_.size() +
                                                   alpha_gram_stretch_.size() + alpha_gram_bend_.size() +
                                                   alpha_gram_anchor_.size() + region_smooth_.size() +
                                                   region_prior_.size() + region_quadratic_.size() +
                                                   gradient_.size()) +
         sizeof(double) * (coeff_.size() + anchor_weight_.size() + inertia_weight_.size());
}

}  // namespace shellik::detail

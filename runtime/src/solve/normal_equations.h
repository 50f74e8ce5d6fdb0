// The Gauss–Newton normal equations JᵀJ δ = −Jᵀr of the shell energy,
// assembled directly into a sparsity pattern fixed at build time (DESIGN.md §4:
// never through a generic sparse product). Unknowns: 3 per free vertex, then
// the example weights α when they are solved for (the dense "border").
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "block_cholesky.h"
#include "shellik/shell_model.h"
#include "shellik/allocator.h"

namespace shellik::detail {

struct EnergyParams {
  double lambda = 1.0, mu = 1.0, rho = 0.0;
  std::span<const double> alpha_prev;    // regulariser centre (border mode only)
  std::span<const Vec3> soft_targets;    // empty: no soft target active
  std::span<const double> soft_weights;
  // η of the placement anchor η Σ_v a_v |x_v − B_v(α)|² (zero: off), where
  // B(α) = rest + Σ α_i (X_i − rest) is the examples' linear blend in their
  // common frame and a_v the vertex's dimensionless area weight (anchor_weight).
  double anchor = 0.0;
  // The dynamic mode's inertia (issue 25, solver_dynamics.cpp):
  // inertia Σ_free a_v |x_v − x̂_v|², a_v the anchor's area weights and x̂
  // (inertial_targets, one per vertex) where each vertex would coast to.
  // Zero: off, and the terms are never touched.
  double inertia = 0.0;
  std::span<const Vec3> inertial_targets;
  // Regions (issue 31; example-driven mode with more than one region):
  // smoothness ρ_s (n/R) Σ_{r~s} |A_r − A_s|² over adjacent regions, and the
  // prior ρ_p n Σ_r m_r |A_r − Ā|² that keeps each region near the body's
  // area-weighted mix Ā (m_r: the region's share of the area). Both vanish
  // where all regions agree, so the global solve is a point of the regional one.
  double region_smoothness = 0.0, region_prior = 0.0;
};

struct EnergyBreakdown {
  double stretch = 0, bend = 0, soft = 0, regularizer = 0, anchor = 0, inertia = 0;
  double regions = 0;  // the region smoothness and prior (0 with one region)
  double total() const { return stretch + bend + soft + regularizer + anchor + inertia + regions; }
};

class NormalEquations {
 public:
  // fixed[v] != 0: vertex v is data (hard handle or frozen). `kernels`: the
  // scatter of each residual (null: the best this CPU runs).
  void build(const ShellModel& model, std::span<const std::uint8_t> fixed,
             std::span<const std::int32_t> soft_handles, bool solve_alpha,
             const BlockKernels* kernels = nullptr);

  // The painted inertia per vertex in [0, 1] (SolverConfig::inertia; empty:
  // all 1): scales each vertex's share of the dynamic mode's mass term.
  void set_inertia(std::span<const float> inertia);

  // Stiffness-dependent constants (the α block JαᵀJα does not depend on x).
  void set_stiffness(const EnergyParams& params);

  // Fills JᵀJ and Jᵀr at (x, α); returns the energy there.
  EnergyBreakdown assemble(std::span<const Vec3> x, std::span<const double> alpha,
                           const EnergyParams& params);
  // Energy only (line search).
  EnergyBreakdown evaluate(std::span<const Vec3> x, std::span<const double> alpha,
                           const EnergyParams& params) const;

  // Levenberg–Marquardt shift: ν · max(diag(JᵀJ), floor) per unknown.
  void damping_shift(double damping, Eigen::Ref<Eigen::VectorXd> shift) const;
  // out = (JᵀJ + diag(shift)) in, with the matrix as last assembled.
  void multiply(Eigen::Ref<const Eigen::VectorXd> shift, Eigen::Ref<const Eigen::VectorXd> in,
                Eigen::Ref<Eigen::VectorXd> out) const;
  // (x_out, α_out) = (x, α) + h · step on the unknowns.
  void apply_step(Eigen::Ref<const Eigen::VectorXd> step, double h, std::span<const Vec3> x,
                  std::span<const double> alpha, Vector<Vec3>* x_out,
                  Vector<double>* alpha_out) const;
  double max_position_step(Eigen::Ref<const Eigen::VectorXd> step) const;
  double max_alpha_step(Eigen::Ref<const Eigen::VectorXd> step) const;

  std::int32_t unknown_count() const { return 3 * free_count_ + border_; }
  std::int32_t border_size() const { return border_; }
  bool solves_alpha() const { return border_ > 0; }
  const BlockPattern& pattern() const { return pattern_; }
  // Per vertex: its block in pattern(), −1 when fixed.
  std::span<const std::int32_t> free_index() const { return free_index_; }
  std::span<const Block3> blocks() const { return blocks_; }
  const DenseRowMatrix& border_cols() const { return border_cols_; }
  const DenseMatrix& border_diag() const { return border_diag_; }
  const DenseVector& gradient() const { return gradient_; }  // Jᵀr

  // Reference path: the same matrix as a scalar upper-triangular sparse matrix.
  void build_scalar_pattern(Eigen::SparseMatrix<double>* matrix,
                            Vector<std::int32_t>* diag_pos);
  void fill_scalar_values(Eigen::SparseMatrix<double>* matrix) const;

  std::size_t memory_bytes() const;

 private:
  // Hinge angles (and, with dtheta, their gradients: 12 doubles per term) of
  // bending terms first … first + 3 at x, in one kernel call; returns how many
  // of those terms exist (1–4).
  // The same assembly and evaluation with more than one region
  // (normal_equations_regions.cpp): each term's α from its edge's regions,
  // its α border spread over those regions' columns.
  EnergyBreakdown assemble_regional(std::span<const Vec3> x, std::span<const double> alpha,
                                    const EnergyParams& params);
  EnergyBreakdown evaluate_regional(std::span<const Vec3> x, std::span<const double> alpha,
                                    const EnergyParams& params) const;
  void build_regional_grams();
  // The stretch and bending terms into JᵀJ and Jᵀr: scattered per term
  // (the reference kernel set, normal_equations.cpp) or gathered per block
  // and per vertex (normal_equations_gathered.cpp, gather_kernels.h).
  void assemble_terms_scattered(std::span<const Vec3> x, std::span<const double> alpha, const EnergyParams& params,
                                EnergyBreakdown* energy);
  void assemble_terms_gathered(std::span<const Vec3> x, std::span<const double> alpha, const EnergyParams& params,
                               EnergyBreakdown* energy);
  void assemble_anchor(std::span<const Vec3> x, std::span<const double> alpha, const EnergyParams& params,
                       EnergyBreakdown* energy);
  // The gathered assembly's tables: each free vertex's incidences, each
  // block's pairs of them.
  void build_gather();
  // Gathered path: every term's target l*(α), θ*(α) (one product with the
  // delta tables) and its √(λ w), √(μ w) (kept while λ, μ stay) into
  // term_target_, term_scale_; the energy of the terms and the anchor.
  void prepare_terms(std::span<const double> alpha, const EnergyParams& params) const;
  void evaluate_terms_gathered(std::span<const Vec3> x, std::span<const double> alpha, const EnergyParams& params,
                               EnergyBreakdown* energy) const;
  void assemble_anchor_gathered(std::span<const Vec3> x, std::span<const double> alpha, const EnergyParams& params,
                                EnergyBreakdown* energy);
  // The terms both paths share (normal_equations.cpp): the soft targets, the
  // dynamic mode's inertia and the α regulariser, assembled or evaluated.
  void assemble_soft(std::span<const Vec3> x, const EnergyParams& params, EnergyBreakdown* energy);
  void assemble_inertia_and_regularizer(std::span<const Vec3> x, std::span<const double> alpha,
                                        const EnergyParams& params, EnergyBreakdown* energy);
  void evaluate_point_terms(std::span<const Vec3> x, std::span<const double> alpha, const EnergyParams& params,
                            EnergyBreakdown* energy) const;
  // border_rows[3f + c, r k .. r k + k) += g_a[c] w_r coeff, and the α gradient, per region of a term.
  void scatter_regions(std::span<const RegionWeight> regions, const std::int32_t* verts, int count, const Vec3* g,
                       double r, const double* coeff);
  int hinge_batch(std::span<const Vec3> x, std::int32_t first, double* theta, double* dtheta) const;
  // D_iv = X_iv − rest_v, and x_v − B_v(α) (the placement anchor's offset).
  Vec3 example_offset(std::int32_t v, std::int32_t i) const;
  Vec3 anchor_offset(std::int32_t v, std::span<const Vec3> x, std::span<const double> alpha) const;

  const ShellModel* model_ = nullptr;
  const BlockKernels* kernels_ = nullptr;
  std::int32_t free_count_ = 0, border_ = 0;
  Vector<std::int32_t> free_index_;  // per vertex, -1 when fixed
  Vector<std::int32_t> free_vertex_; // per free unknown block
  Vector<std::int32_t> soft_;
  BlockPattern pattern_;
  Vector<std::int32_t> diag_slot_;    // per free vertex
  Vector<std::int32_t> stretch_slot_; // 3 per edge: (p1,p1) (p1,p2) (p2,p2)
  Vector<std::int32_t> bend_slot_;    // 10 per bend term: pairs a <= b of p0..p3
  Vector<Block3> blocks_;
  DenseRowMatrix border_cols_;
  DenseMatrix border_diag_;
  DenseMatrix alpha_gram_stretch_, alpha_gram_bend_;  // Σ w ΔΔᵀ
  // Placement anchor: per vertex a_v = n A_v / (A_total · diag²), A_v a third
  // of the rest area of the vertex's triangles (so that Σ a_v |d|² is the
  // mean squared distance over the surface, in diagonals, times n: the same
  // scale as the shell energy's sum over edges, on every level), and the
  // α block Σ_v a_v D_vᵀ D_v of the example offsets D_v = X_v − rest_v.
  Vector<double> anchor_weight_;
  Vector<double> inertia_weight_;  // anchor_weight_ times the painted inertia (set_inertia)
  DenseMatrix alpha_gram_anchor_;
  DenseVector gradient_;
  Vector<double> coeff_;
  Vector<std::int32_t> scalar_source_;
  // The gathered assembly (kernels_->gather_blocks, one region). Incidence j
  // is a term t on a free vertex v, grouped by vertex (edges, then hinges):
  // this assembly's G_j = ∂r_t/∂x_v at incidence_gradient_[4j..4j+3) (the 4th
  // double 0), (r_t, −√w_t) at incidence_weight_[2j..2j+2), and with α
  // solved t's example deltas at incidence_delta_[j]. Block s of the pattern
  // is Σ G_a G_bᵀ over its pairs (a, b) in block_pairs_[2 block_pair_start_[s] ..).
  bool gather_ = false;
  Vector<std::int32_t> incidence_start_;    // per free vertex, and one past the last
  Vector<std::int32_t> stretch_incidence_;  // 2 per edge (p1, p2), −1 where fixed
  Vector<std::int32_t> bend_incidence_;     // 4 per bend term (p0..p3)
  Vector<double> incidence_gradient_;
  Vector<double> incidence_weight_;
  Vector<const double*> incidence_delta_;
  Vector<std::int32_t> block_pair_start_, block_pairs_;
  Vector<double> term_alpha_weight_;        // per edge, then bend term: −√w_t r_t (Jαᵀ r's weights)
  // Per edge, then bend term (prepare_terms; evaluate is const).
  mutable Vector<double> term_target_, term_scale_;
  mutable double scale_lambda_ = -1.0, scale_mu_ = -1.0;
  bool regional_ = false;                    // the model has more than one region
  std::int32_t k_ = 0;                       // examples (the border is R · k)
  DenseMatrix region_smooth_, region_prior_;  // (R k)²: the region terms' Hessians at ρ = 1
  DenseMatrix region_quadratic_;             // ρ_s region_smooth_ + ρ_p region_prior_
  mutable Vector<double> term_alpha_;        // k: one term's α (evaluate is const)
  mutable Vector<double> region_work_;       // R k: Q A  // per scalar nonzero: where its value comes from
};

}  // namespace shellik::detail

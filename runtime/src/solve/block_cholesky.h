// Sparse Cholesky factorisation for matrices made of 3x3 blocks (one block row
// and column per free vertex), with an optional dense border of `border`
// extra unknowns (the example weights α) eliminated last:
//
//     [ A   B ]   [ L    0  ] [ Lᵀ  Z  ]
//     [ Bᵀ  C ] = [ Zᵀ   Ls ] [ 0   Lsᵀ]      Z = L⁻¹B,  Ls Lsᵀ = C − ZᵀZ
//
// Why not Eigen's SimplicialLDLT: it works scalar by scalar, so every
// multiply-add pays an index lookup. Here the inner operation is a fixed-size
// 3x3 product on padded blocks (block_kernels.h: 9 AVX2 fused multiply-adds
// where the CPU has them); the symbolic analysis (an ordering of the vertex
// graph, block_ordering.h, the elimination tree, the pattern of L) is done
// once per problem; and factorisation and solves allocate nothing.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <optional>

#include "dense.h"

#include "block_kernels.h"
#include "shellik/allocator.h"

namespace shellik::detail {

using Block3 = Eigen::Matrix3d;
// The α border B (3n x border): row-major, so a vertex's three rows are contiguous.
using BorderMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Symmetric block matrix given by its upper triangle in block-CSC form:
// column j holds the blocks (i, j), i <= j, rows ascending, diagonal last.
struct BlockPattern {
  std::int32_t block_count = 0;
  Vector<std::int32_t> col_start;  // block_count + 1
  Vector<std::int32_t> row;        // one per stored block
};

class BlockCholesky {
 public:
  BlockCholesky() = default;
  // The Schur factor refers to this object's own storage: no copies.
  BlockCholesky(const BlockCholesky&) = delete;
  BlockCholesky& operator=(const BlockCholesky&) = delete;
  // Symbolic analysis. `border` is the number of dense trailing unknowns;
  // `kernels` the inner loops to use (null: the best this CPU runs).
  // `given_order` (old_of_new, a permutation of the blocks, checked by the
  // caller): the elimination order to use; empty: choose one here.
  void analyze(const BlockPattern& pattern, std::int32_t border, const BlockKernels* kernels = nullptr,
               std::span<const std::int32_t> given_order = {});

  // Numeric factorisation. `blocks` follows `pattern` (upper blocks, A(i,j) for
  // i <= j); `border_cols` is B (3n x border, column-major), `border_diag` is C
  // (border x border, column-major); `diag_shift` (3n + border entries, original
  // order) is added to the diagonal (Levenberg–Marquardt damping). Returns false
  // if the matrix is not positive definite (the caller raises its damping).
  bool factorize(std::span<const Block3> blocks, Eigen::Ref<const BorderMatrix> border_cols,
                 Eigen::Ref<const Eigen::MatrixXd> border_diag, Eigen::Ref<const Eigen::VectorXd> diag_shift);

  // Solves in place: rhs has 3n + border entries (x part first).
  void solve(Eigen::Ref<Eigen::VectorXd> rhs);

  std::int32_t factor_block_count() const { return static_cast<std::int32_t>(l_row_.size()); }
  std::size_t memory_bytes() const;
  // The kernels chosen at analyze().
  const char* kernel_name() const { return kernels_->name; }
  // The ordering used by analyze(): "amd" or "rcm" (block_ordering.h), or
  // "given" (the caller's, normally the baker's).
  const char* ordering_name() const { return ordering_; }

  // The symbolic factor analyze() made, read-only, for white-box users (the
  // lockstep benchmark factors other instances with exactly this structure).
  struct Symbolic {
    std::int32_t n = 0;                              // block columns
    std::span<const std::int32_t> old_of_new;        // the elimination order
    std::span<const std::int32_t> l_start, l_row;    // L: block CSC, diagonal first
    std::span<const std::int32_t> row_start, row_col, row_pos;  // L's row lists
    std::span<const std::int32_t> input_to_l;        // where each input block lands in L
    std::span<const std::uint8_t> input_transposed;  // and whether it lands transposed
  };
  Symbolic symbolic() const {
    return {n_, old_of_new_, l_start_, l_row_, row_start_, row_col_, row_pos_, input_to_l_, input_transposed_};
  }

 private:
  // std::allocator honours alignas(32) (C++17 aligned new): the AVX2 kernels load aligned.
  using BlockVector = Vector<PaddedBlock>;
  const BlockKernels* kernels_ = find_block_kernels(KernelIsa::kBest);
  const char* ordering_ = "amd";
  std::int32_t n_ = 0, border_ = 0;
  std::int32_t border_stride_ = 0;  // border rounded up to a multiple of 4
  Vector<std::int32_t> new_of_old_, old_of_new_;
  // Where each input block lands in L (lower, permuted) and whether it is transposed.
  Vector<std::int32_t> input_to_l_;
  Vector<std::uint8_t> input_transposed_;
  Vector<std::int32_t> fill_positions_;  // blocks of L no input block lands on
  // L: block CSC, column j = diagonal first then rows ascending.
  Vector<std::int32_t> l_start_, l_row_;
  BlockVector l_;
  BlockVector inv_diag_;  // L(j,j)^-1
  // Row lists of L: for row j, the (column, position) pairs of its off-diagonal blocks.
  Vector<std::int32_t> row_start_, row_col_, row_pos_;
  // Work space: one block per block row.
  BlockVector work_;
  // Border: Z = L^-1 B (3 rows of border_stride_ per block node, row-major,
  // zero beyond border_) and chol(S).
  Vector<double> z_;
  // chol(S) in place over schur_ (an LLT of a Ref allocates nothing).
  DenseMatrix schur_;
  std::optional<Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>>> schur_llt_;
  DenseVector x_perm_;
  DenseVector border_work_;

  using ZMap = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>, 0,
                          Eigen::OuterStride<>>;
  ZMap z_map() const { return ZMap(z_.data(), 3 * n_, border_, Eigen::OuterStride<>(border_stride_)); }
};

}  // namespace shellik::detail

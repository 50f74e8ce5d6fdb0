// A sparse Cholesky factor that solves many right-hand sides at once: the
// binding needs one solve of the fine bi-Laplacian per coarse vertex (hundreds).
//
// Why not Eigen's solve(): it substitutes one column at a time, so the factor
// (tens of MB on a 134k-vertex mesh) is streamed from memory once per
// right-hand side. Here the right-hand sides sit in a row-major block and
// every factor entry updates a whole row of them: one pass over the factor
// per block, each update a contiguous, vectorised axpy. The factor itself is
// Eigen's SimplicialLLT (AMD ordering), MPL2; CHOLMOD's supernodal factor,
// which does the same with BLAS 3, is GPL (docs/DECISIONS.md).
#pragma once

#include <cstdint>

#include <Eigen/Core>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

namespace shellik::baker::detail {

using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

class ManyRhsCholesky {
 public:
  // Factors the symmetric positive definite `a` (both triangles stored).
  // False if it is not positive definite.
  bool compute(const Eigen::SparseMatrix<double>& a);

  // b = A⁻¹ b for every column of b, in place; `work` is scratch of b's size
  // (kept by the caller between batches). The columns are split over
  // `threads` workers, each solving its own column range, so the result does
  // not depend on the thread count; if a worker cannot start, the calling
  // thread solves its range.
  void solve_in_place(RowMajorMatrix* b, RowMajorMatrix* work, std::int32_t threads) const;

 private:
  Eigen::SimplicialLLT<Eigen::SparseMatrix<double>, Eigen::Lower> llt_;
};

}  // namespace shellik::baker::detail

#include "many_rhs_cholesky.h"

#include <algorithm>

#include "run_workers.h"

namespace shellik::baker::detail {

bool ManyRhsCholesky::compute(const Eigen::SparseMatrix<double>& a) {
  llt_.compute(a);
  return llt_.info() == Eigen::Success;
}

void ManyRhsCholesky::solve_in_place(RowMajorMatrix* b, RowMajorMatrix* work, std::int32_t threads) const {
  // P A Pᵀ = L Lᵀ, so x = Pᵀ L⁻ᵀ L⁻¹ P b.
  RowMajorMatrix& y = *work;
  y = llt_.permutationP() * (*b);
  const Eigen::SparseMatrix<double>& l = llt_.matrixL().nestedExpression();  // column-major, diagonal first
  const Eigen::Index n = l.cols(), count = y.cols();
  const int* start = l.outerIndexPtr();
  const int* row = l.innerIndexPtr();
  const double* value = l.valuePtr();

  // Columns [c0, c1) in chunks of kChunk: a chunk's rows (256 bytes each)
  // stay in cache while the factor streams past once per chunk.
  constexpr Eigen::Index kChunk = 32;
  auto substitute = [&](Eigen::Index c0, Eigen::Index c1) {
    for (Eigen::Index first = c0; first < c1; first += kChunk) {
      const Eigen::Index width = std::min(kChunk, c1 - first);
      auto seg = [&](Eigen::Index r) { return y.row(r).segment(first, width); };
      for (Eigen::Index j = 0; j < n; ++j) {  // forward: L z = P b
        seg(j) /= value[start[j]];
        for (int p = start[j] + 1; p < start[j + 1]; ++p) seg(row[p]) -= value[p] * seg(j);
      }
      for (Eigen::Index j = n - 1; j >= 0; --j) {  // backward: Lᵀ u = z
        for (int p = start[j] + 1; p < start[j + 1]; ++p) seg(j) -= value[p] * seg(row[p]);
        seg(j) /= value[start[j]];
      }
    }
  };
  const Eigen::Index workers = std::clamp<Eigen::Index>(threads, 1, std::max<Eigen::Index>(count, 1));
  run_workers(workers, [&](std::int64_t w) { substitute(count * w / workers, count * (w + 1) / workers); });
  *b = llt_.permutationPinv() * y;
}

}  // namespace shellik::baker::detail

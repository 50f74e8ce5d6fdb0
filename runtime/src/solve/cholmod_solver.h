// LinearSolver::kCholmod: CHOLMOD's supernodal LLᵀ (SuiteSparse) of the
// damped normal equations, for full-resolution levels where the block
// Cholesky's fill is large. Compiled in only with SHELLIK_WITH_CHOLMOD (and
// CHOLMOD found); otherwise available() is false and Solver::create refuses
// the value.
//
// The system is the scalar matrix of NormalEquations::build_scalar_pattern
// (the whole matrix, the α border's dense columns last): analyze() asks
// CHOLMOD once for a fill-reducing order of it (AMD, METIS where AMD's fill is
// poor; the dense border rows go last), permutes the pattern into the lower
// triangle of P A Pᵀ itself, with a map from each nonzero to its place there,
// and has CHOLMOD analyse that matrix in its natural order into a supernodal
// symbolic factor. So factorize() gives CHOLMOD a matrix already permuted
// and CHOLMOD makes no permuted copy of its own; solve() permutes the
// right-hand side into work space of ours.
//
// Allocation (CHOLMOD allocates through SuiteSparse's malloc, outside the
// allocator hook, allocator.h): analyze() allocates everything it keeps (the
// permuted matrix, the symbolic factor, CHOLMOD's work space). The first
// factorize() allocates the factor's values, the first solve() its solution
// and work vectors, which later solves reuse. Every factorize() allocates
// and frees one dense work block inside CHOLMOD's supernodal factorisation
// (cholmod_super_numeric's update matrix, the size of the largest supernode's
// update), which CHOLMOD 3 gives no way to keep. The per-frame path of a game
// uses the block Cholesky, which allocates nothing.
#pragma once

#include <cstddef>
#include <memory>

#include "shellik/allocator.h"
#include "shellik/status.h"
#include "solve/dense.h"

namespace shellik::detail {

class NormalEquations;

class CholmodSolver : public AllocatedObject {
 public:
  // Whether this build has CHOLMOD (SHELLIK_WITH_CHOLMOD).
  static bool available();

  CholmodSolver();
  ~CholmodSolver();
  CholmodSolver(const CholmodSolver&) = delete;
  CholmodSolver& operator=(const CholmodSolver&) = delete;

  // The order and the symbolic factor of `equations`' matrix (once, at
  // Solver::create; it builds the equations' scalar pattern).
  Status analyze(NormalEquations& equations);
  // The numeric factor of JᵀJ + diag(shift), with the matrix as last
  // assembled. False when it is not positive definite (the Levenberg–
  // Marquardt loop then raises the damping) or CHOLMOD failed.
  bool factorize(const NormalEquations& equations, const DenseVector& shift);
  // rhs ← (JᵀJ + diag(shift))⁻¹ rhs with the last good factor.
  void solve(DenseVector& rhs);

  // Bytes held: the scalar pattern, the maps, the factor and CHOLMOD's work space.
  std::size_t memory_bytes() const;
  // Nonzeros of the factor L (0 before analyze()): its fill, for the benchmarks.
  double factor_nonzeros() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace shellik::detail

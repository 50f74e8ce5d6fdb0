// The binding's many-right-hand-side Cholesky (baker/src/many_rhs_cholesky.h)
// against Eigen's own column-by-column solve, and its independence of the
// thread count (the asset's bytes must not depend on it).
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "many_rhs_cholesky.h"

namespace shellik::baker::detail {
namespace {

// A sparse SPD matrix with a mesh-like pattern: a 2D grid Laplacian squared
// (the bi-Laplacian's stencil) plus a diagonal shift.
Eigen::SparseMatrix<double> grid_bilaplacian(int side) {
  const int n = side * side;
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < side; ++i)
    for (int j = 0; j < side; ++j) {
      const int v = i * side + j;
      t.emplace_back(v, v, 4.0);
      if (i > 0) t.emplace_back(v, v - side, -1.0);
      if (i + 1 < side) t.emplace_back(v, v + side, -1.0);
      if (j > 0) t.emplace_back(v, v - 1, -1.0);
      if (j + 1 < side) t.emplace_back(v, v + 1, -1.0);
    }
  Eigen::SparseMatrix<double> l(n, n);
  l.setFromTriplets(t.begin(), t.end());
  Eigen::SparseMatrix<double> a = l * l;
  for (int v = 0; v < n; ++v) a.coeffRef(v, v) += 1e-3;
  return a;
}

TEST(ManyRhsCholesky, SolvesLikeEigenForEveryColumnWhateverTheThreadCount) {
  const Eigen::SparseMatrix<double> a = grid_bilaplacian(30);
  std::mt19937 rng(3);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd b(a.rows(), 77);  // not a multiple of the 32-column chunks
  for (Eigen::Index i = 0; i < b.size(); ++i) b.data()[i] = normal(rng);

  ManyRhsCholesky many;
  ASSERT_TRUE(many.compute(a));
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> reference(a);
  ASSERT_EQ(reference.info(), Eigen::Success);
  const Eigen::MatrixXd want = reference.solve(b);

  RowMajorMatrix one = b, three = b, work;
  many.solve_in_place(&one, &work, 1);
  many.solve_in_place(&three, &work, 3);
  ASSERT_EQ(one.rows(), b.rows());
  ASSERT_EQ(one.cols(), b.cols());
  EXPECT_LT((Eigen::MatrixXd(one) - want).cwiseAbs().maxCoeff(), 1e-8 * want.cwiseAbs().maxCoeff());
  EXPECT_LT((a * Eigen::MatrixXd(one) - b).norm(), 1e-9 * b.norm());
  EXPECT_TRUE(one == three);  // bit for bit
}

TEST(ManyRhsCholesky, RefusesAnIndefiniteMatrix) {
  Eigen::SparseMatrix<double> a = grid_bilaplacian(5);
  a.coeffRef(7, 7) = -1.0;
  ManyRhsCholesky many;
  EXPECT_FALSE(many.compute(a));
}

}  // namespace
}  // namespace shellik::baker::detail

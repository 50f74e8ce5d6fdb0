// The fast 3x3-block Cholesky against a dense reference on real shell systems.
#include <gtest/gtest.h>

#include <iostream>
#include <random>
#include <string>
#include <tuple>

#include <Eigen/SparseCholesky>

#include "solve/block_cholesky.h"
#include "solve/block_ordering.h"
#include "solve/normal_equations.h"
#include "shellik/content/deformers.h"
#include "shellik/content/shapes.h"
#include "shellik/shell_model.h"
#include "shellik/solver.h"
#include "test_meshes.h"

namespace shellik {
namespace {

struct System {
  detail::NormalEquations eq;
  Eigen::MatrixXd dense;  // damped JᵀJ
  Eigen::VectorXd shift;
};

void make_system(const ShellModel& model, bool border, double damping, System* s) {
  std::vector<std::uint8_t> fixed(static_cast<std::size_t>(model.vertex_count()), 0);
  fixed[1] = fixed[30] = 1;
  s->eq.build(model, fixed, {}, border);
  detail::EnergyParams params;
  const std::vector<double> alpha_prev(static_cast<std::size_t>(model.example_count()), 0.0);
  params.alpha_prev = alpha_prev;
  params.rho = 1e-3;
  s->eq.set_stiffness(params);
  std::vector<double> alpha(static_cast<std::size_t>(model.example_count()), 0.3);
  s->eq.assemble(testing::jitter(std::vector<Vec3>(model.rest_positions().begin(), model.rest_positions().end()), 0.05, 2),
                 alpha, params);
  s->shift.setZero(s->eq.unknown_count());
  s->eq.damping_shift(damping, s->shift);
  Eigen::SparseMatrix<double> scalar;
  Vector<std::int32_t> diag;
  s->eq.build_scalar_pattern(&scalar, &diag);
  s->eq.fill_scalar_values(&scalar);
  const Eigen::MatrixXd upper = Eigen::MatrixXd(scalar);
  s->dense = upper.selfadjointView<Eigen::Upper>();
  s->dense.diagonal() += s->shift;
}

// An icosphere with `example_count` examples (twists and jitters): 2 and 5
// give α borders padded to 4 and 8 columns.
PoseSet sphere_with_examples(int example_count) {
  PoseSet mesh = testing::icosphere(2);
  for (int i = 0; i < example_count; ++i)
    mesh.examples.push_back(i % 2 == 0 ? content::twist(mesh.rest, Vec3::Zero(), Vec3::UnitZ(), 0.5 + 0.3 * i, -1.0, 1.0)
                                       : testing::jitter(mesh.rest, 0.05, static_cast<unsigned>(i)));
  return mesh;
}

using CholeskyParam = std::tuple<bool, int, detail::KernelIsa>;
class BlockCholeskyTest : public ::testing::TestWithParam<CholeskyParam> {};

TEST_P(BlockCholeskyTest, SolvesLikeDenseCholesky) {
  const auto [border, example_count, isa] = GetParam();
  const detail::BlockKernels* kernels = detail::find_block_kernels(isa);
  if (kernels == nullptr) GTEST_SKIP() << "this CPU has no AVX2/FMA";
  PoseSet mesh = sphere_with_examples(example_count);
  ShellModel model;
  ASSERT_TRUE(ShellModel::build(mesh, &model).ok());
  System s;
  make_system(model, border, 1e-6, &s);
  detail::BlockCholesky chol;
  chol.analyze(s.eq.pattern(), s.eq.border_size(), kernels);
  EXPECT_STREQ(chol.kernel_name(), isa == detail::KernelIsa::kAvx2 ? "avx2" : "portable");
  ASSERT_TRUE(chol.factorize(s.eq.blocks(), s.eq.border_cols(), s.eq.border_diag(), s.shift));
  std::mt19937 rng(3);
  std::normal_distribution<double> g;
  Eigen::VectorXd b(s.eq.unknown_count());
  for (Eigen::Index i = 0; i < b.size(); ++i) b[i] = g(rng);
  Eigen::VectorXd x = b;
  chol.solve(x);
  const Eigen::VectorXd expected = s.dense.llt().solve(b);
  EXPECT_LT((x - expected).norm(), 1e-8 * expected.norm());
  EXPECT_LT((s.dense * x - b).norm(), 1e-9 * b.norm());
  // The ordering on the vertex graph fills no more than Eigen's own AMD on the
  // scalar matrix (counted in 3x3 blocks), and far less than a dense factor.
  if (!border) {
    Eigen::SparseMatrix<double> scalar;
    Vector<std::int32_t> diag;
    s.eq.build_scalar_pattern(&scalar, &diag);
    s.eq.fill_scalar_values(&scalar);
    Eigen::SimplicialLLT<Eigen::SparseMatrix<double>, Eigen::Upper> llt(scalar);
    const double scalar_blocks = static_cast<double>(llt.matrixL().nestedExpression().nonZeros()) / 6.0;
    std::cout << "factor blocks " << chol.factor_block_count() << ", scalar AMD factor ~"
              << scalar_blocks << " blocks\n";
    EXPECT_LT(chol.factor_block_count(), 1.15 * scalar_blocks);
  }
  const std::int32_t free_count = s.eq.pattern().block_count;
  EXPECT_LT(chol.factor_block_count(), free_count * (free_count + 1) / 2 / 2);
}

INSTANTIATE_TEST_SUITE_P(
    BorderExamplesKernels, BlockCholeskyTest,
    ::testing::Combine(::testing::Bool(), ::testing::Values(2, 5),
                       ::testing::Values(detail::KernelIsa::kPortable, detail::KernelIsa::kAvx2)),
    [](const ::testing::TestParamInfo<CholeskyParam>& param_info) {
      return std::string(std::get<0>(param_info.param) ? "border" : "noborder") + "_" +
             std::to_string(std::get<1>(param_info.param)) + "examples_" +
             (std::get<2>(param_info.param) == detail::KernelIsa::kAvx2 ? "avx2" : "portable");
    });

// The two kernel sets compute the same factor up to rounding: the AVX2 one
// fuses multiply-adds, nothing else differs.
TEST(BlockCholesky, Avx2AndPortableKernelsAgreeToRounding) {
  if (!detail::avx2_kernels_available()) GTEST_SKIP() << "this CPU has no AVX2/FMA";
  PoseSet mesh = sphere_with_examples(5);
  ShellModel model;
  ASSERT_TRUE(ShellModel::build(mesh, &model).ok());
  System s;
  make_system(model, true, 1e-6, &s);
  Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(s.eq.unknown_count(), -1.0, 2.0);
  Eigen::VectorXd x[2];
  const detail::KernelIsa isas[2] = {detail::KernelIsa::kPortable, detail::KernelIsa::kAvx2};
  for (int k = 0; k < 2; ++k) {
    detail::BlockCholesky chol;
    chol.analyze(s.eq.pattern(), s.eq.border_size(), detail::find_block_kernels(isas[k]));
    ASSERT_TRUE(chol.factorize(s.eq.blocks(), s.eq.border_cols(), s.eq.border_diag(), s.shift));
    x[k] = b;
    chol.solve(x[k]);
  }
  EXPECT_GT((x[0] - x[1]).norm(), 0.0) << "the AVX2 path did not run";
  EXPECT_LT((x[0] - x[1]).norm(), 1e-10 * x[0].norm());
}

TEST(BlockCholesky, KernelLookupRefusesWhatTheCpuCannotRun) {
  const detail::BlockKernels* avx2 = detail::find_block_kernels(detail::KernelIsa::kAvx2);
  EXPECT_EQ(avx2 != nullptr, detail::avx2_kernels_available());
  if (avx2 != nullptr) {
    EXPECT_STREQ(avx2->name, "avx2");
  }
  EXPECT_STREQ(detail::find_block_kernels(detail::KernelIsa::kPortable)->name, "portable");
  EXPECT_STREQ(detail::find_block_kernels(detail::KernelIsa::kBest)->name,
               detail::avx2_kernels_available() ? "avx2" : "portable-gather");
  detail::BlockCholesky chol;  // no kernels given: the best
  EXPECT_STREQ(chol.kernel_name(), detail::find_block_kernels(detail::KernelIsa::kBest)->name);
}

TEST(BlockCholesky, ReportsAnIndefiniteMatrixInsteadOfProducingNaN) {
  PoseSet mesh = testing::icosphere(1);
  ShellModel model;
  ASSERT_TRUE(ShellModel::build(mesh, &model).ok());
  System s;
  make_system(model, false, 0.0, &s);
  detail::BlockCholesky chol;
  chol.analyze(s.eq.pattern(), 0);
  // Make one diagonal strongly negative: not positive definite.
  Eigen::VectorXd shift = s.shift;
  shift[4] = -1e6;
  EXPECT_FALSE(chol.factorize(s.eq.blocks(), s.eq.border_cols(), s.eq.border_diag(), shift));
}

}  // namespace
}  // namespace shellik

namespace shellik {
namespace {

// A long bar (12 x 41 vertices): AMD scatters its fill, a banded ordering does not.
ShellModel long_bar_model() {
  content::BarParams params;
  params.rings = 41;
  params.length = 8.0;
  PoseSet bar = content::make_bar(params);
  bar.examples.push_back(content::twist(bar.rest, Vec3::Zero(), Vec3::UnitZ(), 0.7, 0.0, 8.0));
  ShellModel model;
  EXPECT_TRUE(ShellModel::build(bar, &model).ok());
  return model;
}

TEST(BlockOrdering, ReverseCuthillMcKeeIsAPermutationThatBandsATube) {
  const ShellModel model = long_bar_model();
  System s;
  make_system(model, false, 1e-6, &s);
  const detail::BlockPattern& pattern = s.eq.pattern();
  const Vector<std::int32_t> order = detail::reverse_cuthill_mckee_ordering(pattern);
  ASSERT_EQ(static_cast<std::int32_t>(order.size()), pattern.block_count);
  std::vector<std::int32_t> new_of_old(order.size(), -1);
  for (std::size_t i = 0; i < order.size(); ++i) {
    ASSERT_GE(order[i], 0);
    ASSERT_LT(order[i], pattern.block_count);
    ASSERT_EQ(new_of_old[static_cast<std::size_t>(order[i])], -1) << "vertex block listed twice";
    new_of_old[static_cast<std::size_t>(order[i])] = static_cast<std::int32_t>(i);
  }
  // Bandwidth: a coupling reaches at most two rings (the hinge stencils) plus a ring of slack.
  std::int32_t bandwidth = 0;
  for (std::int32_t j = 0; j < pattern.block_count; ++j)
    for (std::int32_t p = pattern.col_start[static_cast<std::size_t>(j)]; p < pattern.col_start[static_cast<std::size_t>(j) + 1]; ++p)
      bandwidth = std::max(bandwidth, std::abs(new_of_old[static_cast<std::size_t>(j)] -
                                               new_of_old[static_cast<std::size_t>(pattern.row[static_cast<std::size_t>(p)])]));
  EXPECT_LE(bandwidth, 3 * 12);
  const detail::SymbolicFactor banded = detail::symbolic_factor(pattern, order);
  const detail::SymbolicFactor amd = detail::symbolic_factor(pattern, detail::amd_ordering(pattern));
  std::cout << "block updates: rcm " << banded.block_updates << ", amd " << amd.block_updates << "\n";
  EXPECT_LT(banded.block_updates, amd.block_updates);
  // A limit below the full cost abandons the candidate.
  EXPECT_FALSE(detail::symbolic_factor(pattern, order, 0.5 * banded.block_updates).complete);
}

TEST(BlockOrdering, TheCheaperOrderingIsChosenAndSolvesLikeDenseCholesky) {
  const ShellModel bar = long_bar_model();
  PoseSet sphere = testing::icosphere(2);
  sphere.examples.push_back(testing::jitter(sphere.rest, 0.05, 3));
  ShellModel ball;
  ASSERT_TRUE(ShellModel::build(sphere, &ball).ok());
  struct Case {
    const ShellModel* model;
    const char* expected;
  };
  for (const Case& c : {Case{&bar, "rcm"}, Case{&ball, "amd"}}) {
    System s;
    make_system(*c.model, true, 1e-6, &s);
    detail::BlockCholesky chol;
    chol.analyze(s.eq.pattern(), s.eq.border_size());
    EXPECT_STREQ(chol.ordering_name(), c.expected);
    ASSERT_TRUE(chol.factorize(s.eq.blocks(), s.eq.border_cols(), s.eq.border_diag(), s.shift));
    Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(s.eq.unknown_count(), -1.0, 1.0);
    Eigen::VectorXd x = b;
    chol.solve(x);
    EXPECT_LT((s.dense * x - b).norm(), 1e-9 * b.norm()) << c.expected;
  }
}

// The baker's order (Solver::plan_elimination_order) for the vertices a
// solver fixes is exactly the order the solver would choose; restricted to
// the free vertices of a solver that fixes others, it never has more fill than
// on the graph it was planned for (the filled graph of a subgraph is a
// subgraph of the filled graph), and it solves like the dense reference.
TEST(BlockOrdering, APlannedOrderIsTheChosenOneAndRestrictsWithoutFill) {
  const ShellModel bar = long_bar_model();
  PoseSet sphere = testing::icosphere(2);
  sphere.examples.push_back(testing::jitter(sphere.rest, 0.05, 3));
  ShellModel ball;
  ASSERT_TRUE(ShellModel::build(sphere, &ball).ok());
  const ShellModel* models[] = {&bar, &ball};
  for (const ShellModel* model : models) {
    System s;
    make_system(*model, true, 1e-6, &s);  // vertices 1 and 30 fixed
    auto restricted = [&](const std::vector<std::int32_t>& order) {
      std::vector<std::int32_t> blocks;
      for (std::int32_t v : order)
        if (const std::int32_t f = s.eq.free_index()[static_cast<std::size_t>(v)]; f >= 0) blocks.push_back(f);
      EXPECT_EQ(static_cast<std::int32_t>(blocks.size()), s.eq.pattern().block_count);
      return blocks;
    };
    detail::BlockCholesky own;
    own.analyze(s.eq.pattern(), s.eq.border_size());

    const std::int32_t fixed[] = {1, 30};
    std::vector<std::int32_t> planned;
    ASSERT_TRUE(Solver::plan_elimination_order(*model, fixed, &planned).ok());
    ASSERT_EQ(planned.size(), static_cast<std::size_t>(model->vertex_count()));
    detail::BlockCholesky same;
    same.analyze(s.eq.pattern(), s.eq.border_size(), nullptr, restricted(planned));
    EXPECT_STREQ(same.ordering_name(), "given");
    EXPECT_EQ(same.factor_block_count(), own.factor_block_count());

    std::vector<std::int32_t> whole;  // planned with nothing fixed
    ASSERT_TRUE(Solver::plan_elimination_order(*model, {}, &whole).ok());
    detail::NormalEquations unfixed;
    unfixed.build(*model, std::vector<std::uint8_t>(whole.size(), 0), {}, false);
    const Vector<std::int32_t> whole_order(whole.begin(), whole.end());
    const auto whole_blocks = static_cast<std::int32_t>(detail::symbolic_factor(unfixed.pattern(), whole_order).row.size());
    detail::BlockCholesky chol;
    chol.analyze(s.eq.pattern(), s.eq.border_size(), nullptr, restricted(whole));
    EXPECT_LE(chol.factor_block_count(), whole_blocks);
    ASSERT_TRUE(chol.factorize(s.eq.blocks(), s.eq.border_cols(), s.eq.border_diag(), s.shift));
    Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(s.eq.unknown_count(), -1.0, 1.0);
    Eigen::VectorXd x = b;
    chol.solve(x);
    EXPECT_LT((s.dense * x - b).norm(), 1e-9 * b.norm());
  }
}

}  // namespace
}  // namespace shellik

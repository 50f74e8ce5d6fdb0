// The shell energy, its residuals and Jacobian: values, invariances and
// finite-difference checks of every column kind (stretch, bend, α), plus the
// solver's direct JᵀJ assembly against the explicit product.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "solve/normal_equations.h"
#include "shellik/content/deformers.h"
#include "shellik/content/shapes.h"
#include "shellik/energy.h"
#include "shellik/shell_model.h"
#include "shell_checks.h"
#include "test_meshes.h"

namespace shellik {
namespace {

PoseSet sphere_with_examples() {
  PoseSet mesh = testing::icosphere(2);
  mesh.examples.push_back(testing::jitter(mesh.rest, 0.05, 1));
  mesh.examples.push_back(content::twist(mesh.rest, Vec3::Zero(), Vec3::UnitZ(), 1.0, -1.0, 1.0));
  mesh.examples.push_back(content::stretch(mesh.rest, Vec3::Zero(), Vec3::UnitX(), 1.4, -1.0, 1.0));
  return mesh;
}

TEST(Energy, ZeroAtRestAndAtEachExampleWithItsWeights) {
  const PoseSet mesh = sphere_with_examples();
  ShellModel model;
  ASSERT_TRUE(ShellModel::build(mesh, &model).ok());
  EXPECT_EQ(shell_energy(model, mesh.rest, {}).total(), 0.0);
  for (std::size_t i = 0; i < mesh.examples.size(); ++i) {
    std::vector<double> alpha(mesh.examples.size(), 0.0);
    alpha[i] = 1.0;
    const ShellEnergy e = shell_energy(model, mesh.examples[i], alpha);
    EXPECT_LT(e.total(), 1e-20) << "example " << i;
    EXPECT_GT(shell_energy(model, mesh.examples[i], {}).total(), 1e-4) << "example " << i;
  }
}

TEST(Energy, InvariantUnderRigidMotions) {
  const PoseSet mesh = sphere_with_examples();
  ShellModel model;
  ASSERT_TRUE(ShellModel::build(mesh, &model).ok());
  const std::vector<Vec3> pose = testing::jitter(mesh.rest, 0.1, 5);
  const std::vector<double> alpha = {0.3, -0.2, 0.7};
  const ShellEnergy e = shell_energy(model, pose, alpha, 2.0, 0.5);
  EXPECT_GT(e.stretch, 0.0);
  EXPECT_GT(e.bend, 0.0);
  for (int trial = 0; trial < 5; ++trial) {
    const auto moved = testing::rigid_transform(pose, Vec3(1.0, 2.0 - trial, 0.5 * trial),
                                                0.7 + trial, Vec3(3.0, -trial, 10.0));
    const ShellEnergy m = shell_energy(model, moved, alpha, 2.0, 0.5);
    EXPECT_NEAR(m.stretch, e.stretch, 1e-10 * e.stretch);
    EXPECT_NEAR(m.bend, e.bend, 1e-9 * e.bend);
  }
  // A reflection is not a rigid motion: it flips every dihedral angle, so the
  // mirrored rest pose is far from rest in bending (and equal in stretching).
  std::vector<Vec3> mirrored = mesh.rest;
  for (Vec3& p : mirrored) p.x() = -p.x();
  const ShellEnergy m = shell_energy(model, mirrored, {});
  EXPECT_LT(m.stretch, 1e-20);
  EXPECT_GT(m.bend, 1.0);
}

// Checks every entry of ∂r/∂(x, α) against central differences.
void check_jacobian(const ShellModel& model, const std::vector<Vec3>& x,
                    const std::vector<double>& alpha, double lambda, double mu) {
  testing::expect_jacobian_matches_finite_differences(model, x, alpha, lambda, mu, {}, 1e-6, 1e-5);
}

TEST(Energy, JacobianMatchesFiniteDifferencesOnARandomPose) {
  const PoseSet mesh = sphere_with_examples();
  ShellModel model;
  ASSERT_TRUE(ShellModel::build(mesh, &model).ok());
  check_jacobian(model, testing::jitter(mesh.rest, 0.08, 3), {0.4, -0.3, 1.2}, 1.7, 0.6);
}

TEST(Energy, JacobianMatchesFiniteDifferencesOnTheBar) {
  const PoseSet bar = content::make_bar_pose_set();
  ShellModel model;
  ASSERT_TRUE(ShellModel::build(bar, &model).ok());
  std::vector<double> alpha(bar.examples.size(), 0.25);
  check_jacobian(model, testing::jitter(bar.examples[0], 0.01, 9), alpha, 1.0, 1.0);
}

TEST(Energy, EachResidualRowCarriesNoNetForce) {
  const PoseSet mesh = sphere_with_examples();
  ShellModel model;
  ASSERT_TRUE(ShellModel::build(mesh, &model).ok());
  Eigen::VectorXd r;
  Eigen::SparseMatrix<double> jac;
  shell_residuals(model, testing::jitter(mesh.rest, 0.1, 4), {}, 1.0, 1.0, &r, &jac);
  const Eigen::MatrixXd dense = jac;
  for (Eigen::Index row = 0; row < dense.rows(); ++row) {
    Vec3 sum = Vec3::Zero();
    for (Eigen::Index v = 0; v < model.vertex_count(); ++v) sum += dense.row(row).segment<3>(3 * v).transpose();
    EXPECT_LT(sum.norm(), 1e-9 * (1.0 + dense.row(row).norm())) << "row " << row;
  }
}

// Every kernel set's assembly (the reference scatter, the gathered border
// in portable code and in AVX2) against JᵀJ and Jᵀr formed explicitly.
class DirectAssembly : public ::testing::TestWithParam<detail::KernelIsa> {};

TEST_P(DirectAssembly, EqualsExplicitNormalEquations) {
  const detail::BlockKernels* kernels = detail::find_block_kernels(GetParam());
  if (kernels == nullptr) GTEST_SKIP() << "this CPU does not run the AVX2 kernels";
  const PoseSet mesh = sphere_with_examples();
  ShellModel model;
  ASSERT_TRUE(ShellModel::build(mesh, &model).ok());
  const std::vector<Vec3> x = testing::jitter(mesh.rest, 0.05, 8);
  const std::vector<double> alpha = {0.2, 0.5, -0.1}, alpha_prev = {0.0, 0.4, 0.0};
  const std::int32_t n = model.vertex_count(), k = model.example_count();
  // Fix vertices 0, 5 and 9; soft target on vertex 20.
  std::vector<std::uint8_t> fixed(static_cast<std::size_t>(n), 0);
  fixed[0] = fixed[5] = fixed[9] = 1;
  const std::vector<std::int32_t> soft = {20};
  const std::vector<Vec3> soft_target = {Vec3(0.1, 0.2, 1.3)};
  const std::vector<double> soft_weight = {3.0};
  detail::NormalEquations eq;
  eq.build(model, fixed, soft, true, kernels);
  detail::EnergyParams params;
  params.lambda = 1.3;
  params.mu = 0.7;
  params.rho = 0.01;
  params.alpha_prev = alpha_prev;
  params.soft_targets = soft_target;
  params.soft_weights = soft_weight;
  eq.set_stiffness(params);
  const detail::EnergyBreakdown energy = eq.assemble(x, alpha, params);

  Eigen::VectorXd r;
  Eigen::SparseMatrix<double> jac;
  shell_residuals(model, x, alpha, params.lambda, params.mu, &r, &jac);
  Eigen::MatrixXd j = jac;
  // Append the soft-target and regulariser rows, then keep the free columns.
  const Eigen::Index rows = j.rows();
  j.conservativeResize(rows + 3 + k, Eigen::NoChange);
  r.conservativeResize(rows + 3 + k);
  j.bottomRows(3 + k).setZero();
  j.block(rows, 3 * 20, 3, 3) = std::sqrt(3.0) * Eigen::Matrix3d::Identity();
  r.segment<3>(rows) = std::sqrt(3.0) * (x[20] - soft_target[0]);
  for (std::int32_t i = 0; i < k; ++i) {
    j(rows + 3 + i, 3 * n + i) = std::sqrt(params.rho);
    r[rows + 3 + i] = std::sqrt(params.rho) * (alpha[static_cast<std::size_t>(i)] - alpha_prev[static_cast<std::size_t>(i)]);
  }
  std::vector<Eigen::Index> keep;
  for (std::int32_t v = 0; v < n; ++v)
    if (!fixed[static_cast<std::size_t>(v)]) for (int c = 0; c < 3; ++c) keep.push_back(3 * v + c);
  for (std::int32_t i = 0; i < k; ++i) keep.push_back(3 * n + i);
  Eigen::MatrixXd jf(j.rows(), static_cast<Eigen::Index>(keep.size()));
  for (std::size_t c = 0; c < keep.size(); ++c) jf.col(static_cast<Eigen::Index>(c)) = j.col(keep[c]);
  const Eigen::MatrixXd jtj = jf.transpose() * jf;
  const Eigen::VectorXd jtr = jf.transpose() * r;

  EXPECT_NEAR(energy.total(), r.squaredNorm(), 1e-12 * r.squaredNorm());
  EXPECT_LT((eq.gradient() - jtr).norm(), 1e-10 * jtr.norm());
  Eigen::SparseMatrix<double> scalar;
  Vector<std::int32_t> diag;
  eq.build_scalar_pattern(&scalar, &diag);
  eq.fill_scalar_values(&scalar);
  const Eigen::MatrixXd upper = Eigen::MatrixXd(scalar);
  const Eigen::MatrixXd full = upper.selfadjointView<Eigen::Upper>();
  EXPECT_LT((full - jtj).norm(), 1e-10 * jtj.norm());
  EXPECT_NEAR(eq.evaluate(x, alpha, params).total(), energy.total(), 1e-12 * energy.total());

  // With the placement anchor on (its rows are not in shell_residuals): the
  // same matrix, gradient and energy as the reference set's assembly, and
  // evaluate() the energy assemble() returned.
  params.anchor = 2.0;
  detail::NormalEquations reference;
  reference.build(model, fixed, soft, true, detail::find_block_kernels(detail::KernelIsa::kPortable));
  reference.set_stiffness(params);
  eq.set_stiffness(params);
  const detail::EnergyBreakdown expected = reference.assemble(x, alpha, params);
  const detail::EnergyBreakdown anchored = eq.assemble(x, alpha, params);
  EXPECT_GT(expected.anchor, 0.0);
  EXPECT_NEAR(anchored.anchor, expected.anchor, 1e-12 * expected.anchor);
  EXPECT_NEAR(anchored.total(), expected.total(), 1e-12 * expected.total());
  EXPECT_NEAR(eq.evaluate(x, alpha, params).total(), expected.total(), 1e-12 * expected.total());
  EXPECT_LT((eq.gradient() - reference.gradient()).norm(), 1e-12 * reference.gradient().norm());
  EXPECT_LT((eq.border_cols() - reference.border_cols()).norm(), 1e-12 * reference.border_cols().norm());
  double block_error = 0.0, block_norm = 0.0;
  for (std::size_t b = 0; b < eq.blocks().size(); ++b) {
    block_error += (eq.blocks()[b] - reference.blocks()[b]).squaredNorm();
    block_norm += reference.blocks()[b].squaredNorm();
  }
  EXPECT_LT(std::sqrt(block_error), 1e-12 * std::sqrt(block_norm));
}

INSTANTIATE_TEST_SUITE_P(Energy, DirectAssembly,
                         ::testing::Values(detail::KernelIsa::kPortable, detail::KernelIsa::kPortableGather,
                                           detail::KernelIsa::kAvx2),
                         [](const ::testing::TestParamInfo<detail::KernelIsa>& param_info) {
                           return std::string(param_info.param == detail::KernelIsa::kPortable         ? "reference"
                                              : param_info.param == detail::KernelIsa::kPortableGather ? "portable_gather"
                                                                                                 : "avx2");
                         });

}  // namespace
}  // namespace shellik

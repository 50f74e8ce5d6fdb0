// LinearSolver::kCholmod (runtime/src/solve/cholmod_solver.h) against the
// block Cholesky: the same damped systems solved alike on the bar and on the
// full-resolution lion, the same Gauss–Newton solves, a matrix that is not
// positive definite refused and the next one factored, and the refusal in a
// build without CHOLMOD.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "bar_scenario.h"
#include "alignment.h"
#include "shellik/baker/import.h"
#include "shellik/baker/bake.h"
#include "shellik/content/selection.h"
#include "shellik/content/deformers.h"
#include "solve/block_cholesky.h"
#include "solve/cholmod_solver.h"
#include "solve/normal_equations.h"
#include "test_files.h"
#include "test_meshes.h"

namespace shellik {
namespace {

#define SHELLIK_SKIP_WITHOUT_CHOLMOD()                                                       \
  if (!Solver::has_linear_solver(LinearSolver::kCholmod)) {                                  \
    GTEST_SKIP() << "this build has no CHOLMOD (SHELLIK_WITH_CHOLMOD, libsuitesparse-dev)"; \
  }

// The lion's full-resolution model with its examples registered to the rest
// pose, and its four feet (bench/scenarios.cpp's lion), or false without the data.
struct Lion {
  PoseSet poses;
  ShellModel model;
  std::vector<std::int32_t> feet;
  std::vector<Vec3> targets;  // front feet 10% of the body forward and 5% up
};

bool load_lion(Lion* lion) {
  const std::filesystem::path path = testing::test_data_dir() / "poses" / "sumner_lion_poses.glb";
  if (!testing::note_test_data(path)) return false;
  EXPECT_TRUE(baker::import_pose_set_gltf(path.string(), &lion->poses).ok());
  baker::register_examples_to_rest(&lion->poses);
  EXPECT_TRUE(ShellModel::build(lion->poses, &lion->model).ok());
  const auto feet = content::lowest_vertex_per_quadrant(lion->poses.rest, Vec3::UnitY(), Vec3::UnitZ());
  double z_min = lion->poses.rest.front().z(), z_max = z_min;
  for (const Vec3& p : lion->poses.rest) {
    z_min = std::min(z_min, p.z());
    z_max = std::max(z_max, p.z());
  }
  const Vec3 front(0.0, 0.05 * (z_max - z_min), 0.10 * (z_max - z_min));
  for (std::size_t i = 0; i < feet.size(); ++i) {
    lion->feet.push_back(feet[i]);
    const Vec3 p = lion->poses.rest[static_cast<std::size_t>(feet[i])];
    lion->targets.push_back(i < 2 ? Vec3(p + front) : p);
  }
  return true;
}

// The damped normal equations at a jittered pose, factored by both solvers:
// the step of each for the gradient as right-hand side.
void compare_steps(const ShellModel& model, std::span<const std::int32_t> fixed_vertices, bool border,
                   double damping, double tolerance) {
  std::vector<std::uint8_t> fixed(static_cast<std::size_t>(model.vertex_count()), 0);
  for (std::int32_t v : fixed_vertices) fixed[static_cast<std::size_t>(v)] = 1;
  detail::NormalEquations eq;
  eq.build(model, fixed, {}, border);
  detail::EnergyParams params;
  const std::vector<double> alpha_prev(static_cast<std::size_t>(model.example_count()), 0.0);
  params.alpha_prev = alpha_prev;
  params.rho = 1e-4;
  params.anchor = border ? 10.0 : 0.0;
  eq.set_stiffness(params);
  const std::vector<double> alpha(static_cast<std::size_t>(model.example_count()), 0.2);
  eq.assemble(testing::jitter(std::vector<Vec3>(model.rest_positions().begin(), model.rest_positions().end()),
                              0.01 * model.bbox_diagonal(), 5),
              alpha, params);
  detail::DenseVector shift;
  shift.setZero(eq.unknown_count());
  eq.damping_shift(damping, shift);

  detail::BlockCholesky block;
  block.analyze(eq.pattern(), eq.border_size(), detail::find_block_kernels(detail::KernelIsa::kBest));
  ASSERT_TRUE(block.factorize(eq.blocks(), eq.border_cols(), eq.border_diag(), shift));
  detail::CholmodSolver cholmod;
  ASSERT_TRUE(cholmod.analyze(eq).ok());
  ASSERT_TRUE(cholmod.factorize(eq, shift));
  EXPECT_GT(cholmod.factor_nonzeros(), 0.0);
  EXPECT_GT(cholmod.memory_bytes(), 0u);

  detail::DenseVector a, b, r;
  a = -eq.gradient();
  b = a;
  block.solve(a);
  cholmod.solve(b);
  // The residual of CHOLMOD's solve, and its distance from the block solve.
  r.setZero(eq.unknown_count());
  eq.multiply(shift, b, r);
  r += eq.gradient();
  EXPECT_LT(r.norm(), tolerance * eq.gradient().norm());
  EXPECT_LT((a - b).norm(), tolerance * a.norm()) << "block |x| " << a.norm() << ", cholmod |x| " << b.norm();
}

TEST(Cholmod, SolvesTheBarsSystemsLikeTheBlockCholesky) {
  SHELLIK_SKIP_WITHOUT_CHOLMOD();
  testing::BarScenario bar;
  ASSERT_TRUE(bar.init(true, true).ok());
  std::vector<std::int32_t> fixed = bar.bottom;
  fixed.insert(fixed.end(), bar.top.begin(), bar.top.end());
  compare_steps(bar.model, fixed, true, 1e-8, 1e-9);   // the α border
  compare_steps(bar.model, fixed, false, 1e-8, 1e-9);  // positions only
}

TEST(Cholmod, SolvesTheFullResolutionLionsSystemLikeTheBlockCholesky) {
  SHELLIK_SKIP_WITHOUT_CHOLMOD();
  Lion lion;
  if (!load_lion(&lion)) GTEST_SKIP() << "shared data poses/sumner_lion_poses.glb not found";
  compare_steps(lion.model, lion.feet, true, 1e-8, 1e-7);
}

// Whole solves: the same iterations, energies and poses as the block path.
TEST(Cholmod, GaussNewtonOnTheBarMatchesTheBlockPath) {
  SHELLIK_SKIP_WITHOUT_CHOLMOD();
  testing::BarScenario block, cholmod;
  ASSERT_TRUE(block.init(true, true).ok());
  ASSERT_TRUE(cholmod.init(true, true, LinearSolver::kCholmod).ok());
  const auto targets = block.top_of(content::twist(block.bar.rest, Vec3::Zero(), Vec3::UnitZ(), 0.8, 0.0, 4.0));
  SolveInput input;
  input.handle_targets = targets;
  SolveSettings settings;
  settings.max_iterations = 8;
  const SolveResult a = block.solver->solve(input, settings);
  const SolveResult b = cholmod.solver->solve(input, settings);
  ASSERT_TRUE(a.status.ok() && b.status.ok());
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(b.timings.factorizations, a.timings.factorizations);
  EXPECT_NEAR(a.energy, b.energy, 1e-8 * (1 + a.energy));
  EXPECT_LT(testing::pose_distance(block.solver->positions(), cholmod.solver->positions()).max, 1e-8);
  for (std::size_t i = 0; i < block.solver->alpha().size(); ++i)
    EXPECT_NEAR(block.solver->alpha()[i], cholmod.solver->alpha()[i], 1e-8);
  EXPECT_GT(cholmod.solver->memory_bytes(), 0u);
}

TEST(Cholmod, FullResolutionLionSolveMatchesTheBlockPath) {
  SHELLIK_SKIP_WITHOUT_CHOLMOD();
  Lion lion;
  if (!load_lion(&lion)) GTEST_SKIP() << "shared data poses/sumner_lion_poses.glb not found";
  SolverConfig config;
  config.hard_handles = lion.feet;
  config.solve_alpha = true;
  std::unique_ptr<Solver> block, cholmod;
  ASSERT_TRUE(Solver::create(lion.model, config, &block).ok());
  config.linear_solver = LinearSolver::kCholmod;
  ASSERT_TRUE(Solver::create(lion.model, config, &cholmod).ok());
  SolveInput input;
  input.handle_targets = lion.targets;
  SolveSettings settings;
  settings.max_iterations = 4;
  ASSERT_TRUE(block->reset_to_fitted_blend(lion.targets).ok());
  ASSERT_TRUE(cholmod->reset_to_fitted_blend(lion.targets).ok());
  const SolveResult a = block->solve(input, settings);
  const SolveResult b = cholmod->solve(input, settings);
  ASSERT_TRUE(a.status.ok() && b.status.ok());
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_NEAR(a.energy, b.energy, 1e-6 * a.energy);
  EXPECT_LT(testing::pose_distance(block->positions(), cholmod->positions()).max, 1e-6 * lion.model.bbox_diagonal());
  for (std::size_t i = 0; i < block->alpha().size(); ++i) EXPECT_NEAR(block->alpha()[i], cholmod->alpha()[i], 1e-6);
}

// A matrix that is not positive definite: factorize() says so (the
// Levenberg–Marquardt loop then raises ν), and the next, damped enough,
// factors and solves as if the failure had not been.
TEST(Cholmod, RefusesAnIndefiniteMatrixAndFactorsTheNext) {
  SHELLIK_SKIP_WITHOUT_CHOLMOD();
  testing::BarScenario bar;
  ASSERT_TRUE(bar.init(true, true).ok());
  std::vector<std::uint8_t> fixed(static_cast<std::size_t>(bar.model.vertex_count()), 0);
  for (std::int32_t v : bar.bottom) fixed[static_cast<std::size_t>(v)] = 1;
  detail::NormalEquations eq;
  eq.build(bar.model, fixed, {}, true);
  detail::EnergyParams params;
  const std::vector<double> alpha_prev(static_cast<std::size_t>(bar.model.example_count()), 0.0);
  params.alpha_prev = alpha_prev;
  eq.set_stiffness(params);
  eq.assemble(testing::jitter(std::vector<Vec3>(bar.model.rest_positions().begin(), bar.model.rest_positions().end()),
                              0.01 * bar.model.bbox_diagonal(), 3),
              alpha_prev, params);
  detail::DenseVector shift, good, step, r;
  good.setZero(eq.unknown_count());
  eq.damping_shift(1e-6, good);
  detail::CholmodSolver cholmod;
  ASSERT_TRUE(cholmod.analyze(eq).ok());
  shift = -2.0 * good / 1e-6;  // diag(JᵀJ) − 2 diag(JᵀJ): negative pivots
  EXPECT_FALSE(cholmod.factorize(eq, shift));
  ASSERT_TRUE(cholmod.factorize(eq, good));
  step = -eq.gradient();
  cholmod.solve(step);
  r.setZero(eq.unknown_count());
  eq.multiply(good, step, r);
  r += eq.gradient();
  EXPECT_TRUE(step.allFinite());
  EXPECT_LT(r.norm(), 1e-9 * std::max(1.0, eq.gradient().norm()));
}

TEST(Cholmod, IsRefusedWhereTheBuildHasNone) {
  if (Solver::has_linear_solver(LinearSolver::kCholmod)) GTEST_SKIP() << "this build has CHOLMOD";
  testing::BarScenario bar;
  const Status st = bar.init(true, true, LinearSolver::kCholmod);
  EXPECT_EQ(st.code(), ErrorCode::kInvalidArgument);
  EXPECT_NE(std::string(st.message()).find("CHOLMOD"), std::string::npos) << st.message();
  EXPECT_EQ(bar.solver, nullptr);
}

}  // namespace
}  // namespace shellik

// The three solver modes on one code path, warm starts, the two linear
// solvers, allocation-free solves and the rejection of bad input.
#include <gtest/gtest.h>

#include <string>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <utility>
#include <vector>

#include "alignment.h"
#include "allocation_counter.h"
#include "bar_scenario.h"
#include "shellik/content/deformers.h"
#include "shellik/energy.h"
#include "test_meshes.h"

namespace shellik {
namespace {

using testing::BarScenario;

bool all_finite(std::span<const Vec3> x) {
  for (const Vec3& p : x)
    if (!p.allFinite()) return false;
  return true;
}

TEST(SolverModes, DeformationFollowsARigidMotionOfAllHandlesExactly) {
  // Handles on both ends moved by one rigid motion: the rest shape, moved, has
  // zero energy, and the solver must find it.
  const content::BarParams params;
  PoseSet bar = content::make_bar(params);
  ShellModel model;
  ASSERT_TRUE(ShellModel::build(bar, &model).ok());
  const double half_ring = 0.5 * params.length / (params.rings - 1);
  std::vector<std::int32_t> handles =
      content::vertices_with_axis_coord_below(bar.rest, Vec3::UnitZ(), half_ring);
  for (std::int32_t v : content::vertices_with_axis_coord_above(bar.rest, Vec3::UnitZ(), params.length - half_ring))
    handles.push_back(v);
  SolverConfig config;
  config.hard_handles = handles;
  std::unique_ptr<Solver> solver;
  ASSERT_TRUE(Solver::create(model, config, &solver).ok());
  const auto moved = testing::rigid_transform(bar.rest, Vec3(1, 1, 0), 0.8, Vec3(0.5, -2, 1));
  std::vector<Vec3> targets;
  for (std::int32_t v : handles) targets.push_back(moved[static_cast<std::size_t>(v)]);
  SolveInput input;
  input.handle_targets = targets;
  SolveSettings settings;
  settings.substeps = 4;
  const SolveResult r = solver->solve(input, settings);
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  EXPECT_TRUE(r.converged) << r.iterations << " iterations";
  EXPECT_LT(r.energy, 1e-12) << r.iterations << " iterations, damping " << r.damping;
  EXPECT_LT(testing::pose_distance(solver->positions(), moved).max, 1e-5 * model.bbox_diagonal());
}

TEST(SolverModes, InterpolationReproducesEachExampleUpToARigidMotion) {
  for (const PoseSet& poses : {content::make_bar_pose_set(), content::make_helix_pose_set()}) {
    ShellModel model;
    ASSERT_TRUE(ShellModel::build(poses, &model).ok());
    std::unique_ptr<Solver> solver;
    ASSERT_TRUE(Solver::create(model, {}, &solver).ok());
    for (std::size_t i = 0; i < poses.examples.size(); ++i) {
      solver->reset();
      std::vector<double> alpha(poses.examples.size(), 0.0);
      alpha[i] = 1.0;
      SolveInput input;
      input.alpha = alpha;
      SolveSettings settings;
      settings.substeps = 8;
      const SolveResult r = solver->solve(input, settings);
      ASSERT_TRUE(r.status.ok()) << r.status.message();
      EXPECT_TRUE(r.converged) << poses.names[i];
      const auto d = testing::aligned_pose_distance(solver->positions(), poses.examples[i]);
      EXPECT_LT(d.max, 1e-4 * model.bbox_diagonal()) << poses.names[i] << " energy " << r.energy;
    }
  }
}

TEST(SolverModes, InterpolationAndExtrapolationScaleTheChange) {
  // The 1.3x stretch of the middle half of the bar (2 of its 4 units) blended
  // with α: the bar's length must follow 4 + 0.6 α, for α inside and outside [0, 1].
  const PoseSet poses = content::make_bar_pose_set();
  std::size_t stretch = 0;
  while (poses.names[stretch] != "stretch_1.3") ++stretch;
  ShellModel model;
  ASSERT_TRUE(ShellModel::build(poses, &model).ok());
  std::unique_ptr<Solver> solver;
  ASSERT_TRUE(Solver::create(model, {}, &solver).ok());
  const content::BarParams params;
  const double half_ring = 0.5 * params.length / (params.rings - 1);
  const auto bottom = content::vertices_with_axis_coord_below(poses.rest, Vec3::UnitZ(), half_ring);
  const auto top = content::vertices_with_axis_coord_above(poses.rest, Vec3::UnitZ(), params.length - half_ring);
  for (double a : {0.5, 1.0, 1.5, 2.0, -0.5}) {
    std::vector<double> alpha(poses.examples.size(), 0.0);
    alpha[stretch] = a;
    SolveInput input;
    input.alpha = alpha;
    SolveSettings settings;
    settings.substeps = 4;
    const SolveResult r = solver->solve(input, settings);
    ASSERT_TRUE(r.status.ok());
    EXPECT_TRUE(r.converged);
    const double length = (content::centroid(solver->positions(), top) -
                           content::centroid(solver->positions(), bottom)).norm();
    EXPECT_NEAR(length, params.length + 0.6 * a, 0.005 * params.length) << "alpha " << a;
  }
}

TEST(SolverModes, ExampleDrivenFindsTheExampleFromItsHandles) {
  BarScenario s;
  ASSERT_TRUE(s.init(true, true).ok());
  std::size_t bend = 0;
  while (s.bar.names[bend] != "bend_90") ++bend;
  const auto targets = s.top_of(s.bar.examples[bend]);
  SolveInput input;
  input.handle_targets = targets;
  SolveSettings settings;
  settings.substeps = 10;
  settings.alpha_regularization = 1e-6;
  const SolveResult r = s.solver->solve(input, settings);
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  const auto alpha = s.solver->alpha();
  EXPECT_NEAR(alpha[bend], 1.0, 0.05);
  for (std::size_t i = 0; i < alpha.size(); ++i)
    if (i != bend) {
      EXPECT_LT(std::abs(alpha[i]), 0.05) << s.bar.names[i];
    }
  EXPECT_LT(testing::pose_distance(s.solver->positions(), s.bar.examples[bend]).max,
            0.01 * s.model.bbox_diagonal());
}

// The frame budget's time limit (SolveSettings::time_limit_ms, issue 32):
// once spent, no further warm iteration begins, but the first always runs;
// without it the same solve iterates on; a limit out of range is refused.
TEST(SolverModes, ATimeLimitStopsTheIterationsAfterTheFirst) {
  for (const double limit : {0.0, 1e-9}) {
    BarScenario s;
    ASSERT_TRUE(s.init(true, true).ok());
    std::size_t bend = 0;
    while (s.bar.names[bend] != "bend_90") ++bend;
    const auto targets = s.top_of(s.bar.examples[bend]);
    SolveInput input;
    input.handle_targets = targets;
    SolveSettings settings;
    settings.restart_from_blend = false;  // iterate from rest: many iterations to go
    settings.time_limit_ms = limit;
    const SolveResult r = s.solver->solve(input, settings);
    ASSERT_TRUE(r.status.ok()) << r.status.message();
    if (limit > 0.0) {
      EXPECT_EQ(r.iterations, 1);
      EXPECT_TRUE(r.time_limited);
      EXPECT_FALSE(r.converged);
      EXPECT_LT(r.energy, r.initial_energy);  // the one iteration it made
    } else {
      EXPECT_GT(r.iterations, 3);
      EXPECT_FALSE(r.time_limited);
    }
  }
  BarScenario s;
  ASSERT_TRUE(s.init(true, true).ok());
  const auto before = std::vector<Vec3>(s.solver->positions().begin(), s.solver->positions().end());
  for (const double bad : {-1.0, std::numeric_limits<double>::quiet_NaN(), 2 * SolveSettings::kMaxTimeLimitMs}) {
    SolveSettings settings;
    settings.time_limit_ms = bad;
    SolveInput input;
    const auto targets = s.top_of(s.bar.examples[0]);
    input.handle_targets = targets;
    const SolveResult r = s.solver->solve(input, settings);
    EXPECT_FALSE(r.status.ok()) << bad;
    EXPECT_NE(std::string(r.status.message()).find("time_limit_ms"), std::string::npos) << r.status.message();
  }
  EXPECT_TRUE(std::equal(before.begin(), before.end(), s.solver->positions().begin()));
}

class BlockPaths : public ::testing::TestWithParam<LinearSolver> {};

// Both block paths (AVX2 kernels where the CPU has them, and the portable
// ones) against the simplicial reference.
TEST_P(BlockPaths, AgreeWithSimplicialLDLT) {
  BarScenario fast, reference;
  ASSERT_TRUE(fast.init(true, true, GetParam()).ok());
  ASSERT_TRUE(reference.init(true, true, LinearSolver::kSimplicialLDLT).ok());
  const auto targets = fast.top_of(content::twist(fast.bar.rest, Vec3::Zero(), Vec3::UnitZ(), 0.8, 0.0, 4.0));
  SolveInput input;
  input.handle_targets = targets;
  SolveSettings settings;
  settings.max_iterations = 6;
  const SolveResult a = fast.solver->solve(input, settings);
  const SolveResult b = reference.solver->solve(input, settings);
  ASSERT_TRUE(a.status.ok() && b.status.ok());
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_NEAR(a.energy, b.energy, 1e-8 * (1 + b.energy));
  EXPECT_LT(testing::pose_distance(fast.solver->positions(), reference.solver->positions()).max, 1e-8);
  for (std::size_t i = 0; i < fast.solver->alpha().size(); ++i)
    EXPECT_NEAR(fast.solver->alpha()[i], reference.solver->alpha()[i], 1e-8);
}

INSTANTIATE_TEST_SUITE_P(SolverModes, BlockPaths,
                         ::testing::Values(LinearSolver::kBlockCholesky, LinearSolver::kBlockCholeskyPortable),
                         [](const ::testing::TestParamInfo<LinearSolver>& param_info) {
                           return param_info.param == LinearSolver::kBlockCholesky ? std::string("best_kernels")
                                                                                   : std::string("portable_kernels");
                         });

TEST(SolverModes, RefusesALinearSolverOutsideTheEnum) {
  BarScenario s;
  const Status st = s.init(true, true, static_cast<LinearSolver>(7));
  EXPECT_EQ(st.code(), ErrorCode::kInvalidArgument);
  EXPECT_NE(std::string(st.message()).find("linear solver 7"), std::string::npos) << st.message();
  EXPECT_EQ(s.solver, nullptr);
}

TEST(SolverModes, LaggedFactorizationReachesTheSameAnswerWithFewerFactorizations) {
  BarScenario fresh, lagged;
  ASSERT_TRUE(fresh.init(true, true).ok());
  ASSERT_TRUE(lagged.init(true, true).ok());
  SolveSettings exact, cheap;
  exact.max_iterations = cheap.max_iterations = 100;
  cheap.refactor_interval = 8;
  int fresh_factorizations = 0, lagged_factorizations = 0, cg = 0;
  // Ten frames of a growing twist: both must converge to the same poses.
  for (int frame = 1; frame <= 10; ++frame) {
    const auto targets = fresh.top_of(content::twist(fresh.bar.rest, Vec3::Zero(), Vec3::UnitZ(), 0.08 * frame, 0.0, 4.0));
    SolveInput input;
    input.handle_targets = targets;
    const SolveResult a = fresh.solver->solve(input, exact);
    const SolveResult b = lagged.solver->solve(input, cheap);
    ASSERT_TRUE(a.converged && b.converged) << "frame " << frame;
    fresh_factorizations += a.timings.factorizations;
    lagged_factorizations += b.timings.factorizations;
    cg += b.timings.cg_iterations;
    EXPECT_LT(testing::pose_distance(fresh.solver->positions(), lagged.solver->positions()).max,
              1e-4 * fresh.model.bbox_diagonal()) << "frame " << frame;
  }
  EXPECT_GT(cg, 0);
  EXPECT_LT(2 * lagged_factorizations, fresh_factorizations);
}

TEST(SolverModes, WarmStartNeedsNoWorkForTheSameTargets) {
  BarScenario s;
  ASSERT_TRUE(s.init(false, false).ok());
  auto targets = s.top_of(s.bar.rest);
  for (Vec3& t : targets) t += Vec3(0.4, 0.0, -0.2);
  SolveInput input;
  input.handle_targets = targets;
  SolveSettings settings;
  settings.substeps = 3;
  const SolveResult first = s.solver->solve(input, settings);
  ASSERT_TRUE(first.converged);
  settings.substeps = 1;
  const SolveResult again = s.solver->solve(input, settings);
  EXPECT_TRUE(again.converged);
  EXPECT_LE(again.iterations, 1);
  EXPECT_NEAR(again.energy, first.energy, 1e-6 * first.energy);
  // reset() returns to rest.
  s.solver->reset();
  EXPECT_EQ(testing::pose_distance(s.solver->positions(), s.bar.rest).max, 0.0);
}

// SolveSettings::predict_motion: while the handles keep moving, a frame
// starts where the mesh would be if it kept moving, far lower than the last
// solution and never higher; after a stop or a reversal it starts at the last
// solution itself; reset() forgets the motion; with the prediction off (the
// default) the start is always the last solution.
TEST(SolverModes, MotionPredictionFollowsSteadyMotionOnlyAndResetForgetsIt) {
  BarScenario a, b;
  ASSERT_TRUE(a.init(false, false).ok());
  ASSERT_TRUE(b.init(false, false).ok());
  const auto rest_top = a.top_of(a.bar.rest);
  auto targets_at = [&](double t) {
    auto out = rest_top;
    for (Vec3& p : out) p += t * Vec3(0.06, 0.0, -0.01);
    return out;
  };
  // The energy of the last solution with the handles moved to `targets`:
  // where a solve without prediction starts.
  auto plain_start = [&](const BarScenario& s, const std::vector<Vec3>& targets) {
    std::vector<Vec3> x(s.solver->positions().begin(), s.solver->positions().end());
    for (std::size_t h = 0; h < s.top.size(); ++h) x[static_cast<std::size_t>(s.top[h])] = targets[h];
    return shell_energy(s.model, x, {}).total();
  };
  SolveSettings frame = frame_settings(1);
  frame.predict_motion = true;
  const SolveSettings no_prediction = frame_settings(1);
  EXPECT_FALSE(no_prediction.predict_motion);
  // Solves s at the targets of time t; returns (start energy, plain start energy).
  auto solve_at = [&](BarScenario& s, const SolveSettings& settings, double t) {
    const auto targets = targets_at(t);
    SolveInput input;
    input.handle_targets = targets;
    const double plain = plain_start(s, targets);
    const SolveResult r = s.solver->solve(input, settings);
    EXPECT_TRUE(r.status.ok());
    return std::make_pair(r.initial_energy, plain);
  };
  auto solve_a = [&](double t) { return solve_at(a, frame, t); };
  int lower = 0;
  for (int k = 1; k <= 8; ++k) {
    const auto [start, plain] = solve_a(k);
    EXPECT_LE(start, plain * (1.0 + 1e-12)) << "frame " << k;
    if (k == 1) {
      EXPECT_NEAR(start, plain, 1e-12 * plain);  // no motion yet to continue
    }
    if (k >= 2 && start < 0.5 * plain) ++lower;
    const auto [start_b, plain_b] = solve_at(b, no_prediction, k);
    EXPECT_NEAR(start_b, plain_b, 1e-12 * plain_b) << "frame " << k;
  }
  EXPECT_EQ(lower, 7);  // from the second frame on
  // A stop, a move after the stop, and a reversal: nothing to continue.
  for (double t : {8.0, 9.0, 8.0}) {
    const auto [start, plain] = solve_a(t);
    EXPECT_NEAR(start, plain, 1e-12 * std::max(plain, 1e-30)) << "t = " << t;
  }
  // After reset() both solvers start from rest with no motion to predict:
  // the same targets give the same result, bit for bit.
  a.solver->reset();
  b.solver->reset();
  const auto targets = targets_at(3);
  SolveInput input;
  input.handle_targets = targets;
  const SolveResult ra = a.solver->solve(input, frame);
  const SolveResult rb = b.solver->solve(input, frame);
  EXPECT_EQ(ra.initial_energy, rb.initial_energy);
  EXPECT_EQ(testing::pose_distance(a.solver->positions(), b.solver->positions()).max, 0.0);
}

TEST(SolverModes, SolveDoesNotAllocate) {
  BarScenario s;
  ASSERT_TRUE(s.init(true, true).ok());
  auto targets = s.top_of(s.bar.rest);
  for (Vec3& t : targets) t += Vec3(0.3, 0.1, 0.0);
  SolveInput input;
  input.handle_targets = targets;
  SolveSettings settings;
  settings.max_iterations = 3;
  s.solver->solve(input, settings);  // first call may touch lazily sized Eigen state
  for (Vec3& t : targets) t += Vec3(0.05, 0.0, 0.0);
  long allocations = 0;
  SolveResult r;
  {
    testing::AllocationCounter counter;
    r = s.solver->solve(input, settings);
    allocations = counter.count();
  }
  ASSERT_TRUE(r.status.ok());
  EXPECT_EQ(allocations, 0);
  // The lagged path (CG on an older factor) allocates nothing either.
  settings.refactor_interval = 8;
  for (Vec3& t : targets) t += Vec3(0.05, 0.0, 0.0);
  {
    testing::AllocationCounter counter;
    r = s.solver->solve(input, settings);
    allocations = counter.count();
  }
  ASSERT_TRUE(r.status.ok());
  EXPECT_GT(r.timings.cg_iterations, 0);
  EXPECT_EQ(allocations, 0);
  // Nor does the motion prediction (the handles keep moving the same way; the
  // first solve with it on only records the motion, the second predicts).
  settings.refactor_interval = 1;
  settings.predict_motion = true;
  for (Vec3& t : targets) t += Vec3(0.05, 0.0, 0.0);
  s.solver->solve(input, settings);
  for (Vec3& t : targets) t += Vec3(0.05, 0.0, 0.0);
  {
    testing::AllocationCounter counter;
    r = s.solver->solve(input, settings);
    allocations = counter.count();
  }
  ASSERT_TRUE(r.status.ok());
  EXPECT_EQ(allocations, 0);
}

TEST(SolverModes, PaintedStiffnessMakesARegionDeformLess) {
  // Local stiffness control: the lower half of the bar painted 20x stiffer
  // takes much less of a sideways pull than the upper half.
  const content::BarParams params;
  const PoseSet bar = content::make_bar(params);
  const double half_ring = 0.5 * params.length / (params.rings - 1);
  const auto bottom = content::vertices_with_axis_coord_below(bar.rest, Vec3::UnitZ(), half_ring);
  const auto top = content::vertices_with_axis_coord_above(bar.rest, Vec3::UnitZ(), params.length - half_ring);
  auto mean_strain = [&](const ShellModel& model, std::span<const Vec3> x, bool lower) {
    double sum = 0;
    int count = 0;
    for (std::int32_t e = 0; e < model.edge_count(); ++e) {
      const EdgeStencil& st = model.topology().edges()[static_cast<std::size_t>(e)];
      const double z = 0.5 * (bar.rest[static_cast<std::size_t>(st.p1)].z() + bar.rest[static_cast<std::size_t>(st.p2)].z());
      if ((z < 0.5 * params.length) != lower) continue;
      const double l = (x[static_cast<std::size_t>(st.p2)] - x[static_cast<std::size_t>(st.p1)]).norm();
      sum += std::abs(l / model.rest_length()[static_cast<std::size_t>(e)] - 1.0);
      ++count;
    }
    return sum / count;
  };
  std::vector<double> ratio;
  for (bool painted : {false, true}) {
    std::vector<double> stiffness(bar.rest.size(), 1.0);
    if (painted)
      for (std::size_t v = 0; v < bar.rest.size(); ++v)
        if (bar.rest[v].z() < 0.5 * params.length) stiffness[v] = 20.0;
    ShellModelDesc desc;
    desc.rest = bar.rest;
    desc.triangles = bar.triangles;
    desc.vertex_stiffness = stiffness;
    ShellModel model;
    ASSERT_TRUE(ShellModel::build(desc, &model).ok());
    SolverConfig config;
    config.frozen = bottom;
    config.hard_handles = top;
    std::unique_ptr<Solver> solver;
    ASSERT_TRUE(Solver::create(model, config, &solver).ok());
    std::vector<Vec3> targets;
    for (std::int32_t v : top) targets.push_back(bar.rest[static_cast<std::size_t>(v)] + Vec3(1.0, 0.0, 0.0));
    SolveInput input;
    input.handle_targets = targets;
    SolveSettings settings;
    settings.substeps = 4;
    ASSERT_TRUE(solver->solve(input, settings).converged);
    ratio.push_back(mean_strain(model, solver->positions(), true) / mean_strain(model, solver->positions(), false));
  }
  std::cout << "lower/upper mean strain: uniform " << ratio[0] << ", lower half 20x stiffer " << ratio[1] << "\n";
  EXPECT_LT(ratio[1], 0.5 * ratio[0]);
}

TEST(SolverModes, AlphaRegularizerHoldsTheWeightsBack) {
  // The same handle move with a larger ρ leaves α closer to its previous value.
  std::vector<double> moved;
  for (double rho : {1e-6, 100.0}) {
    BarScenario s;
    ASSERT_TRUE(s.init(true, true).ok());
    std::size_t bend = 0;
    while (s.bar.names[bend] != "bend_90") ++bend;
    const auto targets = s.top_of(s.bar.examples[bend]);
    SolveInput input;
    input.handle_targets = targets;
    SolveSettings settings;
    settings.substeps = 10;
    settings.alpha_regularization = rho;
    // ρ alone: the fitted blend's restart (and the shadow, which starts from
    // that blend) would jump straight to the example these targets came
    // from, and the anchor would pull α there too.
    settings.restart_from_blend = false;
    settings.shadow_interval = 0;
    settings.placement_anchor = 0.0;
    ASSERT_TRUE(s.solver->solve(input, settings).status.ok());
    double norm = 0;
    for (double a : s.solver->alpha()) norm += a * a;
    moved.push_back(std::sqrt(norm));
  }
  std::cout << "|α| after the move: ρ = 1e-6 " << moved[0] << ", ρ = 100 " << moved[1] << "\n";
  EXPECT_LT(moved[1], 0.9 * moved[0]);
}

TEST(SolverBadInput, RejectsNonFiniteTargetsAndKeepsItsState) {
  BarScenario s;
  ASSERT_TRUE(s.init(true, true).ok());
  const std::vector<Vec3> before(s.solver->positions().begin(), s.solver->positions().end());
  auto targets = s.top_of(s.bar.rest);
  targets[3].y() = std::numeric_limits<double>::quiet_NaN();
  SolveInput input;
  input.handle_targets = targets;
  SolveResult r = s.solver->solve(input);
  EXPECT_EQ(r.status.code(), ErrorCode::kNonFiniteInput);
  EXPECT_NE(std::string(r.status.message()).find("handle target 3"), std::string::npos);
  EXPECT_EQ(testing::pose_distance(s.solver->positions(), before).max, 0.0);

  targets[3] = s.bar.rest[static_cast<std::size_t>(s.top[3])];
  std::vector<double> alpha(s.bar.examples.size(), 0.0);
  alpha[1] = std::numeric_limits<double>::infinity();
  input.alpha = alpha;
  EXPECT_EQ(s.solver->solve(input).status.code(), ErrorCode::kNonFiniteInput);
  input.alpha = {};
  input.handle_targets = std::span<const Vec3>(targets).first(3);
  EXPECT_EQ(s.solver->solve(input).status.code(), ErrorCode::kInvalidArgument);
  input.handle_targets = targets;
  SolveSettings bad;
  bad.stretch_stiffness = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(s.solver->solve(input, bad).status.code(), ErrorCode::kNonFiniteInput);
  bad = {};
  bad.substeps = 0;
  EXPECT_EQ(s.solver->solve(input, bad).status.code(), ErrorCode::kInvalidArgument);
  bad = {};
  bad.refactor_interval = 0;
  EXPECT_EQ(s.solver->solve(input, bad).status.code(), ErrorCode::kInvalidArgument);
  bad = {};
  bad.max_step_expansions = -1;
  EXPECT_EQ(s.solver->solve(input, bad).status.code(), ErrorCode::kInvalidArgument);
}

TEST(SolverBadInput, RejectsBadConfigurations) {
  const PoseSet bar = content::make_bar();
  ShellModel model;
  ASSERT_TRUE(ShellModel::build(bar, &model).ok());
  std::unique_ptr<Solver> solver;
  std::vector<std::int32_t> handles = {0, 5, 100000};
  SolverConfig config;
  config.hard_handles = handles;
  Status st = Solver::create(model, config, &solver);
  EXPECT_EQ(st.code(), ErrorCode::kIndexOutOfRange);
  EXPECT_NE(std::string(st.message()).find("100000"), std::string::npos);
  handles = {0, 5};
  std::vector<std::int32_t> frozen = {5};
  config.hard_handles = handles;
  config.frozen = frozen;
  EXPECT_EQ(Solver::create(model, config, &solver).code(), ErrorCode::kInvalidArgument);
  config = {};
  config.solve_alpha = true;  // the plain bar has no examples
  EXPECT_EQ(Solver::create(model, config, &solver).code(), ErrorCode::kInvalidArgument);
  ShellModel empty;
  EXPECT_EQ(Solver::create(empty, {}, &solver).code(), ErrorCode::kEmptyMesh);
}

TEST(SolverBadInput, UnreachableTargetGivesAFiniteStretchedResult) {
  BarScenario s;
  ASSERT_TRUE(s.init(true, true).ok());
  auto targets = s.top_of(s.bar.rest);
  for (Vec3& t : targets) t += Vec3(0.0, 0.0, 1000.0);  // 250 bar lengths away
  SolveInput input;
  input.handle_targets = targets;
  SolveSettings settings;
  settings.max_iterations = 30;
  const SolveResult r = s.solver->solve(input, settings);
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  EXPECT_TRUE(all_finite(s.solver->positions()));
  for (double a : s.solver->alpha()) EXPECT_TRUE(std::isfinite(a));
  EXPECT_TRUE(std::isfinite(r.energy));
  EXPECT_GT(r.energy, 1.0);        // the shell is badly stretched, and says so
  EXPECT_EQ(r.max_handle_error, 0.0);  // hard handles are met by construction
}

TEST(SolverSoftTargets, PullWithTheirWeightAndLetGoAtZero) {
  const content::BarParams params;
  PoseSet bar = content::make_bar(params);
  ShellModel model;
  ASSERT_TRUE(ShellModel::build(bar, &model).ok());
  const double half_ring = 0.5 * params.length / (params.rings - 1);
  const auto bottom = content::vertices_with_axis_coord_below(bar.rest, Vec3::UnitZ(), half_ring);
  const auto top = content::vertices_with_axis_coord_above(bar.rest, Vec3::UnitZ(), params.length - half_ring);
  const std::vector<std::int32_t> soft = {top[0]};
  SolverConfig config;
  config.frozen = bottom;
  config.soft_handles = soft;
  std::unique_ptr<Solver> solver;
  ASSERT_TRUE(Solver::create(model, config, &solver).ok());
  const std::vector<Vec3> target = {bar.rest[static_cast<std::size_t>(top[0])] + Vec3(0.5, 0, 0)};
  double previous_error = 1e9;
  for (double w : {0.01, 1.0, 100.0}) {
    solver->reset();
    const std::vector<double> weight = {w};
    SolveInput input;
    input.soft_targets = target;
    input.soft_weights = weight;
    const SolveResult r = solver->solve(input);
    ASSERT_TRUE(r.status.ok());
    EXPECT_LT(r.max_handle_error, previous_error) << "weight " << w;
    previous_error = r.max_handle_error;
  }
  EXPECT_LT(previous_error, 0.05);
  // Weight zero: the bar springs back to rest.
  const std::vector<double> zero = {0.0};
  SolveInput input;
  input.soft_targets = target;
  input.soft_weights = zero;
  const SolveResult r = solver->solve(input);
  EXPECT_LT(r.energy, 1e-12);
  EXPECT_LT(testing::pose_distance(solver->positions(), bar.rest).max, 1e-4);
}

}  // namespace
}  // namespace shellik

// Regions (issue 31): the examples mixed per region. The checks a region
// table must pass, the regional energy's analytic derivatives against finite
// differences (gradient everywhere, the Gauss–Newton matrix at a zero-residual
// pose), the global energy as the point where all regions agree, and the
// solver: allocation-free frames, examples reached exactly, one region bit for
// bit the global solve.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "shellik/content/deformers.h"
#include "shellik/shell_model.h"
#include "shellik/solver.h"
#include "solve/normal_equations.h"
#include "support/allocation_counter.h"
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

// Three regions along x with blended borders: region 0 left, 2 right, 1 between.
struct RegionTable {
  std::vector<std::uint32_t> offsets{0};
  std::vector<RegionWeight> weights;
  std::vector<VertexPair> adjacency{{0, 1}, {1, 2}};
  ShellRegionsDesc desc() const {
    ShellRegionsDesc d;
    d.region_count = 3;
    d.vertex_offsets = offsets;
    d.weights = weights;
    d.adjacency = adjacency;
    return d;
  }
};

RegionTable three_bands(const ShellModel& model) {
  RegionTable t;
  for (const Vec3& p : model.rest_positions()) {
    const double x = p.x();
    const double left = std::clamp((-x - 0.1) / 0.4, 0.0, 1.0), right = std::clamp((x - 0.1) / 0.4, 0.0, 1.0);
    const double middle = 1.0 - left - right;
    if (left > 0) t.weights.push_back({0, left});
    if (middle > 0) t.weights.push_back({1, middle});
    if (right > 0) t.weights.push_back({2, right});
    t.offsets.push_back(static_cast<std::uint32_t>(t.weights.size()));
  }
  return t;
}

ShellModel regional_model() {
  ShellModel model;
  EXPECT_TRUE(ShellModel::build(sphere_with_examples(), &model).ok());
  const RegionTable t = three_bands(model);
  const Status s = model.set_regions(t.desc());
  EXPECT_TRUE(s.ok()) << s.message();
  return model;
}

TEST(Regions, TheTablesChecksNameTheVertexOrThePair) {
  ShellModel model;
  ASSERT_TRUE(ShellModel::build(sphere_with_examples(), &model).ok());
  const RegionTable good = three_bands(model);
  auto refused = [&](RegionTable t, const std::string& words) {
    ShellModel copy = model;
    const Status s = copy.set_regions(t.desc());
    EXPECT_EQ(s.code(), ErrorCode::kCorruptAsset) << words;
    EXPECT_NE(std::string(s.message()).find(words), std::string::npos) << s.message();
    EXPECT_EQ(copy.region_count(), 1);  // nothing installed
  };
  RegionTable t = good;
  t.weights[0].weight = 0.5;  // vertex 0's weights no longer sum to 1
  refused(t, "vertex 0");
  t = good;
  t.weights[3].region = 7;
  refused(t, "region 7 of 3");
  t = good;
  t.weights[2].weight = std::nan("");
  refused(t, "vertex 2");
  t = good;
  t.adjacency = {{1, 2}, {0, 1}};
  refused(t, "adjacency pair 1");
  t = good;
  t.offsets.pop_back();
  refused(t, "per-vertex table");
  ShellModel ok = model;
  EXPECT_TRUE(ok.set_regions(good.desc()).ok());
  EXPECT_EQ(ok.region_count(), 3);
  EXPECT_EQ(ok.weight_count(), 9);
  double area = 0;
  for (double a : ok.region_area()) area += a;
  EXPECT_NEAR(area, 1.0, 1e-12);
}

struct Problem {
  ShellModel model;
  std::vector<std::uint8_t> fixed;
  std::vector<std::int32_t> soft{20};
  std::vector<Vec3> soft_target{Vec3(0.1, 0.2, 1.3)};
  std::vector<double> soft_weight{3.0};
  std::vector<double> alpha_prev;
  detail::EnergyParams params;
  detail::NormalEquations eq;

  Problem() : model(regional_model()) {
    fixed.assign(static_cast<std::size_t>(model.vertex_count()), 0);
    fixed[0] = fixed[5] = fixed[9] = 1;
    alpha_prev.assign(static_cast<std::size_t>(model.weight_count()), 0.05);
    eq.build(model, fixed, soft, true);
    params.lambda = 1.3;
    params.mu = 0.7;
    params.rho = 0.01;
    params.anchor = 2.0;
    params.region_smoothness = 0.3;
    params.region_prior = 0.2;
    params.alpha_prev = alpha_prev;
    params.soft_targets = soft_target;
    params.soft_weights = soft_weight;
    eq.set_stiffness(params);
  }
};

TEST(Regions, GradientMatchesFiniteDifferencesInPositionsAndRegionWeights) {
  Problem p;
  const ShellModel& m = p.model;
  const std::vector<Vec3> rest(m.rest_positions().begin(), m.rest_positions().end());
  const std::vector<Vec3> x = testing::jitter(rest, 0.05, 8);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.5, 0.8);
  std::vector<double> a(static_cast<std::size_t>(m.weight_count()));
  for (double& w : a) w = u(rng);
  const detail::EnergyBreakdown assembled = p.eq.assemble(x, a, p.params);
  const detail::EnergyBreakdown evaluated = p.eq.evaluate(x, a, p.params);
  EXPECT_NEAR(assembled.total(), evaluated.total(), 1e-12 * evaluated.total());
  EXPECT_GT(evaluated.regions, 0.0);
  // E = Σ r², so Jᵀr is half the energy's gradient.
  const double h = 1e-6;
  const auto grad = p.eq.gradient();
  const auto free_index = p.eq.free_index();
  double worst = 0, scale = 0;
  for (std::int32_t v = 0; v < m.vertex_count(); ++v) {
    const std::int32_t f = free_index[static_cast<std::size_t>(v)];
    if (f < 0) continue;
    for (int c = 0; c < 3; ++c) {
      std::vector<Vec3> xp = x, xm = x;
      xp[static_cast<std::size_t>(v)][c] += h;
      xm[static_cast<std::size_t>(v)][c] -= h;
      const double fd = (p.eq.evaluate(xp, a, p.params).total() - p.eq.evaluate(xm, a, p.params).total()) / (4 * h);
      worst = std::max(worst, std::abs(fd - grad[3 * f + c]));
      scale = std::max(scale, std::abs(fd));
    }
  }
  const Eigen::Index nx = p.eq.unknown_count() - p.eq.border_size();
  for (std::size_t i = 0; i < a.size(); ++i) {
    std::vector<double> ap = a, am = a;
    ap[i] += h;
    am[i] -= h;
    const double fd = (p.eq.evaluate(x, ap, p.params).total() - p.eq.evaluate(x, am, p.params).total()) / (4 * h);
    worst = std::max(worst, std::abs(fd - grad[nx + static_cast<Eigen::Index>(i)]));
    scale = std::max(scale, std::abs(fd));
  }
  EXPECT_LT(worst, 1e-6 * scale) << "largest gradient entry " << scale;
}

TEST(Regions, GaussNewtonMatrixMatchesTheEnergysCurvatureAtAnExample) {
  // At example 1 with every region at e_1 (and the regulariser centred
  // there), every residual is zero, so E(z + εv) = ε² vᵀ JᵀJ v + O(ε³):
  // a check of every block of the assembled matrix, the border included.
  Problem p;
  const ShellModel& m = p.model;
  const auto k = static_cast<std::size_t>(m.example_count());
  std::vector<double> a(static_cast<std::size_t>(m.weight_count()), 0.0);
  for (std::int32_t r = 0; r < m.region_count(); ++r) a[static_cast<std::size_t>(r) * k + 1] = 1.0;
  p.alpha_prev = a;
  p.params.alpha_prev = p.alpha_prev;
  p.soft_weight = {0.0};
  const auto e1 = m.example_positions(1);
  const std::vector<Vec3> x(e1.begin(), e1.end());
  const detail::EnergyBreakdown e = p.eq.assemble(x, a, p.params);
  ASSERT_LT(e.total(), 1e-12);
  std::mt19937 rng(11);
  std::normal_distribution<double> g;
  const Eigen::Index n = p.eq.unknown_count();
  for (int trial = 0; trial < 4; ++trial) {
    Eigen::VectorXd v(n);
    for (Eigen::Index i = 0; i < n; ++i) v[i] = g(rng);
    Eigen::VectorXd jtjv(n);
    p.eq.multiply(Eigen::VectorXd::Zero(n), v, jtjv);
    const double quadratic = v.dot(jtjv);
    const double eps = 1e-5;
    Vector<Vec3> xp(x.size()), xm(x.size());
    Vector<double> ap(a.size()), am(a.size());
    p.eq.apply_step(v, eps, x, a, &xp, &ap);
    p.eq.apply_step(v, -eps, x, a, &xm, &am);
    const double curvature = (p.eq.evaluate(xp, ap, p.params).total() + p.eq.evaluate(xm, am, p.params).total()) /
                             (2 * eps * eps);
    EXPECT_NEAR(curvature, quadratic, 1e-4 * quadratic) << "trial " << trial;
  }
}

TEST(Regions, RegionsThatAgreeAreTheGlobalEnergy) {
  Problem p;
  ShellModel global;
  ASSERT_TRUE(ShellModel::build(sphere_with_examples(), &global).ok());
  detail::NormalEquations plain;
  plain.build(global, p.fixed, p.soft, true);
  const std::vector<double> alpha = {0.3, -0.2, 0.6}, alpha_prev = {0.05, 0.05, 0.05};
  detail::EnergyParams params = p.params;
  params.alpha_prev = alpha_prev;
  plain.set_stiffness(params);
  std::vector<double> a;
  for (std::int32_t r = 0; r < p.model.region_count(); ++r) a.insert(a.end(), alpha.begin(), alpha.end());
  const std::vector<Vec3> x = testing::jitter(std::vector<Vec3>(global.rest_positions().begin(), global.rest_positions().end()), 0.05, 4);
  const detail::EnergyBreakdown eg = plain.assemble(x, alpha, params);
  const detail::EnergyBreakdown er = p.eq.assemble(x, a, p.params);
  EXPECT_NEAR(er.stretch, eg.stretch, 1e-12 * eg.stretch);
  EXPECT_NEAR(er.bend, eg.bend, 1e-12 * eg.bend);
  EXPECT_NEAR(er.anchor, eg.anchor, 1e-12 * eg.anchor);
  EXPECT_NEAR(er.regions, 0.0, 1e-10);  // rounding: Aᵀ Q A with Q's rows summing to 0
  // The regulariser counts every region: R times the global one.
  EXPECT_NEAR(er.regularizer, 3.0 * eg.regularizer, 1e-12);
  // Positions: the same gradient; α: the regions' gradients sum to the global one.
  const Eigen::Index nx = plain.unknown_count() - plain.border_size();
  EXPECT_LT((p.eq.gradient().head(nx) - plain.gradient().head(nx)).norm(), 1e-10 * plain.gradient().head(nx).norm());
  for (std::size_t i = 0; i < alpha.size(); ++i) {
    double sum = 0.0;
    for (std::int32_t r = 0; r < 3; ++r) sum += p.eq.gradient()[nx + r * 3 + static_cast<Eigen::Index>(i)];
    // The regulariser's share differs (one term per region): take it out.
    sum -= 3.0 * params.rho * (alpha[i] - alpha_prev[i]);
    const double global_part = plain.gradient()[nx + static_cast<Eigen::Index>(i)] - params.rho * (alpha[i] - alpha_prev[i]);
    EXPECT_NEAR(sum, global_part, 1e-9 * (1.0 + std::abs(global_part))) << "example " << i;
  }
}

std::vector<Vec3> handle_targets(const ShellModel& m, std::span<const std::int32_t> handles, std::int32_t example) {
  std::vector<Vec3> t;
  for (std::int32_t v : handles) t.push_back(m.example_positions(example)[static_cast<std::size_t>(v)]);
  return t;
}

TEST(Regions, TheSolverReachesEachExampleAtItsHandlesWithEveryRegionOnIt) {
  const ShellModel model = regional_model();
  const std::vector<std::int32_t> handles = {0, 40, 80, 120};
  SolverConfig config;
  config.hard_handles = handles;
  config.solve_alpha = true;
  std::unique_ptr<Solver> solver;
  ASSERT_TRUE(Solver::create(model, config, &solver).ok());
  EXPECT_EQ(solver->region_alpha().size(), 9u);
  EXPECT_EQ(solver->alpha().size(), 3u);
  for (std::int32_t i = 0; i < model.example_count(); ++i) {
    const auto targets = handle_targets(model, handles, i);
    SolveInput input;
    input.handle_targets = targets;
    SolveSettings settings;
    settings.max_iterations = 30;
    const SolveResult r = solver->solve(input, settings);
    ASSERT_TRUE(r.status.ok()) << r.status.message();
    double worst = 0;
    for (std::size_t v = 0; v < model.rest_positions().size(); ++v)
      worst = std::max(worst, (solver->positions()[v] - model.example_positions(i)[v]).norm());
    EXPECT_LT(worst, 1e-6) << "example " << i;
    for (std::size_t w = 0; w < solver->region_alpha().size(); ++w)
      EXPECT_NEAR(solver->region_alpha()[w], w % 3 == static_cast<std::size_t>(i) ? 1.0 : 0.0, 1e-6);
    EXPECT_NEAR(solver->alpha()[static_cast<std::size_t>(i)], 1.0, 1e-6);
  }
}

TEST(Regions, RegionsMoveApartWhereTheHandlesAskAndFramesAllocateNothing) {
  // The truth: the left band stretched as example 2, the right band at
  // rest (the shell solved with those region weights fixed). From a few
  // handles on both sides the regional solve finds the bands apart, and
  // lands nearer the truth than the global solve; frames after the first
  // allocate nothing.
  const ShellModel model = regional_model();
  ShellModel global;
  ASSERT_TRUE(ShellModel::build(sphere_with_examples(), &global).ok());
  std::vector<std::int32_t> handles;
  for (std::int32_t v = 0; v < model.vertex_count(); v += 9) handles.push_back(v);
  std::vector<Vec3> truth;
  {
    SolverConfig config;
    config.hard_handles = {};
    std::unique_ptr<Solver> fixed;
    ASSERT_TRUE(Solver::create(model, config, &fixed).ok());
    const std::vector<double> a = {0, 0, 1, 0, 0, 0.5, 0, 0, 0};
    ASSERT_TRUE(fixed->reset_to_blend(a).ok());
    SolveInput input;
    input.alpha = a;
    SolveSettings settings;
    settings.max_iterations = 50;
    ASSERT_TRUE(fixed->solve(input, settings).status.ok());
    truth.assign(fixed->positions().begin(), fixed->positions().end());
  }
  std::vector<Vec3> targets;
  for (std::int32_t v : handles) targets.push_back(truth[static_cast<std::size_t>(v)]);
  SolverConfig config;
  config.hard_handles = handles;
  config.solve_alpha = true;
  std::unique_ptr<Solver> regional, plain;
  ASSERT_TRUE(Solver::create(model, config, &regional).ok());
  ASSERT_TRUE(Solver::create(global, config, &plain).ok());
  SolveInput input;
  input.handle_targets = targets;
  SolveSettings settings;
  settings.max_iterations = 40;
  // Weak region terms: this test is about what the regions can express.
  settings.region_prior = settings.region_smoothness = 1e-3;
  ASSERT_TRUE(regional->solve(input, settings).status.ok());
  ASSERT_TRUE(plain->solve(input, settings).status.ok());
  const auto a = regional->region_alpha();
  EXPECT_GT(a[0 * 3 + 2] - a[2 * 3 + 2], 0.3) << a[2] << " " << a[8];
  auto distance = [&](const Solver& s) {
    double sum = 0;
    for (std::size_t v = 0; v < truth.size(); ++v) sum += (s.positions()[v] - truth[v]).norm();
    return sum / static_cast<double>(truth.size());
  };
  EXPECT_LT(distance(*regional), 0.7 * distance(*plain));
  testing::AllocationCounter counter;
  for (int frame = 0; frame < 5; ++frame) {
    for (Vec3& t : targets) t.y() += 0.002;
    ASSERT_TRUE(regional->solve(input, frame_settings()).status.ok());
  }
  EXPECT_EQ(counter.count(), 0);
}

TEST(Regions, OneRegionIsTheGlobalSolveBitForBit) {
  ShellModel plain, one;
  ASSERT_TRUE(ShellModel::build(sphere_with_examples(), &plain).ok());
  one = plain;
  RegionTable t;
  for (std::int32_t v = 0; v < one.vertex_count(); ++v) {
    t.weights.push_back({0, 1.0});
    t.offsets.push_back(static_cast<std::uint32_t>(t.weights.size()));
  }
  t.adjacency.clear();
  ShellRegionsDesc d = t.desc();
  d.region_count = 1;
  ASSERT_TRUE(one.set_regions(d).ok());
  const std::vector<std::int32_t> handles = {0, 40, 80, 120};
  SolverConfig config;
  config.hard_handles = handles;
  config.solve_alpha = true;
  std::unique_ptr<Solver> a, b;
  ASSERT_TRUE(Solver::create(plain, config, &a).ok());
  ASSERT_TRUE(Solver::create(one, config, &b).ok());
  for (int frame = 0; frame < 6; ++frame) {
    auto targets = handle_targets(plain, handles, frame % 3);
    for (Vec3& p : targets) p *= 1.0 + 0.01 * frame;
    SolveInput input;
    input.handle_targets = targets;
    const SolveResult ra = a->solve(input, frame_settings()), rb = b->solve(input, frame_settings());
    ASSERT_EQ(ra.energy, rb.energy);
    for (std::size_t v = 0; v < plain.rest_positions().size(); ++v) ASSERT_EQ(a->positions()[v], b->positions()[v]);
    for (std::size_t i = 0; i < 3; ++i) ASSERT_EQ(a->alpha()[i], b->alpha()[i]);
  }
}

}  // namespace
}  // namespace shellik

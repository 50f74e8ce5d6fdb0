// The dynamic mode (SolveSettings::dynamics, issue 25): each solve one
// implicit-Euler step of the shell. Off is bit for bit the quasi-static
// solve; bad settings are refused before anything changes; rest stays rest;
// a cantilevered bar released from a bend swings at the period the
// linearised shell predicts, and with damping its swing decays.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/SparseCore>

#include "shellik/content/shapes.h"
#include "shellik/shell_model.h"
#include "shellik/solver.h"
#include "solve/normal_equations.h"

namespace shellik {
namespace {

constexpr int kSegments = 8;
constexpr int kRings = 17;

// A bar of 136 vertices along z, clamped at its z = 0 rim (hard handles at
// rest); the tip rim may carry soft targets (the bend before the release).
struct Cantilever {
  ShellModel model;
  std::vector<std::int32_t> clamp, tip;
  std::vector<Vec3> clamp_targets;
  std::unique_ptr<Solver> solver;
};

void make_cantilever(Cantilever* c) {
  content::BarParams params;
  params.segments = kSegments;
  params.rings = kRings;
  const PoseSet bar = content::make_bar(params);
  ASSERT_TRUE(ShellModel::build(bar, &c->model).ok());
  for (std::int32_t v = 0; v < kSegments; ++v) {
    c->clamp.push_back(v);
    c->clamp_targets.push_back(bar.rest[static_cast<std::size_t>(v)]);
    c->tip.push_back((kRings - 1) * kSegments + v);
  }
  SolverConfig config;
  config.hard_handles = c->clamp;
  config.soft_handles = c->tip;
  ASSERT_TRUE(Solver::create(c->model, config, &c->solver).ok());
}

// The tip rim's mean displacement from rest along `direction`.
double tip_along(const Cantilever& c, const Vec3& direction) {
  double sum = 0.0;
  for (std::int32_t v : c.tip)
    sum += (c.solver->positions()[static_cast<std::size_t>(v)] - c.model.rest_positions()[static_cast<std::size_t>(v)])
               .dot(direction);
  return sum / static_cast<double>(c.tip.size());
}
double tip_x(const Cantilever& c) { return tip_along(c, Vec3::UnitX()); }

// The tip pulled δ along `direction` and held, solved to rest: the bend to release.
void bend(Cantilever* c, double delta, const Vec3& direction = Vec3::UnitX()) {
  std::vector<Vec3> targets;
  for (std::int32_t v : c->tip) targets.push_back(c->model.rest_positions()[static_cast<std::size_t>(v)] + delta * direction);
  const std::vector<double> weights(c->tip.size(), 100.0);
  SolveInput in;
  in.handle_targets = c->clamp_targets;
  in.soft_targets = targets;
  in.soft_weights = weights;
  SolveSettings s;
  s.max_iterations = 200;
  s.energy_tolerance = 1e-14;
  ASSERT_TRUE(c->solver->solve(in, s).status.ok());
}

SolveSettings dynamic_settings(double mass, double h, double damping) {
  SolveSettings s;
  s.max_iterations = 30;
  s.energy_tolerance = 1e-13;
  s.step_tolerance = 1e-12;
  s.dynamics.mass = mass;
  s.dynamics.time_step = h;
  s.dynamics.damping = damping;
  return s;
}

// One released step: the clamp held, the tip free.
SolveResult step(Cantilever* c, const SolveSettings& s) {
  SolveInput in;
  in.handle_targets = c->clamp_targets;
  return c->solver->solve(in, s);
}

// The linearised shell at rest: ω² of each mode, the generalised eigenvalues
// of the Gauss–Newton Hessian 2 JᵀJ (r = 0 at rest, so it is the Hessian)
// against the mass matrix m a_v (a_v: the area weights of normal_equations.h).
struct Modes {
  Eigen::VectorXd omega2;
  Eigen::MatrixXd shapes;        // columns, over the free unknowns (3 per free vertex)
  std::vector<std::int32_t> free_vertex;
};

Modes linearised_modes(const Cantilever& c, double mass) {
  const ShellModel& m = c.model;
  std::vector<std::uint8_t> fixed(static_cast<std::size_t>(m.vertex_count()), 0);
  for (std::int32_t v : c.clamp) fixed[static_cast<std::size_t>(v)] = 1;
  detail::NormalEquations eq;
  eq.build(m, fixed, {}, false);
  detail::EnergyParams params;
  eq.set_stiffness(params);
  eq.assemble(m.rest_positions(), {}, params);
  Eigen::SparseMatrix<double> upper;
  Vector<std::int32_t> diag;
  eq.build_scalar_pattern(&upper, &diag);
  eq.fill_scalar_values(&upper);
  const Eigen::MatrixXd jtj = Eigen::MatrixXd(upper).selfadjointView<Eigen::Upper>();
  // a_v as the solver makes them: a third of each triangle's rest area, scaled
  // to sum to the vertex count, over diag².
  const auto rest = m.rest_positions();
  std::vector<double> a(static_cast<std::size_t>(m.vertex_count()), 0.0);
  double total = 0.0;
  for (const Triangle& t : m.topology().triangles()) {
    const double area = 0.5 * (rest[static_cast<std::size_t>(t[1])] - rest[static_cast<std::size_t>(t[0])])
                                  .cross(rest[static_cast<std::size_t>(t[2])] - rest[static_cast<std::size_t>(t[0])])
                                  .norm();
    total += area;
    for (int k = 0; k < 3; ++k) a[static_cast<std::size_t>(t[k])] += area / 3.0;
  }
  const double diagonal = m.bbox_diagonal();
  Modes out;
  const auto free_index = eq.free_index();
  out.free_vertex.resize(static_cast<std::size_t>(eq.unknown_count() / 3));
  Eigen::VectorXd masses(eq.unknown_count());
  for (std::int32_t v = 0; v < m.vertex_count(); ++v) {
    const std::int32_t f = free_index[static_cast<std::size_t>(v)];
    if (f < 0) continue;
    out.free_vertex[static_cast<std::size_t>(f)] = v;
    const double mv = mass * a[static_cast<std::size_t>(v)] * m.vertex_count() / (total * diagonal * diagonal);
    masses.segment<3>(3 * f).setConstant(mv);
  }
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> solve(2.0 * jtj, Eigen::MatrixXd(masses.asDiagonal()));
  out.omega2 = solve.eigenvalues();
  out.shapes = solve.eigenvectors();
  return out;
}

// The mass that gives the cantilever's lowest mode this period (ω² scales as 1/mass).
double mass_for_period(const Cantilever& c, double period) {
  const double omega = 2.0 * std::numbers::pi / period;
  return linearised_modes(c, 1.0).omega2[0] / (omega * omega);
}

// The times at which u goes from below 0 to above it, linearly interpolated.
std::vector<double> upward_crossings(const std::vector<double>& u, double h) {
  std::vector<double> t;
  for (std::size_t i = 1; i < u.size(); ++i)
    if (u[i - 1] < 0.0 && u[i] >= 0.0) t.push_back(h * (static_cast<double>(i) - u[i] / (u[i] - u[i - 1])));
  return t;
}

TEST(Dynamics, MassZeroIsBitForBitTheQuasiStaticSolve) {
  Cantilever a, b;
  make_cantilever(&a);
  make_cantilever(&b);
  SolveSettings off = dynamic_settings(0.0, 0.25, 3.0);  // the other fields set, the mode off
  off.dynamics.gravity = Vec3(0, -9.81, 0);
  off.max_iterations = 2;
  SolveSettings plain;
  plain.max_iterations = 2;
  for (int f = 0; f < 30; ++f) {
    std::vector<Vec3> targets = a.clamp_targets;
    for (Vec3& t : targets) t += Vec3(0.02 * std::sin(0.3 * f), 0.01 * f, 0.0);
    SolveInput in;
    in.handle_targets = targets;
    const SolveResult ra = a.solver->solve(in, plain), rb = b.solver->solve(in, off);
    ASSERT_TRUE(ra.status.ok() && rb.status.ok());
    EXPECT_EQ(ra.energy, rb.energy) << "frame " << f;
    EXPECT_EQ(rb.inertia_energy, 0.0);
    ASSERT_EQ(0, std::memcmp(a.solver->positions().data(), b.solver->positions().data(),
                             a.solver->positions().size() * sizeof(Vec3)))
        << "frame " << f;
    for (const Vec3& v : b.solver->velocities()) EXPECT_EQ(v, Vec3::Zero());
  }
}

TEST(Dynamics, BadSettingsAreRefusedBeforeAnythingChanges) {
  Cantilever c;
  make_cantilever(&c);
  bend(&c, 0.3);
  ASSERT_TRUE(step(&c, dynamic_settings(1.0, 1.0 / 60, 0.0)).status.ok());
  const std::vector<Vec3> x(c.solver->positions().begin(), c.solver->positions().end());
  const std::vector<Vec3> v(c.solver->velocities().begin(), c.solver->velocities().end());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Bad {
    double mass, h, damping, gravity;
    ErrorCode code;
    const char* field;
  };
  const Bad bad[] = {
      {1.0, 0.0, 0.0, 0.0, ErrorCode::kInvalidArgument, "time_step"},
      {1.0, -0.01, 0.0, 0.0, ErrorCode::kInvalidArgument, "time_step"},
      {1.0, nan, 0.0, 0.0, ErrorCode::kNonFiniteInput, "time_step"},
      {1.0, 2.0, 0.0, 0.0, ErrorCode::kInvalidArgument, "time_step"},
      {-1.0, 0.01, 0.0, 0.0, ErrorCode::kInvalidArgument, "mass"},
      {nan, 0.01, 0.0, 0.0, ErrorCode::kNonFiniteInput, "mass"},
      {1e9, 0.01, 0.0, 0.0, ErrorCode::kInvalidArgument, "mass"},
      {1.0, 0.01, -0.5, 0.0, ErrorCode::kInvalidArgument, "damping"},
      {1.0, 0.01, nan, 0.0, ErrorCode::kNonFiniteInput, "damping"},
      {1.0, 0.01, 0.0, nan, ErrorCode::kNonFiniteInput, "gravity"},
      {1.0, 0.01, 0.0, 1e9, ErrorCode::kInvalidArgument, "gravity"},
      {1.0, 1.0, 0.0, 0.0, ErrorCode::kInvalidArgument, "internal steps"},  // max_step below: 100 steps
  };
  for (const Bad& b : bad) {
    SolveSettings s = dynamic_settings(b.mass, b.h, b.damping);
    s.dynamics.gravity = Vec3(0, b.gravity, 0);
    s.dynamics.max_step = 0.01;
    const SolveResult r = step(&c, s);
    EXPECT_EQ(r.status.code(), b.code) << b.field << ": " << r.status.message();
    EXPECT_NE(std::string(r.status.message()).find(b.field), std::string::npos) << r.status.message();
    ASSERT_EQ(0, std::memcmp(x.data(), c.solver->positions().data(), x.size() * sizeof(Vec3))) << b.field;
    ASSERT_EQ(0, std::memcmp(v.data(), c.solver->velocities().data(), v.size() * sizeof(Vec3))) << b.field;
  }
}

TEST(Dynamics, RestStaysRestForTenThousandFrames) {
  Cantilever c;
  make_cantilever(&c);
  const SolveSettings s = dynamic_settings(1.0, 1.0 / 60, 0.0);
  SolveSettings one = s;
  one.max_iterations = 1;  // a game's budget
  for (int f = 0; f < 10000; ++f) ASSERT_TRUE(step(&c, one).status.ok()) << "frame " << f;
  double drift = 0.0;
  for (std::int32_t v = 0; v < c.model.vertex_count(); ++v)
    drift = std::max(drift, (c.solver->positions()[static_cast<std::size_t>(v)] -
                             c.model.rest_positions()[static_cast<std::size_t>(v)])
                                .norm());
  EXPECT_LT(drift / c.model.bbox_diagonal(), 1e-6);
}

TEST(Dynamics, ACantileverSwingsAtTheLinearisedShellsPeriod) {
  Cantilever c;
  make_cantilever(&c);
  // Pick the mass that gives the lowest mode a 0.1 s period, so that the
  // 1 ms steps resolve it (ωh = 0.063; implicit Euler lengthens a period by
  // about (ωh)²/3, 0.13%).
  const double mass = mass_for_period(c, 0.1);
  const Modes modes = linearised_modes(c, mass);
  const double predicted = 2.0 * std::numbers::pi / std::sqrt(modes.omega2[0]);
  ASSERT_NEAR(predicted, 0.1, 1e-9);
  // The two lowest modes are the bar's bends, split by 4% by its 8-sided
  // triangulation (0.1000 and 0.0961 s). The bend is made along the lowest
  // one's tip motion, so that it is the mode that swings.
  Vec3 direction = Vec3::Zero();
  for (std::size_t f = 0; f < modes.free_vertex.size(); ++f)
    if (std::find(c.tip.begin(), c.tip.end(), modes.free_vertex[f]) != c.tip.end())
      direction += modes.shapes.col(0).segment<3>(3 * static_cast<Eigen::Index>(f));
  ASSERT_GT(direction.norm(), 0.0) << "the lowest mode does not move the tip: not a bend";
  direction.normalize();
  ASSERT_LT(std::abs(direction.z()), 0.1) << "the lowest mode moves the tip along the bar: not a bend";
  bend(&c, 0.005 * 4.0, direction);
  ASSERT_GT(tip_along(c, direction), 0.002);
  const double h = 1e-3;
  const SolveSettings s = dynamic_settings(mass, h, 0.0);
  std::vector<double> u;
  for (int i = 0; i < 400; ++i) {
    const SolveResult r = step(&c, s);
    ASSERT_TRUE(r.status.ok()) << r.status.message();
    ASSERT_FALSE(r.teleported);
    u.push_back(tip_along(c, direction));
  }
  const std::vector<double> t = upward_crossings(u, h);
  ASSERT_GE(t.size(), 2u) << "the tip did not swing";
  const double period = t[1] - t[0];
  EXPECT_NEAR(period / predicted, 1.0, 0.05) << "measured " << period << " s, predicted " << predicted << " s";
  std::printf("[ cantilever ] first period %.5f s, linearised shell %.5f s (%+.2f%%); next %.5f s\n", period,
              predicted, 100.0 * (period / predicted - 1.0), t.size() > 2 ? t[2] - t[1] : 0.0);
}

TEST(Dynamics, WithDampingTheSwingDecaysMonotonically) {
  Cantilever c;
  make_cantilever(&c);
  const double mass = mass_for_period(c, 0.1);
  bend(&c, 0.08);
  const SolveSettings s = dynamic_settings(mass, 1e-3, 5.0);
  std::vector<double> peaks;
  double last = tip_x(c), before = last;
  for (int i = 0; i < 600; ++i) {
    ASSERT_TRUE(step(&c, s).status.ok());
    const double now = tip_x(c);
    if (std::abs(last) >= std::abs(before) && std::abs(last) > std::abs(now)) peaks.push_back(std::abs(last));
    before = last;
    last = now;
  }
  ASSERT_GE(peaks.size(), 4u) << "fewer than four half swings";
  for (std::size_t i = 1; i < peaks.size(); ++i) EXPECT_LT(peaks[i], peaks[i - 1]) << "peak " << i;
}

// The tip's swing after the release, sampled every 1/30 s for 1 s, played at
// `rate` Hz (frames of 1/rate s), with the given internal step (0: none).
std::vector<double> swing_at(double rate, double max_step, double mass) {
  Cantilever c;
  make_cantilever(&c);
  bend(&c, 0.02);
  SolveSettings s = dynamic_settings(mass, 1.0 / rate, 0.0);
  s.dynamics.max_step = max_step;
  const int per_sample = static_cast<int>(std::lround(rate / 30.0));
  std::vector<double> samples;
  for (int frame = 1; frame <= static_cast<int>(std::lround(rate)); ++frame) {
    EXPECT_TRUE(step(&c, s).status.ok());
    if (frame % per_sample == 0) samples.push_back(tip_x(c));
  }
  return samples;
}

TEST(Dynamics, WithAFixedInternalStepEveryFrameRateGivesTheSameMotion) {
  // A bar swinging at 2 Hz, like an ear: with one implicit step a frame it
  // keeps about exp(−π ω h) of its swing a period, 27% at 30 Hz, 85% at 240 Hz.
  Cantilever c;
  make_cantilever(&c);
  const double mass = mass_for_period(c, 0.5);
  const std::vector<double> reference = swing_at(240.0, 0.0, mass);
  double amplitude = 0.0;
  for (double u : reference) amplitude = std::max(amplitude, std::abs(u));
  ASSERT_GT(amplitude, 0.0);
  for (const double rate : {30.0, 60.0, 120.0}) {
    double one_step = 0.0, internal = 0.0;
    const std::vector<double> plain = swing_at(rate, 0.0, mass), fixed = swing_at(rate, 1.0 / 240.0, mass);
    ASSERT_EQ(plain.size(), reference.size());
    for (std::size_t i = 0; i < reference.size(); ++i) {
      one_step = std::max(one_step, std::abs(plain[i] - reference[i]) / amplitude);
      internal = std::max(internal, std::abs(fixed[i] - reference[i]) / amplitude);
    }
    EXPECT_LT(internal, 1e-6) << rate << " Hz with 1/240 s internal steps";
    std::printf("[ frame rate ] %3.0f Hz against 240 Hz, largest difference over 1 s: one step a frame %.1f%%, "
                "1/240 s internal steps %.2g%% of the amplitude\n",
                rate, 100.0 * one_step, 100.0 * internal);
  }
}

TEST(Dynamics, ATeleportDoesNotThrowTheBody) {
  Cantilever c;
  make_cantilever(&c);
  const SolveSettings s = dynamic_settings(1.0, 1.0 / 60, 0.0);
  // Moving steadily: the body gathers velocity.
  std::vector<Vec3> targets = c.clamp_targets;
  for (int f = 0; f < 20; ++f) {
    for (Vec3& t : targets) t.x() += 0.01;
    SolveInput in;
    in.handle_targets = targets;
    ASSERT_TRUE(c.solver->solve(in, s).status.ok());
  }
  double speed = 0.0;
  for (const Vec3& v : c.solver->velocities()) speed = std::max(speed, v.norm());
  ASSERT_GT(speed, 0.1);
  // A teleport of 3 diagonals: the velocity is dropped, the step starts at rest.
  for (Vec3& t : targets) t.y() += 3.0 * c.model.bbox_diagonal();
  SolveInput in;
  in.handle_targets = targets;
  const SolveResult r = c.solver->solve(in, s);
  ASSERT_TRUE(r.status.ok());
  EXPECT_TRUE(r.teleported);
  for (const Vec3& v : c.solver->velocities()) EXPECT_EQ(v, Vec3::Zero());
  // And a reset forgets the motion too.
  for (int f = 0; f < 5; ++f) {
    for (Vec3& t : targets) t.x() += 0.01;
    ASSERT_TRUE(c.solver->solve(in, s).status.ok());
  }
  c.solver->reset();
  for (const Vec3& v : c.solver->velocities()) EXPECT_EQ(v, Vec3::Zero());
}

TEST(Dynamics, TheFirstFrameAfterACreateOrAResetPlacesTheBody) {
  // A spawn: the handles go from rest to a track's first targets in one
  // frame. That jump is a placement, not motion: the frame ends at rest, and
  // the next one moves. A quasi-static frame stops the body (the next
  // dynamic frame starts at rest and moves), and a reset spawns again.
  Cantilever c;
  make_cantilever(&c);
  const SolveSettings s = dynamic_settings(1.0, 1.0 / 60, 0.0);
  SolveSettings still = s;
  still.dynamics.mass = 0.0;
  std::vector<Vec3> targets = c.clamp_targets;
  auto frame = [&](double dx, const SolveSettings& settings) {
    for (Vec3& t : targets) t.x() += dx;
    SolveInput in;
    in.handle_targets = targets;
    EXPECT_TRUE(c.solver->solve(in, settings).status.ok());
    double speed = 0.0;
    for (const Vec3& v : c.solver->velocities()) speed = std::max(speed, v.norm());
    return speed;
  };
  EXPECT_EQ(frame(0.2, s), 0.0) << "the spawn";
  EXPECT_GT(frame(0.01, s), 0.1) << "then motion";
  EXPECT_GT(frame(0.01, s), 0.1);
  EXPECT_EQ(frame(0.01, still), 0.0) << "a quasi-static frame stops the body";
  EXPECT_GT(frame(0.01, s), 0.1) << "and the next dynamic frame moves from rest";
  c.solver->reset();
  targets = c.clamp_targets;
  EXPECT_EQ(frame(0.2, s), 0.0) << "a reset spawns again";
  EXPECT_GT(frame(0.01, s), 0.1);
}

// The cantilever clamped in a frame that moves along +x at `speed` for
// `moving` frames, then stops for `still` frames (frames of 1/rate s, with
// `max_step`). Returns the tip's mean displacement along x, in the frame,
// every 1/30 s.
std::vector<double> tip_in_moving_frame(double rate, double max_step, double speed, int moving, int still) {
  Cantilever c;
  make_cantilever(&c);
  SolveSettings s = dynamic_settings(1e-3, 1.0 / rate, 4.0);
  s.dynamics.max_step = max_step;
  s.max_iterations = 2;
  const int per_sample = static_cast<int>(std::lround(rate / 30.0));
  std::vector<double> samples;
  for (int f = 0; f < moving + still; ++f) {
    // The frame moved by speed / rate along +x: the old frame's points sit
    // that far back in the new one.
    if (f < moving) {
      EXPECT_TRUE(c.solver->set_frame_motion(Eigen::Matrix3d::Identity(), Vec3(-speed / rate, 0, 0)).ok());
    }
    SolveInput in;
    in.handle_targets = c.clamp_targets;
    EXPECT_TRUE(c.solver->solve(in, s).status.ok());
    if ((f + 1) % per_sample == 0) samples.push_back(tip_x(c));
  }
  return samples;
}

TEST(Dynamics, AFrameThatStartsOrStopsIsFeltOneInSteadyMotionIsNot) {
  // 2 s moving at 1 diagonal a second from rest, then 1 s stopped, at 240 Hz.
  Cantilever c;
  make_cantilever(&c);
  const double speed = c.model.bbox_diagonal();
  const std::vector<double> tip = tip_in_moving_frame(240.0, 0.0, speed, 480, 240);
  double start_lag = 0.0, stop_swing = 0.0;
  for (std::size_t i = 0; i < 15; ++i) start_lag = std::min(start_lag, tip[i]);        // the first 0.5 s
  for (std::size_t i = 60; i < tip.size(); ++i) stop_swing = std::max(stop_swing, tip[i]);  // after the stop
  const double diagonal = c.model.bbox_diagonal();
  EXPECT_LT(start_lag, -1e-3 * diagonal) << "a frame that starts moving leaves the tip behind";
  EXPECT_LT(std::abs(tip[58]), 0.1 * std::abs(start_lag)) << "in steady motion the tip settles back";
  EXPECT_GT(stop_swing, 1e-3 * diagonal) << "a frame that stops throws the tip forward";
  // Without the frame's motion the body never moves.
  const std::vector<double> still = tip_in_moving_frame(240.0, 0.0, 0.0, 480, 240);
  for (double x : still) EXPECT_LT(std::abs(x), 1e-9 * diagonal);
}

TEST(Dynamics, AMovingFrameGivesTheSameMotionAtEveryFrameRate) {
  // The frame's motion is spread over the internal steps: 30, 60 and 120 Hz
  // with 1/240 s steps against 240 Hz, through the start and the stop.
  Cantilever c;
  make_cantilever(&c);
  const double speed = c.model.bbox_diagonal();
  const std::vector<double> reference = tip_in_moving_frame(240.0, 1.0 / 240.0, speed, 240, 240);
  double amplitude = 0.0;
  for (double x : reference) amplitude = std::max(amplitude, std::abs(x));
  ASSERT_GT(amplitude, 0.0);
  for (const double rate : {30.0, 60.0, 120.0}) {
    const int per_second = static_cast<int>(rate);
    const std::vector<double> run = tip_in_moving_frame(rate, 1.0 / 240.0, speed, per_second, per_second);
    ASSERT_EQ(run.size(), reference.size());
    double gap = 0.0;
    for (std::size_t i = 0; i < run.size(); ++i) gap = std::max(gap, std::abs(run[i] - reference[i]));
    EXPECT_LT(gap, 1e-3 * amplitude) << rate << " Hz";
  }
}

TEST(Dynamics, AFrameThatJumpsIsATeleportAndBadMotionsAreRefused) {
  Cantilever c;
  make_cantilever(&c);
  const SolveSettings s = dynamic_settings(1e-3, 1.0 / 60, 0.0);
  SolveInput in;
  in.handle_targets = c.clamp_targets;
  for (int f = 0; f < 10; ++f) {
    ASSERT_TRUE(c.solver->set_frame_motion(Eigen::Matrix3d::Identity(), Vec3(-0.01, 0, 0)).ok());
    ASSERT_TRUE(c.solver->solve(in, s).status.ok());
  }
  double speed = 0.0;
  for (const Vec3& v : c.solver->velocities()) speed = std::max(speed, v.norm());
  ASSERT_GT(speed, 0.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(c.solver->set_frame_motion(Eigen::Matrix3d::Identity(), Vec3(nan, 0, 0)).code(), ErrorCode::kNonFiniteInput);
  EXPECT_EQ(c.solver->set_frame_motion(2.0 * Eigen::Matrix3d::Identity(), Vec3::Zero()).code(),
            ErrorCode::kInvalidArgument);
  EXPECT_EQ(c.solver->set_frame_motion(-Eigen::Matrix3d::Identity(), Vec3::Zero()).code(), ErrorCode::kInvalidArgument);
  // A jump of three diagonals: the body starts (and ends) the frame at rest.
  ASSERT_TRUE(c.solver->set_frame_motion(Eigen::Matrix3d::Identity(), Vec3(3.0 * c.model.bbox_diagonal(), 0, 0)).ok());
  const SolveResult r = c.solver->solve(in, s);
  ASSERT_TRUE(r.status.ok());
  EXPECT_TRUE(r.teleported);
  for (const Vec3& v : c.solver->velocities()) EXPECT_EQ(v, Vec3::Zero());
}

TEST(Dynamics, ALargeStepNeverExplodes) {
  // Implicit Euler is stable for any h: 1/15 s on the swinging bar.
  Cantilever c;
  make_cantilever(&c);
  bend(&c, 0.3);
  const double start = std::abs(tip_x(c));
  SolveSettings s = dynamic_settings(0.01, 1.0 / 15, 0.0);
  s.max_iterations = 1;
  double worst = 0.0;
  for (int i = 0; i < 600; ++i) {
    const SolveResult r = step(&c, s);
    ASSERT_TRUE(r.status.ok());
    ASSERT_TRUE(std::isfinite(r.energy));
    worst = std::max(worst, std::abs(tip_x(c)));
  }
  EXPECT_LE(worst, 1.05 * start);
}

}  // namespace
}  // namespace shellik

// The robustness suite of Botsch & Sorkine (TVCG 2008) on the project's bar:
// bottom ring frozen, top ring a hard handle, four extreme edits reached over
// ten frames (as a game would move a target). Every Gauss–Newton iteration
// must lower the energy, the handles must be met, nothing may turn NaN, and
// the shell must spread the edit instead of tearing: the distortion bounds
// below are each justified next to their scenario.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <numbers>

#include "bar_scenario.h"
#include "shellik/content/deformers.h"
#include "shellik/features.h"

namespace shellik {
namespace {

// Bounds on |l / L - 1| (max over edges) and |θ - Θ| (max over hinges, radians).
// The strain bounds come from beam theory for the bar (radius r = 0.5, length
// 4): a fibre at distance r from the neutral axis strains by r κ, and a shell
// that spreads the edit must not do much worse than the smooth beam. The angle
// bounds say "no crease": a ring hinge turns by about κ times the ring spacing
// (0.125); a fold or crushed triangle shows up as a change near 1 rad or more.
struct Scenario {
  const char* name;
  double max_strain, max_angle_change;
};

// The handle ring's targets a fraction t of the way through the edit.
std::vector<Vec3> targets_for(const char* name, const testing::BarScenario& s, double t) {
  const double length = content::BarParams{}.length;
  const double deg = t * std::numbers::pi / 180.0;
  const std::string n = name;
  if (n == "translation") {
    auto ring = s.top_of(s.bar.rest);
    for (Vec3& p : ring) p += Vec3(1.5 * t, 0.0, 0.0);
    return ring;
  }
  if (n == "bend_120")
    return s.top_of(content::bend(s.bar.rest, Vec3::Zero(), Vec3::UnitZ(), Vec3::UnitX(), 120 * deg, 0.0, length));
  if (n == "twist_135")
    return s.top_of(content::twist(s.bar.rest, Vec3::Zero(), Vec3::UnitZ(), 135 * deg, 0.0, length));
  // bend_70: the top cap tilted by 70° about a horizontal axis through its own
  // centre, without moving it: the bar must form an S-like curve.
  auto ring = s.top_of(s.bar.rest);
  Vec3 centre = Vec3::Zero();
  for (const Vec3& p : ring) centre += p;
  centre /= static_cast<double>(ring.size());
  const Eigen::Matrix3d r = Eigen::AngleAxisd(70 * deg, Vec3::UnitY()).toRotationMatrix();
  for (Vec3& p : ring) p = centre + r * (p - centre);
  return ring;
}

class Robustness : public ::testing::TestWithParam<Scenario> {};

TEST_P(Robustness, MonotoneExactFiniteAndBoundedDistortion) {
  const Scenario sc = GetParam();
  testing::BarScenario s;
  ASSERT_TRUE(s.init(false, false).ok());
  const std::vector<Vec3> goal = targets_for(sc.name, s, 1.0);
  constexpr int kFrames = 10;
  std::vector<double> trace(200);
  SolveSettings settings;
  settings.max_iterations = 200;
  // A thin shell: stiffer in stretching than in bending. With μ = λ the 12-sided
  // tube is thick enough that the 135° twist buckles next to the handle (the
  // solver then follows that branch into crushed triangles); at μ = 0.3 λ every
  // edit stays on the smooth branch.
  settings.bend_stiffness = 0.3;
  for (int frame = 1; frame <= kFrames; ++frame) {
    const std::vector<Vec3> frame_targets = targets_for(sc.name, s, static_cast<double>(frame) / kFrames);
    SolveInput input;
    input.handle_targets = frame_targets;
    input.energy_trace = trace;
    const SolveResult r = s.solver->solve(input, settings);
    ASSERT_TRUE(r.status.ok()) << r.status.message();
    EXPECT_TRUE(r.converged) << sc.name << " frame " << frame;
    double previous = r.initial_energy;
    for (std::int32_t i = 0; i < std::min<std::int32_t>(r.iterations, 200); ++i) {
      if (i == r.iterations - 1 && trace[static_cast<std::size_t>(i)] == 0.0) break;
      EXPECT_LE(trace[static_cast<std::size_t>(i)], previous) << sc.name << " frame " << frame << " iteration " << i;
      previous = trace[static_cast<std::size_t>(i)];
    }
    EXPECT_TRUE(std::isfinite(r.energy));
  }
  const auto x = s.solver->positions();
  for (std::size_t i = 0; i < goal.size(); ++i)
    EXPECT_EQ((x[static_cast<std::size_t>(s.top[i])] - goal[i]).norm(), 0.0);
  for (std::int32_t v : s.bottom) EXPECT_EQ((x[static_cast<std::size_t>(v)] - s.bar.rest[static_cast<std::size_t>(v)]).norm(), 0.0);
  double max_strain = 0, mean_strain = 0, max_angle = 0, mean_angle = 0;
  for (std::int32_t e = 0; e < s.model.edge_count(); ++e) {
    const EdgeStencil& st = s.model.topology().edges()[static_cast<std::size_t>(e)];
    ASSERT_TRUE(x[static_cast<std::size_t>(st.p1)].allFinite());
    const double l = (x[static_cast<std::size_t>(st.p2)] - x[static_cast<std::size_t>(st.p1)]).norm();
    const double strain = std::abs(l / s.model.rest_length()[static_cast<std::size_t>(e)] - 1.0);
    max_strain = std::max(max_strain, strain);
    mean_strain += strain / s.model.edge_count();
  }
  for (std::size_t t = 0; t < s.model.bend_edges().size(); ++t) {
    const EdgeStencil& st = s.model.topology().edges()[static_cast<std::size_t>(s.model.bend_edges()[t])];
    const double theta = dihedral_angle(x[static_cast<std::size_t>(st.p0)], x[static_cast<std::size_t>(st.p1)],
                                        x[static_cast<std::size_t>(st.p2)], x[static_cast<std::size_t>(st.p3)]);
    const double change = std::abs(wrap_angle(theta - s.model.rest_angle()[t]));
    max_angle = std::max(max_angle, change);
    mean_angle += change / static_cast<double>(s.model.bend_edges().size());
  }
  std::cout << sc.name << ": strain max " << max_strain << " mean " << mean_strain
            << ", angle change max " << max_angle << " mean " << mean_angle << " rad\n";
  EXPECT_LT(max_strain, sc.max_strain);
  EXPECT_LT(max_angle, sc.max_angle_change);
}

INSTANTIATE_TEST_SUITE_P(BotschSorkine2008, Robustness,
                         ::testing::Values(
                             // S-curve, offset 1.5: cubic Hermite κ_max = 6·1.5/4² = 0.56, r κ = 0.28.
                             Scenario{"translation", 0.3, 0.25},
                             // Arc of 120° over 4: κ = 0.52, r κ = 0.26; ring hinges ≈ 0.065.
                             Scenario{"bend_120", 0.3, 0.15},
                             // Shear r φ / L = 0.29; the quads' diagonals strain by about half: 0.15.
                             Scenario{"twist_135", 0.2, 0.5},
                             // End tilted 1.22 rad in place: Hermite κ(L) = 4·1.22/4, r κ = 0.61.
                             Scenario{"bend_70", 0.65, 0.6}),
                         [](const auto& param_info) { return std::string(param_info.param.name); });

}  // namespace
}  // namespace shellik

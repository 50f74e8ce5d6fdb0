// Edge lengths and dihedral angles: values, signs and analytic gradients.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "shellik/features.h"
#include "shellik/rigid_fit.h"
#include "shellik/shell_model.h"
#include "test_meshes.h"

namespace shellik {
namespace {

struct Stencil {
  Vec3 p[4];
};

Stencil random_stencil(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Stencil s;
  // A hinge along a random edge with wings on both sides, folded at random.
  for (Vec3& p : s.p) p = Vec3(u(rng), u(rng), u(rng));
  return s;
}

TEST(Features, DihedralGradientMatchesFiniteDifferences) {
  std::mt19937 rng(7);
  int checked = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    Stencil s = random_stencil(rng);
    double theta;
    Vec3 grad[4];
    if (!dihedral_angle_gradient(s.p[0], s.p[1], s.p[2], s.p[3], &theta, grad)) continue;
    // Skip hinges within reach of the ±pi cut, where θ itself jumps.
    if (std::abs(theta) > std::numbers::pi - 0.05) continue;
    const double h = 1e-6;
    for (int v = 0; v < 4; ++v)
      for (int c = 0; c < 3; ++c) {
        Stencil plus = s, minus = s;
        plus.p[v][c] += h;
        minus.p[v][c] -= h;
        const double fd = (dihedral_angle(plus.p[0], plus.p[1], plus.p[2], plus.p[3]) -
                           dihedral_angle(minus.p[0], minus.p[1], minus.p[2], minus.p[3])) /
                          (2 * h);
        ASSERT_NEAR(grad[v][c], fd, 1e-5 * (1.0 + std::abs(fd)))
            << "trial " << trial << " vertex " << v << " coordinate " << c;
      }
    ++checked;
  }
  EXPECT_GT(checked, 1500);
}

TEST(Features, DihedralGradientsSumToZeroAndCarryNoTorque) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 500; ++trial) {
    Stencil s = random_stencil(rng);
    double theta;
    Vec3 g[4];
    ASSERT_TRUE(dihedral_angle_gradient(s.p[0], s.p[1], s.p[2], s.p[3], &theta, g));
    const Vec3 force = g[0] + g[1] + g[2] + g[3];
    Vec3 torque = Vec3::Zero();
    for (int v = 0; v < 4; ++v) torque += s.p[v].cross(g[v]);
    EXPECT_LT(force.norm(), 1e-9 * (g[0].norm() + g[3].norm()));
    EXPECT_LT(torque.norm(), 1e-9 * (g[0].norm() + g[3].norm()));
  }
}

TEST(Features, ConvexHingesOfAnOutwardSphereArePositive) {
  const PoseSet sphere = testing::icosphere(2);
  ShellModel model;
  ASSERT_TRUE(ShellModel::build(sphere, &model).ok());
  ASSERT_EQ(model.bend_edges().size(), static_cast<std::size_t>(model.edge_count()));
  for (double theta : model.rest_angle()) {
    EXPECT_GT(theta, 0.05);
    EXPECT_LT(theta, 0.5);
  }
}

TEST(Features, AngleKeepsPrecisionNearFlat) {
  // Hinge along x, wings in the xy-plane (normals -z), one wing bent towards
  // its normal by a tiny height h: concave, θ = -atan(h) exactly. A clamped
  // acos would lose everything below ~1e-8.
  for (double h : {1e-3, 1e-6, 1e-9, 1e-12}) {
    const Vec3 p1(0, 0, 0), p2(1, 0, 0), p0(0.5, -1, 0), p3(0.5, 1, -h);
    const double expected = -std::atan(h);
    EXPECT_NEAR(dihedral_angle(p0, p1, p2, p3), expected, 1e-6 * std::abs(expected)) << "h = " << h;
  }
}

TEST(Features, AngleSignAndRangeOverAFullFold) {
  // Rotate the second wing all the way around the hinge: |θ| follows the fold
  // angle φ over (-pi, pi], with one consistent sign.
  const Vec3 p1(0, 0, 0), p2(0, 0, 1), p0(1, 0, 0.5);
  int sign = 0;
  for (int step = -179; step <= 180; ++step) {
    if (step == 0) continue;
    const double phi = step * std::numbers::pi / 180.0;
    const Vec3 p3(-std::cos(phi), -std::sin(phi), 0.5);  // flat at phi = 0
    const double theta = dihedral_angle(p0, p1, p2, p3);
    EXPECT_NEAR(std::abs(theta), std::abs(phi), 1e-9) << "phi " << phi;
    const int s = (theta > 0) == (phi > 0) ? 1 : -1;
    if (step == -179) sign = s;
    if (step != 180) {
      EXPECT_EQ(s, sign) << "phi " << phi;
    }
    EXPECT_GT(theta, -std::numbers::pi);
    EXPECT_LE(theta, std::numbers::pi);
  }
}

TEST(Features, WrapAngle) {
  EXPECT_NEAR(wrap_angle(0.0), 0.0, 0);
  EXPECT_NEAR(wrap_angle(std::numbers::pi), std::numbers::pi, 1e-15);
  EXPECT_NEAR(wrap_angle(-std::numbers::pi), std::numbers::pi, 1e-15);
  EXPECT_NEAR(wrap_angle(3 * std::numbers::pi / 2), -std::numbers::pi / 2, 1e-14);
  EXPECT_NEAR(wrap_angle(-7.0), -7.0 + 2 * std::numbers::pi, 1e-14);
  EXPECT_NEAR(wrap_angle(20.0), 20.0 - 6 * std::numbers::pi, 1e-13);
}

}  // namespace
}  // namespace shellik

namespace shellik {
namespace {

TEST(RigidFit, RecoversARotationAndTranslationAndRefusesReflections) {
  const PoseSet sphere = testing::icosphere(1);
  std::vector<Vec3> from = testing::jitter(sphere.rest, 0.2, 4);
  const auto to = testing::rigid_transform(from, Vec3(0.3, -1.0, 2.0), 2.5, Vec3(4.0, -2.0, 1.0));
  const Eigen::Isometry3d t = best_rigid_motion(from, to);
  for (std::size_t i = 0; i < from.size(); ++i) EXPECT_LT((t * from[i] - to[i]).norm(), 1e-12);
  // A mirror image cannot be reached by a rotation: the fit stays a rotation.
  std::vector<Vec3> mirrored = from;
  for (Vec3& p : mirrored) p.x() = -p.x();
  EXPECT_NEAR(best_rigid_motion(from, mirrored).linear().determinant(), 1.0, 1e-12);
}

}  // namespace
}  // namespace shellik

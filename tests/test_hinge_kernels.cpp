// The four-hinge dihedral kernels against the scalar definition
// (features.cpp): random hinges, flat and folded ones, degenerate ones.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "solve/block_kernels.h"
#include "solve/hinge_kernels.h"
#include "shellik/features.h"

namespace shellik {
namespace {

struct Hinge {
  Vec3 p[4];
};

// Runs one kernel on four hinges and compares every lane with the scalar
// functions: angles to 1e-13 rad (the lanes sum the dot products in another
// order than Eigen, which near a fold, θ ≈ ±π, shows at 1e-14), gradients to
// 1e-12 of their size.
void expect_matches_scalar(detail::HingeAnglesX4 kernel, const Hinge (&hinges)[4]) {
  const double* points[16];
  for (int h = 0; h < 4; ++h)
    for (int v = 0; v < 4; ++v) points[4 * h + v] = hinges[h].p[v].data();
  double theta[4], theta_only[4], gradient[48];
  kernel(points, theta, gradient);
  kernel(points, theta_only, nullptr);
  for (int h = 0; h < 4; ++h) {
    const Hinge& s = hinges[h];
    double expected;
    Vec3 g[4];
    dihedral_angle_gradient(s.p[0], s.p[1], s.p[2], s.p[3], &expected, g);
    EXPECT_NEAR(theta[h], expected, 1e-13) << "hinge " << h;
    EXPECT_NEAR(theta_only[h], dihedral_angle(s.p[0], s.p[1], s.p[2], s.p[3]), 1e-13) << "hinge " << h;
    double scale = 0;
    for (const Vec3& gv : g) scale = std::max(scale, gv.norm());
    for (int v = 0; v < 4; ++v)
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(gradient[12 * h + 3 * v + c], g[v][c], 1e-12 * scale + 1e-300) << "hinge " << h << " v " << v;
  }
}

std::vector<detail::HingeAnglesX4> kernels_to_test() {
  std::vector<detail::HingeAnglesX4> out = {detail::find_block_kernels(detail::KernelIsa::kPortable)->hinge_angles_x4};
  if (const detail::BlockKernels* avx2 = detail::find_block_kernels(detail::KernelIsa::kAvx2)) out.push_back(avx2->hinge_angles_x4);
  return out;
}

TEST(HingeKernels, MatchTheScalarDihedralOnRandomHinges) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (detail::HingeAnglesX4 kernel : kernels_to_test())
    for (int trial = 0; trial < 2000; ++trial) {
      Hinge hinges[4];
      for (Hinge& h : hinges)
        for (Vec3& p : h.p) p = Vec3(u(rng), u(rng), u(rng));
      expect_matches_scalar(kernel, hinges);
    }
}

TEST(HingeKernels, MatchTheScalarDihedralOnFlatFoldedAndDegenerateHinges) {
  const Vec3 a(0, 0, 0), b(1, 0, 0);
  auto wing = [](double angle) { return Vec3(0.5, std::cos(angle), std::sin(angle)); };
  // Flat, nearly folded both ways, exactly folded, a zero-length hinge edge,
  // a collapsed triangle, all points equal, and huge coordinates.
  const Hinge cases[] = {
      {{Vec3(0.5, 1, 0), a, b, Vec3(0.5, -1, 0)}},
      {{Vec3(0.5, 1, 0), a, b, wing(1e-9)}},
      {{Vec3(0.5, 1, 0), a, b, wing(-1e-9)}},
      {{Vec3(0.5, 1, 0), a, b, Vec3(0.5, 1, 0)}},
      {{Vec3(0.5, 1, 0), a, a, Vec3(0.5, -1, 0)}},
      {{Vec3(0.5, 0, 0), a, b, Vec3(0.5, -1, 0)}},
      {{a, a, a, a}},
      {{Vec3(0.5, 1e150, 0), a, Vec3(1e150, 0, 0), Vec3(0.5, -1e150, 1e149)}},
  };
  for (detail::HingeAnglesX4 kernel : kernels_to_test()) {
    constexpr int n = sizeof(cases) / sizeof(cases[0]);
    for (int first = 0; first < n; ++first) {
      const Hinge batch[4] = {cases[first], cases[(first + 1) % n], cases[(first + 3) % n], cases[(first + 5) % n]};
      expect_matches_scalar(kernel, batch);
    }
  }
}

}  // namespace
}  // namespace shellik

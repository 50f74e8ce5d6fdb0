// The solver's atan2 against the C library's: a few ulp everywhere, exact
// special cases, and the anchor table correctly rounded.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <iostream>
#include <algorithm>
#include <limits>
#include <numbers>
#include <random>

#include "solve/fast_atan2.h"

namespace shellik {
namespace {

// Distance in units in the last place between two finite doubles of one sign.
std::int64_t ulp_distance(double a, double b) {
  if (a == b) return 0;
  std::int64_t ia, ib;
  std::memcpy(&ia, &a, sizeof a);
  std::memcpy(&ib, &b, sizeof b);
  if ((ia < 0) != (ib < 0)) return std::numeric_limits<std::int64_t>::max();
  return ia > ib ? ia - ib : ib - ia;
}

TEST(FastAtan2, AnchorTableIsTheCorrectlyRoundedArcTangent) {
  for (int k = 0; k <= 8; ++k) EXPECT_EQ(detail::kAtanEighths[k], std::atan(k / 8.0)) << "k = " << k;
}

TEST(FastAtan2, WithinFourUlpOfTheLibraryOnRandomAndAdversarialInputs) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_real_distribution<double> exponent(-300.0, 300.0);
  std::int64_t worst = 0;
  auto check = [&](double y, double x) {
    const double ours = detail::fast_atan2(y, x), ref = std::atan2(y, x);
    ASSERT_FALSE(std::isnan(ours)) << "y = " << y << ", x = " << x;
    const std::int64_t d = ulp_distance(ours, ref);
    worst = std::max(worst, d);
    ASSERT_LE(d, 4) << "y = " << y << ", x = " << x << ": " << ours << " vs " << ref;
  };
  for (int i = 0; i < 200000; ++i) check(u(rng), u(rng));
  // Ratios at and next to every anchor k/8 and the octant boundary, all four quadrants.
  for (int k = 0; k <= 16; ++k)
    for (double eps : {0.0, 1e-17, -1e-17, 1e-9, -1e-9, 1.0 / 32.0 - 1e-12, -1.0 / 32.0 + 1e-12}) {
      const double t = std::clamp(k / 16.0 + eps, 0.0, 1.0);
      for (double sx : {1.0, -1.0})
        for (double sy : {1.0, -1.0}) {
          check(sy * t, sx * 1.0);
          check(sy * 1.0, sx * t);
        }
    }
  // Scales far from 1, as the unnormalised dihedral arguments are.
  for (int i = 0; i < 20000; ++i) {
    const double s = std::pow(10.0, exponent(rng));
    check(s * u(rng), s * u(rng));
  }
  // Near-flat and near-folded hinges: angles within 1e-12 of 0 and ±π.
  for (int i = 0; i < 20000; ++i) {
    const double small = 1e-12 * u(rng);
    check(small, 1.0);
    check(small, -1.0);
  }
  std::cout << "worst distance: " << worst << " ulp\n";
}

TEST(FastAtan2, SpecialValuesFollowTheLibrary) {
  const double inf = std::numeric_limits<double>::infinity();
  const double values[] = {0.0, -0.0, 1.0, -1.0, inf, -inf, 1e-310, -1e-310};
  for (double y : values)
    for (double x : values) {
      const double ours = detail::fast_atan2(y, x), ref = std::atan2(y, x);
      EXPECT_LE(ulp_distance(ours, ref), 4) << "y = " << y << ", x = " << x;
      EXPECT_EQ(std::signbit(ours), std::signbit(ref)) << "y = " << y << ", x = " << x;
    }
  EXPECT_TRUE(std::isnan(detail::fast_atan2(std::nan(""), 1.0)));
  EXPECT_TRUE(std::isnan(detail::fast_atan2(1.0, std::nan(""))));
  EXPECT_EQ(detail::fast_atan2(0.0, -1.0), std::numbers::pi);
  EXPECT_EQ(detail::fast_atan2(-0.0, -1.0), -std::numbers::pi);
}

}  // namespace
}  // namespace shellik

// atan2 for the dihedral angle, the solver's hottest transcendental: every
// bending term calls it once per assembly and once per line-search energy.
// glibc's atan2 is correctly rounded and takes ~100 cycles here (10% of a
// 250-vertex Gauss–Newton iteration); this one is within a few ulp of it at a
// third of the cost.
//
// Method (the textbook addition formula, no fitted coefficients):
//   1. octant reduction: t = min(|x|,|y|) / max(|x|,|y|) in [0, 1];
//   2. anchor c = k/8 nearest to t and atan(t) = atan(c) + atan(v),
//      v = (t − c) / (1 + t c), so |v| <= 1/16 (one division in all);
//   3. atan(v) by its Taylor series to v^13: the first omitted term is below
//      (1/16)^14 / 15 < 1e-18 relative;
//   4. undo the reduction with π/2 − r, π − r and the sign of y.
// Zeros, infinities and NaN go to std::atan2, which defines them.
#pragma once

#include <cmath>
#include <numbers>

namespace shellik::detail {

// atan(k / 8), k = 0..8, correctly rounded (checked against std::atan by the tests).
inline constexpr double kAtanEighths[9] = {
    0.0,
    0.12435499454676144,
    0.24497866312686414,
    0.35877067027057225,
    0.4636476090008061,
    0.5585993153435624,
    0.6435011087932844,
    0.7188299996216245,
    0.7853981633974483,
};

inline double fast_atan2(double y, double x) {
  const double ax = std::fabs(x), ay = std::fabs(y);
  const bool steep = ay > ax;
  const double num = steep ? ax : ay, den = steep ? ay : ax;
  // Also false for NaN; den == 0 means both are zero; the bound keeps 16 den finite.
  if (!(den > 0.0 && den <= 1e300)) return std::atan2(y, x);
  // The anchor nearest t = num / den, found without dividing: k counts the
  // midpoints (2j + 1) / 16 below t (exact comparisons, independent of each other).
  const double num16 = 16.0 * num;
  int k = 0;
  for (int j = 0; j < 8; ++j) k += num16 > (2 * j + 1) * den ? 1 : 0;
  const double c = 0.125 * k;
  // v = (t − c) / (1 + t c) with t = num / den, as one division.
  const double v = (num - c * den) / (den + c * num);
  const double v2 = v * v;
  // v − v³/3 + v⁵/5 − … − v¹³/13, Horner in v².
  double series = -1.0 / 13.0;
  series = series * v2 + 1.0 / 11.0;
  series = series * v2 - 1.0 / 9.0;
  series = series * v2 + 1.0 / 7.0;
  series = series * v2 - 1.0 / 5.0;
  series = series * v2 + 1.0 / 3.0;
  double r = kAtanEighths[k] + (v - v * v2 * series);
  if (steep) r = std::numbers::pi / 2.0 - r;
  if (std::signbit(x)) r = std::numbers::pi - r;
  return std::copysign(r, y);
}

}  // namespace shellik::detail

// Checks several tests share: the Jacobian against central differences, and
// how many edges reach their interpolated lengths.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "shellik/shell_model.h"

namespace shellik::testing {

// Compares the columns `columns` (all of them when empty) of ∂r/∂(x, α) with
// central differences of step h, relative tolerance `tolerance`. Rows whose
// residual jumps by more than 1 across the difference (a wrapped angle on its
// ±π cut) are skipped. Reports failures through GoogleTest.
void expect_jacobian_matches_finite_differences(const ShellModel& model, const std::vector<Vec3>& x,
                                                const std::vector<double>& alpha, double lambda, double mu,
                                                std::span<const std::int32_t> columns, double h,
                                                double tolerance);

// Fraction of edges whose length in x is within `tolerance` (relative) of
// L + Σ α_i (L^(i) − L).
double fraction_of_edges_at_interpolated_length(const ShellModel& model, std::span<const Vec3> x,
                                                std::span<const double> alpha, double tolerance = 0.01);

}  // namespace shellik::testing

// Dihedral angles of four hinges at once, with or without their gradients:
// the bending terms' geometry, half of a coarse Gauss–Newton iteration's
// assembly and most of its line search. The AVX2 build computes the four
// hinges in the lanes of one register (the formulas of features.cpp and
// fast_atan2.h, lane by lane); the portable build calls the scalar functions.
// Degenerate hinges and atan2's special cases take the scalar functions in
// both builds, so they mean the same thing everywhere.
#pragma once

namespace shellik::detail {

// points[4 h + v]: x, y, z of stencil vertex v (p0..p3) of hinge h.
// theta[h]: its angle. gradient (null: angles only): 4 x 12 doubles, hinge h's
// ∂θ/∂p0..p3 at gradient + 12 h.
using HingeAnglesX4 = void (*)(const double* const* points, double* theta, double* gradient);

void hinge_angles_x4_portable(const double* const* points, double* theta, double* gradient);
#if defined(__x86_64__) || defined(__i386__)
#if defined(__GNUC__) || defined(__clang__)
void hinge_angles_x4_avx2(const double* const* points, double* theta, double* gradient);
#endif
#endif

}  // namespace shellik::detail

// The frame fit's rotation iteration (frames.cpp), four coarse vertices at a
// time: each lane is one vertex's ring covariance A and quaternion q, and the
// lanes step together until every one has stopped.
//
// Why lanes: one vertex's step is a chain of dependent square roots and
// divisions (the rotation, Newton's 3×3 Cholesky, the normalisations), so a
// scalar fit waits on their latency, not their throughput. Four independent
// chains in Eigen's packets (two SSE2 registers, or one AVX one) cost about
// as much as one: issue 24 measured the frame fit at 20% of a crowd's frame.
// A lane that has stopped is masked: its q is no longer written.
#pragma once

#include <Eigen/Core>

namespace shellik::detail {

using Lane = Eigen::Array4d;
inline constexpr int kRotationLanes = 4;

struct RotationLanes {
  Lane a[9];             // A, row-major (a[3 r + c] = A(r, c)), each lane scaled to ‖A‖ = 1
  Lane qx, qy, qz, qw;   // unit quaternions, in: the start, out: the fit
  Lane active;           // 1: iterate this lane, 0: keep its q (degenerate ring, padding)
};

// Up to max_iterations steps on every active lane (frames.cpp: the step and
// its stopping tests).
void refine_rotations(RotationLanes* lanes, int max_iterations);

}  // namespace shellik::detail

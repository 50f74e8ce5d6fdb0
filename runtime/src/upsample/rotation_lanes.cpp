#include "upsample/rotation_lanes.h"

namespace shellik::detail {
namespace {

using Mask = Eigen::Array<bool, 4, 1>;

// A lane's value where `ok`, else 1: keeps a square root or a division of a
// lane that will be masked away from producing NaN or infinity.
Lane or_one(const Mask& ok, const Lane& v) { return ok.select(v, Lane::Ones()); }

// H⁻¹ g with H = tr(B) I − sym(B), by a 3×3 Cholesky written out, lane by
// lane; ok: where H is positive definite and the step finite.
void newton_steps(const Lane b[9], const Lane& trace, const Lane g[3], Lane out[3], Mask* ok) {
  const Lane h00 = trace - b[0], h11 = trace - b[4], h22 = trace - b[8];
  const Lane h10 = -0.5 * (b[3] + b[1]), h20 = -0.5 * (b[6] + b[2]), h21 = -0.5 * (b[7] + b[5]);
  Mask good = (trace > 0.0) && (h00 > 0.0);
  const Lane l00 = or_one(good, h00).sqrt(), i00 = 1.0 / l00;
  const Lane l10 = h10 * i00, l20 = h20 * i00;
  const Lane d1 = h11 - l10 * l10;
  good = good && (d1 > 0.0);
  const Lane l11 = or_one(good, d1).sqrt(), i11 = 1.0 / l11;
  const Lane l21 = (h21 - l20 * l10) * i11;
  const Lane d2 = h22 - l20 * l20 - l21 * l21;
  good = good && (d2 > 0.0);
  const Lane l22 = or_one(good, d2).sqrt(), i22 = 1.0 / l22;
  const Lane y0 = g[0] * i00, y1 = (g[1] - l10 * y0) * i11, y2 = (g[2] - l20 * y0 - l21 * y1) * i22;
  out[2] = y2 * i22;
  out[1] = (y1 - l21 * out[2]) * i11;
  out[0] = (y0 - l10 * out[1] - l20 * out[2]) * i00;
  *ok = good && out[0].isFinite() && out[1].isFinite() && out[2].isFinite();
}

}  // namespace

void refine_rotations(RotationLanes* lanes, int max_iterations) {
  RotationLanes& s = *lanes;
  Mask active = s.active > 0.5;
  for (int it = 0; it < max_iterations && active.any(); ++it) {
    // The rotation maximises f(R) = tr(RᵀA). With R' = exp([ω]×) R and
    // B = A Rᵀ, f(R') ≈ tr B + g·ω − ½ ωᵀ H ω, where g = axial(B − Bᵀ)
    // (Σ_i R_i × A_i, the torque of Müller et al.) and H = tr(B) I − sym(B).
    // Müller's step g / tr(B) replaces H by tr(B) I: it converges linearly,
    // at rate 1/2 on a flat one-ring (singular values s, s, 0). Newton's step
    // H⁻¹ g reaches the same fixed point (g = 0) quadratically. Where H is not
    // positive definite or its step is more than 2.5x Müller's (far from the
    // optimum, or a degenerate ring whose H is singular), Müller's is taken.
    const Lane xx = s.qx * s.qx, yy = s.qy * s.qy, zz = s.qz * s.qz;
    const Lane xy = s.qx * s.qy, xz = s.qx * s.qz, yz = s.qy * s.qz;
    const Lane wx = s.qw * s.qx, wy = s.qw * s.qy, wz = s.qw * s.qz;
    const Lane r[9] = {1.0 - 2.0 * (yy + zz), 2.0 * (xy - wz),       2.0 * (xz + wy),
                       2.0 * (xy + wz),       1.0 - 2.0 * (xx + zz), 2.0 * (yz - wx),
                       2.0 * (xz - wy),       2.0 * (yz + wx),       1.0 - 2.0 * (xx + yy)};
    Lane b[9];  // B = A Rᵀ: B(i, j) = Σ_k A(i, k) R(j, k)
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        b[3 * i + j] = s.a[3 * i] * r[3 * j] + s.a[3 * i + 1] * r[3 * j + 1] + s.a[3 * i + 2] * r[3 * j + 2];
    const Lane torque[3] = {b[7] - b[5], b[2] - b[6], b[3] - b[1]};
    const Lane trace = b[0] + b[4] + b[8];
    const Lane inv_trace = 1.0 / (trace.abs() + 1e-9);
    Lane newton[3];
    Mask converging;
    newton_steps(b, trace, torque, newton, &converging);
    Lane omega[3];
    for (int c = 0; c < 3; ++c) omega[c] = torque[c] * inv_trace;
    converging = converging && (newton[0] * newton[0] + newton[1] * newton[1] + newton[2] * newton[2] <=
                                6.25 * (omega[0] * omega[0] + omega[1] * omega[1] + omega[2] * omega[2]));
    for (int c = 0; c < 3; ++c) omega[c] = converging.select(newton[c], omega[c]);
    const Lane angle2 = omega[0] * omega[0] + omega[1] * omega[1] + omega[2] * omega[2];
    const Mask step = active && (angle2 >= 1e-14);  // below 1e-7 rad: converged, q kept
    // q ← exp(ω) q with exp by its Cayley form, the unit quaternion along
    // (ω/2, 1): a rotation about ω by 2·atan(|ω|/2), |ω| to third order, so
    // Newton's iteration stays quadratic, with no sine or cosine.
    const Lane vx = 0.5 * omega[0], vy = 0.5 * omega[1], vz = 0.5 * omega[2];
    const Lane nw = s.qw - vx * s.qx - vy * s.qy - vz * s.qz;
    const Lane nx = s.qx + vx * s.qw + vy * s.qz - vz * s.qy;
    const Lane ny = s.qy + vy * s.qw + vz * s.qx - vx * s.qz;
    const Lane nz = s.qz + vz * s.qw + vx * s.qy - vy * s.qx;
    const Lane inv_norm = 1.0 / (nx * nx + ny * ny + nz * nz + nw * nw).sqrt();
    s.qx = step.select(nx * inv_norm, s.qx);
    s.qy = step.select(ny * inv_norm, s.qy);
    s.qz = step.select(nz * inv_norm, s.qz);
    s.qw = step.select(nw * inv_norm, s.qw);
    // After a Newton step of θ the next would be about θ² (quadratic
    // convergence): below 1e-4 rad it would be under the 1e-7 test above, so
    // the iteration that only confirms it is skipped.
    active = step && !(converging && (angle2 < 1e-8));
  }
  s.active = active.select(Lane::Ones(), Lane::Zero());
}

}  // namespace shellik::detail

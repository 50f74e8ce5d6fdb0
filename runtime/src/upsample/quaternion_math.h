// Float helpers of the CPU reference upsampler (and the code that must round
// as it does: the baker's detail, the fast CPU path's sign test). The GPU
// pass (shaders/upsample_*.comp) computes the same formula rounded its own
// way, within the tolerance docs/DECISIONS.md gives.
#pragma once

#include <cmath>

#include "shellik/upsample.h"

namespace shellik::detail {

inline float dot4(const float* a, const float* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]; }

inline void normalize4(float* q) {
  const float n = std::sqrt(dot4(q, q));
  if (n > 0.0f) {
    for (int c = 0; c < 4; ++c) q[c] /= n;
  } else {
    q[0] = q[1] = q[2] = 0.0f;
    q[3] = 1.0f;
  }
}

// r = q v q*, for a unit quaternion q = (x, y, z, w):  v + 2 w (u × v) + 2 u × (u × v), u = (x, y, z).
inline void rotate(const float* q, float vx, float vy, float vz, float* r) {
  const float ux = q[0], uy = q[1], uz = q[2], w = q[3];
  const float tx = 2.0f * (uy * vz - uz * vy), ty = 2.0f * (uz * vx - ux * vz), tz = 2.0f * (ux * vy - uy * vx);
  r[0] = vx + w * tx + (uy * tz - uz * ty);
  r[1] = vy + w * ty + (uz * tx - ux * tz);
  r[2] = vz + w * tz + (ux * ty - uy * tx);
}

inline void add_face_normal(const Float3& a, const Float3& b, const Float3& c, float* n) {
  const float ex = b.x - a.x, ey = b.y - a.y, ez = b.z - a.z;
  const float fx = c.x - a.x, fy = c.y - a.y, fz = c.z - a.z;
  n[0] += ey * fz - ez * fy;
  n[1] += ez * fx - ex * fz;
  n[2] += ex * fy - ey * fx;
}

inline void normalize3(float* n) {
  const float l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  if (l > 0.0f) {
    n[0] /= l;
    n[1] /= l;
    n[2] /= l;
  }
}

}  // namespace shellik::detail

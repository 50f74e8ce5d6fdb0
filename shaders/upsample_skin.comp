#version 450
// Pass 1 of the upsampler, one invocation per shell vertex v:
//   p_v = Σ_k w_k (R(q_k) (P_v − C_k) + c_k) + R_v Σ_i α_i d_v^(i)
//   R_v = R(normalize(Σ_k w_k s_k q_k)),  s_k = sign(q_k · q_first)
// written to the instance's shell scratch buffer. The CPU reference is
// shellik::UpsampleJob (runtime/src/upsample.cpp); this follows it step by step.
#extension GL_GOOGLE_include_directive : require
#include "upsample_common.glsl"

layout(local_size_x = 64) in;

precise float dot4(vec4 a, vec4 b) {
  precise float d = a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w;
  return d;
}

// q v q* for a unit quaternion q: v + 2 w (u × v) + 2 u × (u × v), u = q.xyz.
precise vec3 rotate(vec4 q, vec3 v) {
  precise vec3 t = vec3(2.0 * (q.y * v.z - q.z * v.y), 2.0 * (q.z * v.x - q.x * v.z), 2.0 * (q.x * v.y - q.y * v.x));
  precise vec3 r = vec3(v.x + q.w * t.x + (q.y * t.z - q.z * t.y),
                        v.y + q.w * t.y + (q.z * t.x - q.x * t.z),
                        v.z + q.w * t.z + (q.x * t.y - q.y * t.x));
  return r;
}

void main() {
  const uint v = gl_GlobalInvocationID.x;
  if (v >= counts.shell_count) return;

  const vec4 P = shell_rest[v];
  const vec4 q_first = frames[influences[v].index[0]].rotation;
  precise vec3 p = vec3(0.0);
  precise vec4 qb = vec4(0.0);
  for (uint k = 0u; k < 8u; ++k) {
    const float w = influences[v].weight[k];
    if (w == 0.0) continue;
    const uint j = influences[v].index[k];
    const vec4 q = frames[j].rotation;
    const vec4 c = frames[j].translation;
    const vec4 C = coarse_rest[j];
    precise vec3 r = rotate(q, vec3(P.x - C.x, P.y - C.y, P.z - C.z));
    p.x += w * (r.x + c.x);
    p.y += w * (r.y + c.y);
    p.z += w * (r.z + c.z);
    const float s = dot4(q, q_first) < 0.0 ? -w : w;
    qb.x += s * q.x;
    qb.y += s * q.y;
    qb.z += s * q.z;
    qb.w += s * q.w;
  }

  precise vec3 o = vec3(0.0);
  for (uint i = 0u; i < counts.example_count; ++i) {
    const float a = alpha[i];
    if (a == 0.0) continue;
    const vec4 d = detail[i * counts.shell_count + v];
    o.x += a * d.x;
    o.y += a * d.y;
    o.z += a * d.z;
  }
  if (o.x != 0.0 || o.y != 0.0 || o.z != 0.0) {
    precise float n = sqrt(dot4(qb, qb));
    if (n > 0.0) {
      qb.x /= n;
      qb.y /= n;
      qb.z /= n;
      qb.w /= n;
    } else {
      qb = vec4(0.0, 0.0, 0.0, 1.0);
    }
    precise vec3 r = rotate(qb, o);
    p.x += r.x;
    p.y += r.y;
    p.z += r.z;
  }
  shell_positions[v] = vec4(p, 1.0);
}

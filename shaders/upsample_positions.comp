#version 450
// Dispatch 2 of the upsampler, one invocation per layout vertex v, into the
// output's position:
//   p_v = Σ_k w_k M_k (P_v − o, 1) + R_v Σ_i α_i d_v^(i)
//   R_v = R(normalize(Σ_k w_k s_k q_k)),  s_k = sign(q_k · q_first)
// with M_k the 3x4 matrices of dispatch 1, so each influence costs three
// vec4 multiply-adds and the quaternion's. The loops are uniform across
// invocations: all 8 influence slots (an unused one has weight 0) and every
// example (α is the same for the whole dispatch).
#extension GL_GOOGLE_include_directive : require
#include "upsample_layout.glsl"

layout(local_size_x = 64) in;

void main() {
  const uint v = gl_GlobalInvocationID.x;
  if (v >= counts.layout_count) return;

  const vec4 P = vec4(rest[v].xyz, 1.0);
  const uvec4 index[2] = uvec4[2](influence_index[2u * v], influence_index[2u * v + 1u]);
  const vec4 weight[2] = vec4[2](influence_weight[2u * v], influence_weight[2u * v + 1u]);
  const vec4 q_first = transforms[4u * index[0].x + 3u];
  vec4 m0 = vec4(0.0), m1 = vec4(0.0), m2 = vec4(0.0), qb = vec4(0.0);
  for (uint h = 0u; h < 2u; ++h) {
    for (uint k = 0u; k < 4u; ++k) {
      const uint j = 4u * index[h][k];
      const float w = weight[h][k];
      m0 += w * transforms[j];
      m1 += w * transforms[j + 1u];
      m2 += w * transforms[j + 2u];
      const vec4 q = transforms[j + 3u];
      qb += (dot(q, q_first) < 0.0 ? -w : w) * q;
    }
  }
  vec3 p = vec3(dot(m0, P), dot(m1, P), dot(m2, P));

  vec3 o = vec3(0.0);
  for (uint i = 0u; i < counts.example_count; ++i) {
    const float a = alpha[i];
    if (a != 0.0) o += a * detail[i * counts.layout_count + v].xyz;
  }
  // o rotated by qb / |qb| without the square root: o + (2 / |qb|²) (w t + u × t),
  // t = u × o. A zero blend is the identity, as in the CPU reference.
  const float n2 = dot(qb, qb);
  const vec3 t = cross(qb.xyz, o);
  p += o + (n2 > 0.0 ? 2.0 / n2 : 0.0) * (qb.w * t + cross(qb.xyz, t));
  render_vertices[v].position = vec4(p, 1.0);
}

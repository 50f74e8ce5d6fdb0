#version 450
// Dispatch 1 of the upsampler, one invocation per layout vertex v, into the
// output's position:
//   p_v = Σ_k w_k (rotate(q_k, P_v − o) + t_k) + R_v Σ_i α_i d_v^(i)
//   R_v = R(normalize(Σ_k w_k s_k q_k)),  s_k = sign(q_k · q_first)
// with (q_k, t_k) the coarse transforms GpuInstance::update wrote: seven
// floats read and two cross products per influence. The loops are uniform across invocations: all 8
// influence slots (an unused one has weight 0) and every example (α is the
// same for the whole dispatch). Where update() was given per-coarse-vertex
// α (per_vertex_alpha, uniform too), α_i is instead the influences' blend
// Σ_k w_k coarse_alpha[j_k, i], as the skinning blends their frames.
#extension GL_GOOGLE_include_directive : require
#include "upsample_layout.glsl"

layout(local_size_x = 64) in;

vec3 P;
vec3 p = vec3(0.0);
vec4 qb = vec4(0.0);
vec4 q_first;

// Influence (j, w): its frame's image of P, and its quaternion sign-aligned
// with the first influence's, as the CPU reference aligns each pair.
void influence(const uint j, const float w) {
  const vec4 q = transforms[2u * j];
  p += w * (rotate(q, P) + transforms[2u * j + 1u].xyz);
  qb += (dot(q, q_first) < 0.0 ? -w : w) * q;
}

void main() {
  const uint v = gl_GlobalInvocationID.x;
  if (v >= counts.layout_count) return;

  P = rest[v].xyz;
  const uvec4 i0 = influence_index[2u * v], i1 = influence_index[2u * v + 1u];
  const vec4 w0 = influence_weight[2u * v], w1 = influence_weight[2u * v + 1u];
  // The first influence's quaternion, read once; its own sign test is +.
  q_first = transforms[2u * i0.x];
  p = w0.x * (rotate(q_first, P) + transforms[2u * i0.x + 1u].xyz);
  qb = w0.x * q_first;
  influence(i0.y, w0.y);
  influence(i0.z, w0.z);
  influence(i0.w, w0.w);
  influence(i1.x, w1.x);
  influence(i1.y, w1.y);
  influence(i1.z, w1.z);
  influence(i1.w, w1.w);

  vec3 o = vec3(0.0);
  if (per_vertex_alpha == 0u) {
    for (uint i = 0u; i < counts.example_count; ++i) {
      const float a = alpha[i];
      if (a != 0.0) o += a * detail[i * counts.layout_count + v].xyz;
    }
  } else {
    const uint e = counts.example_count;
    for (uint i = 0u; i < e; ++i) {
      const float a = w0.x * coarse_alpha[i0.x * e + i] + w0.y * coarse_alpha[i0.y * e + i] +
                      w0.z * coarse_alpha[i0.z * e + i] + w0.w * coarse_alpha[i0.w * e + i] +
                      w1.x * coarse_alpha[i1.x * e + i] + w1.y * coarse_alpha[i1.y * e + i] +
                      w1.z * coarse_alpha[i1.z * e + i] + w1.w * coarse_alpha[i1.w * e + i];
      if (a != 0.0) o += a * detail[i * counts.layout_count + v].xyz;
    }
  }
  // o rotated by qb / |qb| without the square root: o + (2 / |qb|²) (w t + u × t),
  // t = u × o. A zero blend is the identity, as in the CPU reference.
  const float n2 = dot(qb, qb);
  const vec3 t = cross(qb.xyz, o);
  p += o + (n2 > 0.0 ? 2.0 / n2 : 0.0) * (qb.w * t + cross(qb.xyz, t));
  render_vertices[v].position = vec4(p, 1.0);
}

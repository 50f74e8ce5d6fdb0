#version 450
// Dispatch 1 of the upsampler, one invocation per coarse vertex j: its frame
// (q_j, c_j) as the rotation q_j and the translation c_j − R_j (C_j − o)
// that the positions dispatch applies to each rest position relative to o.
// Done once here instead of once per influence of every vertex.
#extension GL_GOOGLE_include_directive : require
#include "upsample_layout.glsl"

layout(local_size_x = 64) in;

void main() {
  const uint j = gl_GlobalInvocationID.x;
  if (j >= counts.coarse_count) return;
  const vec4 q = frames[j].rotation;
  const vec3 c = frames[j].translation.xyz;
  transforms[2u * j] = q;
  transforms[2u * j + 1u] = vec4(c - rotate(q, coarse_rest[j].xyz), 0.0);
}

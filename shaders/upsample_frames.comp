#version 450
// Dispatch 1 of the upsampler, one invocation per coarse vertex j: its frame
// (q_j, c_j) as the 3x4 matrix the vertices blend, [R | c − R (C − o)], and
// q_j for the blended rotation. Done once here instead of once per influence
// of every vertex. R is the linear map the CPU reference's quaternion rotation
// applies, v + 2w (u × v) + 2 u × (u × v), written as a matrix.
#extension GL_GOOGLE_include_directive : require
#include "upsample_layout.glsl"

layout(local_size_x = 64) in;

void main() {
  const uint j = gl_GlobalInvocationID.x;
  if (j >= counts.coarse_count) return;
  const vec4 q = frames[j].rotation;
  const vec3 c = frames[j].translation.xyz;
  const vec3 C = coarse_rest[j].xyz;
  const float x = q.x, y = q.y, z = q.z, w = q.w;
  const vec3 r0 = vec3(1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - z * w), 2.0 * (x * z + y * w));
  const vec3 r1 = vec3(2.0 * (x * y + z * w), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - x * w));
  const vec3 r2 = vec3(2.0 * (x * z - y * w), 2.0 * (y * z + x * w), 1.0 - 2.0 * (x * x + y * y));
  transforms[4u * j] = vec4(r0, c.x - dot(r0, C));
  transforms[4u * j + 1u] = vec4(r1, c.y - dot(r1, C));
  transforms[4u * j + 2u] = vec4(r2, c.z - dot(r2, C));
  transforms[4u * j + 3u] = q;
}

#version 450
// The GPU yardstick of bench_upsample (Baseline/lbs_gpu, issue 15): the
// skinning compute shader a game programmer writes in an afternoon. One
// invocation per render vertex, its vertex record in render order, K = 8
// bone matrices (3x4, rows) blended and applied to the rest position;
// positions only. Not part of the runtime.
layout(local_size_x = 64) in;

struct SkinnedVertex {
  vec4 rest;      // xyz
  uvec4 bone[2];  // 8 bone indices
  vec4 weight[2]; // 8 weights
};
layout(std430, set = 0, binding = 0) readonly buffer Vertices { SkinnedVertex vertices[]; };
layout(std430, set = 0, binding = 1) readonly buffer Bones { vec4 bones[]; };  // 3 rows per bone
layout(std430, set = 0, binding = 2) writeonly buffer Positions { vec4 positions[]; };
layout(push_constant) uniform Counts { uint vertex_count; } counts;

void main() {
  const uint r = gl_GlobalInvocationID.x;
  if (r >= counts.vertex_count) return;
  const vec4 p = vec4(vertices[r].rest.xyz, 1.0);
  vec4 m0 = vec4(0.0), m1 = vec4(0.0), m2 = vec4(0.0);
  for (uint h = 0u; h < 2u; ++h) {
    const uvec4 b = vertices[r].bone[h];
    const vec4 w = vertices[r].weight[h];
    for (uint k = 0u; k < 4u; ++k) {
      const uint j = 3u * b[k];
      m0 += w[k] * bones[j];
      m1 += w[k] * bones[j + 1u];
      m2 += w[k] * bones[j + 2u];
    }
  }
  positions[r] = vec4(dot(m0, p), dot(m1, p), dot(m2, p), 1.0);
}

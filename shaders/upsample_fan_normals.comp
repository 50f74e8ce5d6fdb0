#version 450
// Dispatch 2 of the upsampler, one invocation per render vertex r: the
// area-weighted normal of the triangles around its shell vertex,
// normalize(Σ (p_prev − p_r) × (p_this − p_r)) along its fan's strips, into
// the output's normal (w = 0). A closed fan costs one index and one position
// load per triangle (the CPU reference's gather reads the triangle id, three
// indices and three positions). A vertex whose face normals sum to zero gets
// a zero normal, as in the reference.
#extension GL_GOOGLE_include_directive : require
#include "upsample_layout.glsl"

layout(local_size_x = 64) in;

void main() {
  const uint r = gl_GlobalInvocationID.x;
  if (r >= counts.render_count) return;
  const vec3 p = render_vertices[r].position.xyz;
  vec3 n = vec3(0.0);
  vec3 first = vec3(0.0), previous = vec3(0.0);
  const uint end = fan_offsets[r + 1u];
  for (uint f = fan_offsets[r]; f < end; ++f) {
    const uint entry = fan_strips[f];
    const vec3 x = render_vertices[entry & kEntryIndex].position.xyz - p;
    if ((entry & kStripStart) != 0u) first = x;
    else n += cross(previous, x);
    if ((entry & kRingEnd) != 0u) n += cross(x, first);
    previous = x;
  }
  const float l = length(n);
  render_vertices[r].normal = vec4(l > 0.0 ? n / l : vec3(0.0), 0.0);
}

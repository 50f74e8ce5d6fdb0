#version 450
// Dispatch 3 of the upsampler, one invocation per render vertex r: the
// area-weighted normal of the triangles around its shell vertex,
// normalize(Σ (p_b − p_r) × (p_c − p_r)) over its fan's pairs, and the
// RenderVertex {position (w = 1), normal (w = 0)}. Each triangle costs two
// index loads and two position loads (the CPU reference's gather reads three
// indices and three positions, and the triangle id). A vertex whose face
// normals sum to zero gets a zero normal, as in the reference.
#extension GL_GOOGLE_include_directive : require
#include "upsample_layout.glsl"

layout(local_size_x = 64) in;

void main() {
  const uint r = gl_GlobalInvocationID.x;
  if (r >= counts.render_count) return;
  const vec3 p = positions[r].xyz;
  vec3 n = vec3(0.0);
  const uint end = fan_offsets[r + 1u];
  for (uint f = fan_offsets[r]; f < end; ++f) {
    const uvec2 bc = fan_pairs[f];
    n += cross(positions[bc.x].xyz - p, positions[bc.y].xyz - p);
  }
  const float l = length(n);
  render_vertices[r].position = vec4(p, 1.0);
  render_vertices[r].normal = vec4(l > 0.0 ? n / l : vec3(0.0), 0.0);
}

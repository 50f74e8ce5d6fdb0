#version 450
// Pass 2 of the upsampler, one invocation per render vertex r: copy the
// position of its shell vertex v = render_to_shell[r] and gather the normal,
// normalize(Σ over the shell triangles around v of (b − a) × (c − a)), through
// the CSR vertex→triangle table. A gather, so no atomics. Writes a
// RenderVertex {position (w = 1), normal (w = 0)}. A vertex whose face
// normals sum to zero gets a zero normal, as in the CPU reference.
#extension GL_GOOGLE_include_directive : require
#include "upsample_common.glsl"

layout(local_size_x = 64) in;

void main() {
  const uint r = gl_GlobalInvocationID.x;
  if (r >= counts.render_count) return;

  const uint v = render_to_shell[r];
  precise vec3 n = vec3(0.0);
  const uint end = vertex_triangle_offsets[v + 1u];
  for (uint t = vertex_triangle_offsets[v]; t < end; ++t) {
    const uint tri = 3u * vertex_triangles[t];
    const vec3 a = shell_positions[shell_triangles[tri]].xyz;
    const vec3 b = shell_positions[shell_triangles[tri + 1u]].xyz;
    const vec3 c = shell_positions[shell_triangles[tri + 2u]].xyz;
    precise vec3 e = vec3(b.x - a.x, b.y - a.y, b.z - a.z);
    precise vec3 f = vec3(c.x - a.x, c.y - a.y, c.z - a.z);
    n.x += e.y * f.z - e.z * f.y;
    n.y += e.z * f.x - e.x * f.z;
    n.z += e.x * f.y - e.y * f.x;
  }
  precise float l = sqrt(n.x * n.x + n.y * n.y + n.z * n.z);
  if (l > 0.0) {
    n.x /= l;
    n.y /= l;
    n.z /= l;
  }
  render_vertices[r].position = vec4(shell_positions[v].xyz, 1.0);
  render_vertices[r].normal = vec4(n, 0.0);
}

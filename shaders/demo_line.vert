#version 450
// shellik-demo: coloured lines and overlay triangles (grid, markers, coarse
// mesh, text), positions transformed by one matrix (identity for the overlay).
layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_color;

layout(push_constant) uniform Push {
  mat4 view_proj;
} push;

layout(location = 0) out vec3 color;

void main() {
  color = in_color;
  gl_Position = push.view_proj * vec4(in_position, 1.0);
}

#version 450
// shellik-demo: the render mesh, read straight from the GPU upsampler's
// output buffer (shellik/upsample.h RenderVertex: position w=1, normal w=0).
layout(location = 0) in vec4 in_position;
layout(location = 1) in vec4 in_normal;

layout(push_constant) uniform Push {
  mat4 view_proj;
  vec4 eye;    // camera position (world)
  vec4 color;  // base colour (linear)
} push;

layout(location = 0) out vec3 world_position;
layout(location = 1) out vec3 world_normal;

void main() {
  world_position = in_position.xyz;
  world_normal = in_normal.xyz;
  gl_Position = push.view_proj * vec4(in_position.xyz, 1.0);
}

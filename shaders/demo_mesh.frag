#version 450
// shellik-demo: two-sided Lambert + Blinn-Phong with a key, a fill and a sky
// term, gamma-encoded for a UNORM target.
layout(location = 0) in vec3 world_position;
layout(location = 1) in vec3 world_normal;

layout(push_constant) uniform Push {
  mat4 view_proj;
  vec4 eye;
  vec4 color;
} push;

layout(location = 0) out vec4 out_color;

void main() {
  vec3 n = normalize(world_normal);
  vec3 v = normalize(push.eye.xyz - world_position);
  if (dot(n, v) < 0.0) n = -n;
  const vec3 key = normalize(vec3(0.45, 0.8, 0.35));
  const vec3 fill = normalize(vec3(-0.6, 0.3, -0.5));
  float diffuse = max(dot(n, key), 0.0);
  float fill_term = 0.35 * max(dot(n, fill), 0.0);
  float sky = 0.25 + 0.15 * n.y;
  vec3 h = normalize(key + v);
  float specular = 0.25 * pow(max(dot(n, h), 0.0), 32.0);
  vec3 linear = push.color.rgb * (diffuse + fill_term + sky) + vec3(specular);
  out_color = vec4(pow(clamp(linear, 0.0, 1.0), vec3(1.0 / 2.2)), 1.0);
}

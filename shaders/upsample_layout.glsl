// The bindings of the three upsampling dispatches (runtime/gpu/src/upsample_pass.cpp
// creates the matching descriptor set layouts and builds the binding's arrays,
// gpu_layout.cpp). The binding is rearranged once, at create_binding, for
// these shaders: "layout vertices" are the render vertices in render order
// (a seam vertex's shell data copied to each of its copies), followed by the
// few shell vertices that some render vertex's triangles use but that have
// no render vertex of their own. Positions are relative to the rest
// bounding box's centre o, so R P + t does not cancel digits far from 0.
// Each per-vertex array is indexed by the layout vertex, so consecutive
// invocations read consecutive records.

// Set 0: one asset level's binding (GpuBinding), read-only.
layout(std430, set = 0, binding = 0) readonly buffer Rest { vec4 rest[]; };                // P − o, w unused
layout(std430, set = 0, binding = 1) readonly buffer InfluenceIndex { uvec4 influence_index[]; };  // [2 lv + h]
layout(std430, set = 0, binding = 2) readonly buffer InfluenceWeight { vec4 influence_weight[]; }; // [2 lv + h]
layout(std430, set = 0, binding = 3) readonly buffer Detail { vec4 detail[]; };            // [i * layout_count + lv]
layout(std430, set = 0, binding = 4) readonly buffer CoarseRest { vec4 coarse_rest[]; };   // C − o
layout(std430, set = 0, binding = 5) readonly buffer FanOffsets { uint fan_offsets[]; };   // render_count + 1
// Per render vertex r, the triangles around its shell vertex as pairs (b, c)
// of layout vertices whose face normal is (p_b − p_r) × (p_c − p_r): the
// triangle turned so that r's corner comes first (a triangle without that
// corner is three pairs, its edges, which sum to the same normal).
layout(std430, set = 0, binding = 6) readonly buffer FanPairs { uvec2 fan_pairs[]; };

// Set 1: one instance's slot (GpuInstance).
struct CoarseFrame {
  vec4 rotation;     // unit quaternion (x, y, z, w)
  vec4 translation;  // deformed position c_j, w unused
};
struct RenderVertex {
  vec4 position;  // w = 1
  vec4 normal;    // w = 0
};
layout(std430, set = 1, binding = 0) readonly buffer Frames { CoarseFrame frames[]; };
layout(std430, set = 1, binding = 1) readonly buffer Alpha { float alpha[]; };
// Per coarse vertex j, written by upsample_frames.comp: [4 j + row] the rows
// of the 3x4 matrix [R_j | c_j − R_j (C_j − o)], [4 j + 3] the quaternion q_j.
layout(std430, set = 1, binding = 2) buffer Transforms { vec4 transforms[]; };
layout(std430, set = 1, binding = 3) buffer Positions { vec4 positions[]; };  // per layout vertex, w = 1
layout(std430, set = 1, binding = 4) writeonly buffer Output { RenderVertex render_vertices[]; };

layout(push_constant) uniform Counts {
  uint layout_count;
  uint render_count;
  uint coarse_count;
  uint example_count;
} counts;

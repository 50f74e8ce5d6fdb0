// The bindings of the two upsampling dispatches (runtime/gpu/src/upsample_pass.cpp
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
layout(std430, set = 0, binding = 4) readonly buffer FanOffsets { uint fan_offsets[]; };   // render_count + 1
// Per render vertex r, the triangles around its shell vertex as strips of
// layout vertices x_0, x_1, ...: each entry after a strip's first closes the
// triangle (r, previous, this), whose face normal is
// (p_prev − p_r) × (p_this − p_r), the reference's (b − a) × (c − a) with
// the triangle turned to start at r's corner. kStripStart marks an entry
// that begins a strip. A strip that ends where it began (a closed fan) leaves
// its last entry out and marks the one before it kRingEnd, which also closes
// the triangle (r, this, strip's first): a closed fan of m triangles is m
// entries, one index and one position load a triangle. A triangle without
// r's corner is its three edges, strips of two, which sum to the same normal.
const uint kStripStart = 0x80000000u;
const uint kRingEnd = 0x40000000u;
const uint kEntryIndex = 0x3fffffffu;
layout(std430, set = 0, binding = 5) readonly buffer FanStrips { uint fan_strips[]; };

// Set 1: one instance's slot (GpuInstance).
struct RenderVertex {
  vec4 position;  // w = 1
  vec4 normal;    // w = 0
};
// Per coarse vertex j, written by GpuInstance::update on the CPU (and copied
// to device-local memory where the upload memory is not): [2 j] the
// quaternion q_j, [2 j + 1] the translation t_j = c_j − R_j (C_j − o) (w
// unused), so that vertex P's image under frame j is rotate(q_j, P − o) + t_j.
// Seven floats an influence instead of a 3x4 matrix's twelve plus q_j's
// four: on lavapipe every non-uniform load is a loop over the SIMD lanes, one
// per component, and these loads were most of the positions dispatch's time.
layout(std430, set = 1, binding = 0) readonly buffer Transforms { vec4 transforms[]; };
// α, and the flag GpuInstance::update sets with it: 1 when the slot's
// detail weights come per coarse vertex (CoarseAlpha) instead.
layout(std430, set = 1, binding = 1) readonly buffer Alpha {
  uint per_vertex_alpha;
  float alpha[];
};
// Per layout vertex: the render vertices (the engine's vertex buffer, whose
// first render_count entries it draws), then the extra ones. The positions
// dispatch writes .position, the normals dispatch reads positions and writes
// .normal.
layout(std430, set = 1, binding = 2) buffer Output { RenderVertex render_vertices[]; };
// Per coarse vertex j, its own example weights [j * example_count + i]
// (UpsampleJob::coarse_alpha), read where per_vertex_alpha is 1; copied to
// device-local memory with the transforms where those are.
layout(std430, set = 1, binding = 3) readonly buffer CoarseAlpha { float coarse_alpha[]; };

// v rotated by the linear map the CPU reference's quaternion rotation
// applies, v + 2w (u × v) + 2 u × (u × v): exact rotation for a unit q, and
// the same map the reference applies to a q a little off unit length
// (GpuInstance::update applies it too, to the coarse rest positions).
vec3 rotate(const vec4 q, const vec3 v) {
  const vec3 a = cross(q.xyz, v);
  return v + 2.0 * (q.w * a + cross(q.xyz, a));
}

layout(push_constant) uniform Counts {
  uint layout_count;
  uint render_count;
  uint coarse_count;
  uint example_count;
} counts;

// Bindings shared by the two upsampling passes (runtime/gpu/src/upsample_pass.cpp
// creates the matching descriptor set layouts). The arrays are the
// std430 images of shellik::UpsampleData (runtime/include/shellik/upsample.h),
// bound as they are.
//
// Every float expression is `precise` (SPIR-V NoContraction): the driver may
// not fuse a multiply and an add into an FMA, so the GPU rounds the way the
// CPU reference does (runtime/src/quaternion_math.h), operation for operation.

// Set 0: one asset level's binding (GpuBinding), read-only.
struct Influences {
  uint index[8];
  float weight[8];
};
layout(std430, set = 0, binding = 0) readonly buffer ShellRest { vec4 shell_rest[]; };
layout(std430, set = 0, binding = 1) readonly buffer CoarseRest { vec4 coarse_rest[]; };
layout(std430, set = 0, binding = 2) readonly buffer InfluenceTable { Influences influences[]; };
layout(std430, set = 0, binding = 3) readonly buffer Detail { vec4 detail[]; };  // [i * shell_count + v]
layout(std430, set = 0, binding = 4) readonly buffer ShellTriangles { uint shell_triangles[]; };
layout(std430, set = 0, binding = 5) readonly buffer VertexTriangleOffsets { uint vertex_triangle_offsets[]; };
layout(std430, set = 0, binding = 6) readonly buffer VertexTriangles { uint vertex_triangles[]; };
layout(std430, set = 0, binding = 7) readonly buffer RenderToShell { uint render_to_shell[]; };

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
layout(std430, set = 1, binding = 2) buffer ShellScratch { vec4 shell_positions[]; };  // xyz used
layout(std430, set = 1, binding = 3) writeonly buffer Output { RenderVertex render_vertices[]; };

layout(push_constant) uniform Counts {
  uint shell_count;
  uint render_count;
  uint example_count;
} counts;

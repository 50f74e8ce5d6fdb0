// Carrying a coarse solution to the render mesh (DESIGN.md §6): the data
// contract shared by the CPU reference upsampler here and the Vulkan compute
// pass (runtime/gpu, shaders/), and the CPU reference itself.
//
// The binding lives on the *shell* mesh: the render mesh with bit-identical
// positions welded (glTF splits vertices at UV and normal seams). Each shell
// vertex v has up to kMaxInfluences coarse influences j with weights w_vj
// (summing to 1) and, per example i, a detail offset d_v^(i) in the vertex's
// local frame. Per frame each coarse vertex j has a rigid frame: a unit
// quaternion q_j and its deformed position c_j (see frames.h). Then
//
//   shell position   p_v = Σ_j w_vj (R(q_j) (P_v − C_j) + c_j) + R_v Σ_i α_i d_v^(i)
//   blended frame    R_v = R(normalize(Σ_j w_vj s_j q_j)),  s_j = sign(q_j · q_first)
//   render vertex r  position = p_{shell(r)},
//                    normal   = normalize(Σ over shell triangles t around shell(r)
//                               of the (area-weighted) face normal of t)
//
// with P_v, C_j the rest positions. Where the solver mixes the examples per
// region, each coarse vertex j has its own weights α_j (UpsampleJob::
// coarse_alpha), and shell vertex v uses α_v,i = Σ_j w_vj α_j,i (the
// skinning's influences and weights) in place of α_i. The baker computes
// d_v^(i) with this exact formula at example i's coarse pose, so α = e_i at
// that pose reproduces example i (up to float rounding). Normals are smooth across welded seams;
// UVs and other attributes stay with the render vertices, which keep their
// order and count.
//
// Everything is float and std430-compatible. The GPU pass rearranges these
// arrays once, at GpuBinding creation, into render order for its shaders
// (runtime/gpu/src/gpu_layout.h).
#pragma once

#include <cstdint>
#include <span>

#include "shellik/export.h"
#include "shellik/status.h"

namespace shellik {

inline constexpr std::uint32_t kMaxInfluences = 8;

struct Float4 {
  float x = 0, y = 0, z = 0, w = 0;
};
struct Float3 {
  float x = 0, y = 0, z = 0;
};

// One shell vertex's influences; unused slots have weight 0 and index 0.
struct Influences {
  std::uint32_t index[kMaxInfluences];
  float weight[kMaxInfluences];
};
static_assert(sizeof(Influences) == 64);

// A coarse vertex's rigid frame for one frame of animation.
struct CoarseFrame {
  float rotation[4];     // unit quaternion (x, y, z, w)
  float translation[4];  // deformed position c_j (x, y, z), w unused (0)
};
static_assert(sizeof(CoarseFrame) == 32);

// What the GPU pass writes per render vertex: a layout usable as vertex input.
struct RenderVertex {
  float position[4];  // w = 1
  float normal[4];    // w = 0
};
static_assert(sizeof(RenderVertex) == 32);

// Read-only views of one level's binding (normally straight into an asset).
struct SHELLIK_API UpsampleData {
  std::uint32_t shell_vertex_count = 0;
  std::uint32_t render_vertex_count = 0;
  std::uint32_t coarse_vertex_count = 0;
  std::uint32_t example_count = 0;
  std::span<const Float4> shell_rest;            // P_v, shell_vertex_count
  std::span<const Float4> coarse_rest;           // C_j, coarse_vertex_count
  std::span<const Influences> influences;        // shell_vertex_count
  std::span<const Float4> detail;                // example-major: [i * shell_vertex_count + v]
  std::span<const std::uint32_t> shell_triangles;        // 3 per triangle, shell indices
  std::span<const std::uint32_t> vertex_triangle_offsets;  // shell_vertex_count + 1 (CSR)
  std::span<const std::uint32_t> vertex_triangles;       // triangle ids around each shell vertex
  std::span<const std::uint32_t> render_to_shell;        // render_vertex_count

  // Checks every count and index (influence and triangle indices, the CSR),
  // and that weights and rest positions are finite. O(size); the asset loader
  // calls it once, so the upsamplers need not.
  Status validate() const;
  // The centre of the shell rest pose's bounding box, in double: the fast
  // layouts' origin (CPU and GPU), so that R P + t does not cancel digits
  // for a mesh modelled far from 0. Needs shell_rest non-empty.
  void rest_box_centre(double out[3]) const;
};

// The CPU reference upsampler, a job in the ozz-animation style: fill the
// fields, validate(), run(). Allocation-free; `shell_scratch` holds the shell
// positions between the two passes (shell_vertex_count entries, caller-owned).
// run_shell_pass() runs the first pass only and leaves the shell positions in
// `shell_scratch` (`positions` and `normals` unused): Instance::start_from
// carries a coarse solve to a finer level that way.
struct SHELLIK_API UpsampleJob {
  const UpsampleData* data = nullptr;
  std::span<const CoarseFrame> frames;   // coarse_vertex_count
  std::span<const float> alpha;          // example_count
  std::span<const float> coarse_alpha;   // optional: coarse_vertex_count × example_count, vertex-major
                                         // ([j · example_count + i]); empty: `alpha` everywhere
  std::span<Float3> shell_scratch;       // shell_vertex_count
  std::span<Float3> positions;           // render_vertex_count (output)
  std::span<Float3> normals;             // render_vertex_count (output), or empty: skip normals

  Status validate() const;        // counts, finite frames, α and coarse_alpha (not the data: see UpsampleData)
  // validate(), then both passes. A non-finite output (a pose near float
  // range) is refused with kNumericalFailure naming the vertex; the spans
  // then hold a partial result.
  Status run() const;
  Status run_shell_pass() const;  // the same checks without the render spans, then the first pass
};

// The blended frame rotation R_v of shell vertex v as a unit quaternion,
// computed exactly as UpsampleJob's first pass does (the baker expresses the
// examples' detail in this frame).
SHELLIK_API void blended_rotation(const UpsampleData& data, std::span<const CoarseFrame> frames, std::uint32_t v, float q[4]);

}  // namespace shellik

// The binding rearranged for the fast shaders (shaders/upsample_layout.glsl):
// per-vertex arrays in render order, followed by the shell vertices that a
// render vertex's triangles use without a render vertex of their own, rest
// positions relative to the rest box's centre, and each render vertex's
// triangle fan as strips of vertices (its own corner implied). Built once per
// binding on the CPU, O(size) (O(valence²) per vertex up to kMaxChainedValence).
#pragma once

#include <cstdint>
#include <vector>

#include "shellik/status.h"
#include "shellik/upsample.h"

namespace shellik::gpu::detail {

struct GpuLayout {
  std::uint32_t layout_count = 0;  // render vertices, then the extra shell vertices
  std::uint32_t render_count = 0, coarse_count = 0, example_count = 0;
  std::vector<Float4> rest;                    // layout_count: P − o
  std::vector<std::uint32_t> influence_index;  // 8 per layout vertex
  std::vector<float> influence_weight;         // 8 per layout vertex
  std::vector<Float4> detail;                  // example-major, [i * layout_count + v]
  std::vector<Float4> coarse_rest;             // coarse_count: C − o
  std::vector<std::uint32_t> fan_offsets;      // render_count + 1
  std::vector<std::uint32_t> fan_strips;       // layout vertices and flags (kStripStart, kRingEnd)
};

// shaders/upsample_layout.glsl's flags on a fan entry: it begins a strip;
// it ends a strip that closes back to the strip's first entry (left out).
inline constexpr std::uint32_t kStripStart = 0x80000000u;
inline constexpr std::uint32_t kRingEnd = 0x40000000u;
inline constexpr std::uint32_t kEntryIndex = kRingEnd - 1;  // the layout vertex
// Fans with more triangles than this are not chained into strips (a strip of
// two per triangle): chaining is quadratic in the valence.
inline constexpr std::size_t kMaxChainedValence = 64;

// `data` must be valid (UpsampleData::validate()). kInvalidArgument when a
// count overflows 32 bits.
Status build_gpu_layout(const UpsampleData& data, GpuLayout* out);

}  // namespace shellik::gpu::detail

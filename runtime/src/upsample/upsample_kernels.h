// Phase 2 of the fast upsampler (fast_upsample.h): the inner loop over one
// block of 8 render vertices, in two builds, portable C++ and AVX2+FMA,
// picked once from the CPU like the solver's block kernels.
//
// A block's record (UpsampleLayout::blocks_, 8 floats a row, one lane per
// vertex): rows 0-2 rest position P − o, then per example i rows 3 + 3i + c
// its detail d^(i).
#pragma once

#include <cstddef>
#include <cstdint>

#include "shellik/fast_upsample.h"

namespace shellik::detail {

inline constexpr std::uint32_t kBlock = 8;
inline constexpr std::uint32_t kNoParent = 0xffffffffu;

// The layout's arrays as the kernels read them.
struct UpsampleLayoutAccess {
  static const std::uint32_t* index(const UpsampleLayout& l) { return l.index_.data()->v; }
  static const float* weight(const UpsampleLayout& l) { return l.weight_.data()->v; }
  static const float* blocks(const UpsampleLayout& l) { return l.blocks_.data()->v; }
  static const float* origin(const UpsampleLayout& l) { return l.origin_; }
  static const std::uint32_t* fan_offsets(const UpsampleLayout& l) { return l.fan_offsets_.data(); }
  static const std::uint32_t* fan_corners(const UpsampleLayout& l) { return l.fan_corners_.data(); }
  static const UpsampleLayout* layout_of(const UpsampleFrame& f) { return f.layout_; }
};

inline std::uint32_t block_rows(std::uint32_t example_count) { return 3 + 3 * example_count; }

struct BlockInputs {
  const std::uint32_t* index;          // 8 per render vertex
  const float* weight;                 // 8 per render vertex
  const float* blocks;                 // block_rows(example_count) rows of 8 per block
  std::uint32_t example_count;
  const CoarseTransform* transforms;   // phase 1's
  bool signs_aligned;                  // phase 1's
  const float* alpha;                  // example_count
  // coarse_count × example_count, vertex-major (UpsampleJob::coarse_alpha),
  // fewer than 2^31 entries; nullptr: `alpha` everywhere.
  const float* coarse_alpha;
};

// Example i's weight at render vertex `vertex` from the per-coarse-vertex
// weights: its influences' blended as the skinning blends their frames, in
// the reference's order (unused slots add w = 0).
inline float blended_alpha(const BlockInputs& in, std::size_t vertex, std::uint32_t i) {
  const std::uint32_t* idx = in.index + kBlock * vertex;
  const float* w = in.weight + kBlock * vertex;
  float a = 0;
  for (std::uint32_t k = 0; k < kBlock; ++k)
    a += w[k] * in.coarse_alpha[static_cast<std::size_t>(idx[k]) * in.example_count + i];
  return a;
}

// One block's positions, a row per component, a lane per vertex.
struct BlockOutputs {
  alignas(32) float row[3][kBlock];
};

// Computes block `block` (all 8 lanes) into `out`; returns a bit per lane
// whose position is finite.
using BlockKernel = unsigned (*)(const BlockInputs& in, std::uint32_t block, BlockOutputs* out);

BlockKernel find_upsample_kernel(UpsampleKernel kernel);  // nullptr: not on this CPU
const char* upsample_kernel_name(BlockKernel kernel);

// The reference's per-vertex signs where phase 1 could not align them: the
// quaternion weight of influence k is −w_k when q_k · q_first < 0, computed
// exactly as UpsampleJob computes it (scalar float, the same expression), so
// both make the same choice near 0. Out of line so that it is never compiled
// for AVX2 (a fused multiply-add would round the dot product differently).
void reference_signed_weights(const std::uint32_t* index, const float* weight, const CoarseTransform* transforms,
                              float* signed_weight);

// One render vertex's position in double precision, for a lane the kernel
// found non-finite. Returns false when it still does not fit in float.
bool careful_position(const BlockInputs& in, std::uint32_t vertex, float position[3]);

}  // namespace shellik::detail

// Yardsticks for the upsampler (issue 15): the loops a game programmer writes
// in an afternoon, on the same binding (UpsampleData: influences, frames,
// detail) as shellik's upsampler, so that every shellik row can be read as a
// ratio to them. Plain scalar float code, one thread; the compiler may
// vectorise what it can (-O2/-O3, no intrinsics).
//
//   lbs:               p_r = Σ_j w_j (R_j P_v + t_j), positions only
//   lbs_detail_normals: the same, plus p_r += M_v Σ_i α_i d_v^(i) with the
//                       blended matrix M_v = Σ_j w_j R_j, and the normal
//                       n_r = normalize(M_v n_v) from rest normals
//
// t_j = c_j − R_j C_j: the bone matrices, rebuilt from the frames every call
// (a skinning pass pays for them too).
#pragma once

#include <span>
#include <vector>

#include "shellik/upsample.h"

namespace shellik::bench {

// The bone matrices of every coarse frame, 12 floats each (3x4 row-major
// [R | c − R C]) into `out` (12 × coarse_vertex_count floats). The GPU
// yardstick uploads these each frame, as a game's animation system does.
void bone_matrices(const UpsampleData& data, std::span<const CoarseFrame> frames, std::span<float> out);

struct LbsBaseline {
  // One 3x4 row-major matrix per coarse vertex, rebuilt by every run.
  mutable std::vector<float> bones;
  std::vector<Float3> rest_normals;  // per shell vertex (area-weighted), made once

  explicit LbsBaseline(const UpsampleData& data);
  void run(const UpsampleData& data, std::span<const CoarseFrame> frames, std::span<Float3> positions) const;
  void run_detail_normals(const UpsampleData& data, std::span<const CoarseFrame> frames, std::span<const float> alpha,
                          std::span<Float3> positions, std::span<Float3> normals) const;
};

}  // namespace shellik::bench

// A synthetic but valid upsampling binding for any triangle mesh, so the GPU
// pass can be tested and measured on real meshes before the baker makes real
// bindings (swap this for a baked asset's UpsampleData when it exists):
//   coarse vertices  every k-th vertex, about `coarse_count` of them;
//   influences       the 8 nearest coarse vertices (fewer if there are fewer),
//                    inverse-distance weights normalised to sum 1;
//   detail           uniform noise, `detail_scale` × the bbox diagonal;
//   shell            the mesh itself; CSR vertex→triangle table from its triangles;
//   render vertices  the shell vertices plus `duplicated_render_vertices`
//                    copies of random ones (a glTF seam), in shuffled order.
// Deterministic for a seed. Free of GoogleTest (the benchmark uses it too).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "shellik/types.h"
#include "shellik/upsample.h"

namespace shellik::testing {

struct SyntheticBindingOptions {
  std::uint32_t coarse_count = 200;
  std::uint32_t example_count = 4;
  std::uint32_t duplicated_render_vertices = 16;
  double detail_scale = 0.01;
  std::uint32_t seed = 1;
};

struct SyntheticBinding {
  std::uint32_t example_count = 0;
  double diagonal = 0;  // of the rest mesh's bounding box
  std::vector<Float4> shell_rest, coarse_rest, detail;
  std::vector<Influences> influences;
  std::vector<std::uint32_t> shell_triangles, vertex_triangle_offsets, vertex_triangles, render_to_shell;

  UpsampleData data() const;  // views into this object
};

SyntheticBinding make_synthetic_binding(std::span<const Vec3> rest, std::span<const Triangle> triangles,
                                        const SyntheticBindingOptions& options = {});

// Random rotations up to `max_angle` radians about random axes (half of them
// given as −q, the same rotation, to exercise the sign alignment), at the
// coarse rest positions moved by up to `max_shift` × the diagonal.
std::vector<CoarseFrame> random_frames(const SyntheticBinding& binding, std::uint32_t seed, double max_angle = 0.2,
                                       double max_shift = 0.02);

// α uniform in [-0.5, 1.0], with every fourth (counting from `seed`) set to
// exactly 0 (the CPU reference skips those).
std::vector<float> random_alpha(const SyntheticBinding& binding, std::uint32_t seed);

// Per-coarse-vertex α (UpsampleJob::coarse_alpha: coarse × examples,
// vertex-major), each uniform in [-0.5, 1.0] with every fifth exactly 0, so
// that neighbouring coarse vertices mix the examples differently.
std::vector<float> random_coarse_alpha(const SyntheticBinding& binding, std::uint32_t seed);

}  // namespace shellik::testing

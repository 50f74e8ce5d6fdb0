// Per-coarse-vertex rigid frames (DESIGN.md §6): the rotation that best maps a
// coarse vertex's rest one-ring edges onto its deformed ones, and its deformed
// position. They drive the upsampler (upsample.h).
//
// The rotation is the rotational part of the ring's covariance A = Σ_k d_k r_kᵀ
// (d: deformed edge, r: rest edge), found by the quaternion iteration of
// Müller, Bender, Chentanez and Macklin ("A robust method to extract the
// rotational part of deformations", 2016) with Newton's step in place of
// theirs where it is safe (quadratic instead of linear convergence; frames.cpp),
// warm started from the previous frame's rotation. Why not an SVD: the warm start makes the rotation
// continuous in time by construction (no sign or axis flips, so the render
// mesh never pops), it can never return a reflection, and a degenerate ring
// (all edges collapsed, A ≈ 0) simply keeps the previous rotation. A few
// iterations per frame suffice because consecutive frames are close.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "shellik/export.h"
#include "shellik/status.h"
#include "shellik/topology.h"
#include "shellik/types.h"
#include "shellik/upsample.h"
#include "shellik/allocator.h"

namespace shellik {

// The one-ring of every vertex as a CSR table: neighbours of v are
// ring_vertices[ring_offsets[v] .. ring_offsets[v+1]). Allocates (setup time).
SHELLIK_API void build_one_rings(const MeshTopology& topology, Vector<std::uint32_t>* ring_offsets,
                     Vector<std::uint32_t>* ring_vertices);

struct SHELLIK_API FrameFitJob {
  std::span<const Vec3> rest;                    // coarse rest positions C_j
  std::span<const std::uint32_t> ring_offsets;   // rest.size() + 1
  std::span<const std::uint32_t> ring_vertices;
  std::span<const Vec3> deformed;                // coarse deformed positions c_j
  // In: the previous rotations (the warm start; identity (0,0,0,1) for a cold
  // start). Out: the new frames.
  std::span<CoarseFrame> frames;
  // Iterations of the rotation extraction per vertex; it stops early once the
  // correction is below 1e-7 rad. 8 is plenty frame to frame; a cold start
  // far from rest (the baker's example frames) should use ~50.
  std::int32_t max_iterations = 8;
  // Start each rotation from the SVD polar decomposition of the ring's
  // covariance instead of the previous frame (reflections excluded): for a
  // first frame far from rest, where the iteration alone converges slowly
  // (large rotations) — the baker's example frames and an Instance's cold start.
  bool cold_start = false;

  Status validate() const;
  Status run() const;  // validate(), then fit; allocation-free
};

// Identity rotations and the rest positions as translations (a cold start).
SHELLIK_API void reset_frames(std::span<const Vec3> rest, std::span<CoarseFrame> frames);

}  // namespace shellik

// The render-mesh binding (DESIGN.md §6): for every fine (shell) vertex, up to
// kMaxInfluences coarse vertices and weights from a smooth prolongation.
//
// The prolongation is bi-harmonic: for each coarse vertex j, the function w_j
// with w_j = 1 at j, 0 at the other coarse vertices, and L M⁻¹ L w_j = 0 at the
// fine vertices (L: cotangent Laplacian with negative weights clamped, M:
// lumped Voronoi-ish area, both of the rest pose). Bi-harmonic rather than
// harmonic because harmonic weights have kinks at the anchors, which show as
// dents under rotation. The weights of all coarse vertices sum to 1 (the
// constant solves the system), so after keeping the K largest per vertex and
// renormalising, each vertex is an affine combination of nearby frames.
//
// Cost: one sparse factorisation of the fine system and one back-substitution
// per coarse vertex, batched and spread over `threads`.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "shellik/pose_set.h"
#include "shellik/status.h"
#include "shellik/upsample.h"

namespace shellik::baker {

struct BindingOptions {
  std::uint32_t max_influences = kMaxInfluences;  // K, 1..8
  std::int32_t threads = 2;                       // back-substitution workers
};

// `coarse_fine_vertex`: per coarse vertex, its fine index (distinct).
// Influences come out sorted by weight, largest first, ties by coarse index.
Status compute_binding(std::span<const Vec3> fine_rest, std::span<const Triangle> fine_triangles,
                       std::span<const std::int32_t> coarse_fine_vertex, const BindingOptions& options,
                       std::vector<Influences>* out);

// The binding of a coarser level through a finer one: fine → mid influences
// (per fine vertex, mid-level indices) composed with mid → coarse influences
// (per mid vertex), the K largest products kept and renormalised. A
// composition of two smooth prolongations is smooth, and it costs nothing
// next to a second factorisation of the fine system (11 s of the Igea's bake).
std::vector<Influences> compose_binding(std::span<const Influences> fine_to_mid, std::span<const Influences> mid_to_coarse,
                                        std::uint32_t max_influences);

}  // namespace shellik::baker

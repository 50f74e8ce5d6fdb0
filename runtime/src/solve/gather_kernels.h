// The normal equations gathered per unknown instead of scattered per term
// (issue 32: an iteration at the price of its factorisation).
//
// Scattered, each residual adds its g_a g_bᵀ to up to ten 3x3 blocks, its
// g_a c_tᵀ to 3 rows of the α border per vertex, and each such update is a
// load, a multiply-add and a store into memory the next term touches again.
// Gathered, the term pass only writes each term's gradient and residual
// once per incidence (a term on a free vertex); then every block, and every
// vertex's Jₓᵀr and α border rows, is one sum kept in registers and stored
// once. The same products, a fraction of the memory traffic
// (BENCHMARKS.md, "A frame's cost by phase").
//
// The reference kernel set keeps the per-term scatter: its bits are those of
// every earlier build (block_kernels.h, tests/data/compat).
#pragma once

#include <cstdint>

namespace shellik::detail {

// One free vertex's incidences j < count, each a term t on it with
// G_j = ∂r_t/∂x_v (the 4 doubles at g + 4 j, the 4th 0), (r_j, s_j) = (r_t,
// −√w_t) at weight + 2 j and the term's k example deltas at d[j] (∂r_t/∂α =
// s_j d_j): gradient[0..3) += Σ_j r_j G_j (Jₓᵀr), and with k > 0 its α
// border rows (3 x k, row-major, row stride k) = Σ_j G_j (s_j d_j)ᵀ. count
// may be 0. rows may not alias the inputs.
using GatherVertex = void (*)(double* gradient, double* rows, std::int32_t k, const double* g, const double* weight,
                              const double* const* d, std::int32_t count);

// The JᵀJ blocks: for each block s in [0, block_count), blocks[s] (3x3,
// column-major, 9 doubles) = Σ_p G_a G_bᵀ over its pairs p in
// [start[s], start[s + 1]), (a, b) = (pairs[2p], pairs[2p + 1]), G_j the
// 4 doubles at g + 4 j (the 4th zero, unread).
using GatherBlocks = void (*)(double* blocks, std::int32_t block_count, const std::int32_t* start,
                              const std::int32_t* pairs, const double* g);

void gather_vertex_portable(double* gradient, double* rows, std::int32_t k, const double* g, const double* weight,
                            const double* const* d, std::int32_t count);
void gather_blocks_portable(double* blocks, std::int32_t block_count, const std::int32_t* start,
                            const std::int32_t* pairs, const double* g);
#if (defined(__x86_64__) || defined(__i386__)) && (defined(__GNUC__) || defined(__clang__))
void gather_vertex_avx2(double* gradient, double* rows, std::int32_t k, const double* g, const double* weight,
                        const double* const* d, std::int32_t count);
void gather_blocks_avx2(double* blocks, std::int32_t block_count, const std::int32_t* start,
                        const std::int32_t* pairs, const double* g);
#endif

}  // namespace shellik::detail

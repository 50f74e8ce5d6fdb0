// The solver's inner loops, in three sets picked once per solver: AVX2+FMA
// (kBest where the CPU has it), portable C++ with the gathered assembly
// (kBest elsewhere) and the portable reference set (kPortable, frozen bits):
// the block Cholesky factorisation on 3x3 blocks padded to 4x3 (column-major,
// each column 4 doubles, the 4th zero), the scatter of one residual into the
// normal equations (reference) or their gathers (gather_kernels.h), and the
// dihedral angles of four bending hinges at once (hinge_kernels.h).
//
// Why padded blocks: a 3-double column fits no vector register, so Eigen's
// fixed 3x3 products mix scalar and packed SSE2 instructions. A 4-double
// column is one AVX register, and the left-looking update of one block,
// W -= A Bᵀ, becomes 9 fused multiply-adds on whole columns. The border
// (the α columns, row-major, `kp` = border rounded up to 4) gets the same
// treatment. Measured gain and the dispatch rule: docs/DECISIONS.md.
//
// The AVX2 path rounds differently (fused multiply-adds), so the same problem
// factorised on an AVX2 machine and on an older one differs in the last bits;
// on one machine the results are deterministic. LinearSolver::
// kBlockCholeskyPortable asks for the portable kernels on every CPU (replays
// that must match across machines).
#pragma once

#include <cstdint>

#include "gather_kernels.h"
#include "hinge_kernels.h"

namespace shellik::detail {

// A 3x3 block stored as 3 columns of 4 doubles (v[4c + r] = M(r, c), v[4c + 3] = 0).
struct alignas(32) PaddedBlock {
  double v[12];
};

// Where one residual's Gauss–Newton contributions go (NormalEquations'
// arrays): JᵀJ blocks (plain 3x3, 9 doubles column-major), the α border B
// (3 rows of `border` doubles per free vertex, row-major) and Jᵀr (3 per free
// vertex, then `border` for α).
struct TermScatter {
  double* blocks;
  double* border_rows;
  double* gradient;
  std::int32_t border;
  std::int32_t alpha_offset;  // index of ∂/∂α_0 in the gradient
};

struct BlockKernels {
  const char* name;
  // Dihedral angles (and gradients) of four bending hinges (hinge_kernels.h).
  HingeAnglesX4 hinge_angles_x4;
  // One residual r with gradients g (count x 3: stencil vertex a at g + 3a) on
  // `count` stencil vertices (free unknown f[a], or -1 if fixed), α
  // coefficients coeff (border of them): blocks[slots[pair]] += g_a g_bᵀ for
  // each pair a <= b (as stored: the lower unknown's side first), B rows of
  // each free vertex += g_a coeffᵀ, gradient += r (g, coeff).
  void (*scatter_term)(const TermScatter& out, const double* g, const std::int32_t* f,
                       const std::int32_t* slots, int count, double r, const double* coeff);
  // work[rows[p]] -= a[p] * bᵀ, p in [0, count): the left-looking update of
  // one column by the column holding `a` (b = that column's block in this row).
  void (*subtract_products_t)(PaddedBlock* work, const PaddedBlock* a, const std::int32_t* rows,
                              std::int32_t count, const PaddedBlock& b);
  // out[p] = work[rows[p]] * bᵀ: a finished column scaled by L(j,j)^-ᵀ.
  void (*products_t)(PaddedBlock* out, const PaddedBlock* work, const std::int32_t* rows,
                     std::int32_t count, const PaddedBlock& b);
  // For the border Z (3 rows of `kp` doubles per block node, row-major):
  // z[rows[p]] -= a[p] * zj, p in [0, count); zj is the 3 x kp panel of this column.
  void (*subtract_border_products)(double* z, std::int32_t kp, const PaddedBlock* a,
                                   const std::int32_t* rows, std::int32_t count, const double* zj);
  // panel (3 x kp, row-major) = b * panel, b a 3x3 block.
  void (*multiply_panel)(double* panel, std::int32_t kp, const PaddedBlock& b);
  // The normal equations gathered (gather_kernels.h): Jₓᵀr and the α
  // border per vertex, the JᵀJ blocks per block. Null in the reference set
  // (KernelIsa::kPortable): its assembly scatters per term as every earlier
  // build did, so that its bits stay those of the builds that baked old
  // assets (tests/data/compat).
  GatherVertex gather_vertex;
  GatherBlocks gather_blocks;
};

// kPortable: the reference set, the same bits on every CPU and in every
// build (LinearSolver::kBlockCholeskyPortable). kBest: AVX2 where the CPU has
// it, else kPortableGather: the portable kernels with the gathered border.
enum class KernelIsa { kBest, kPortable, kAvx2, kPortableGather };

// True if this build has the AVX2 kernels and this CPU runs them.
bool avx2_kernels_available();
// kBest: the fastest set this CPU runs. Null for kAvx2 where it cannot run.
const BlockKernels* find_block_kernels(KernelIsa isa);

}  // namespace shellik::detail

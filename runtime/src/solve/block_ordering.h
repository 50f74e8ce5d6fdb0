// Fill-reducing orderings of the vertex graph and the symbolic factorisation
// they lead to, for BlockCholesky::analyze. Two candidates are tried and the
// one with fewer block updates kept: AMD (Eigen's), which suits compact
// meshes, and reverse Cuthill–McKee, which suits long thin ones (a limb, the
// benchmark bar) where AMD's greedy choices scatter the fill.
//
// The baker makes this choice once per level on the whole vertex graph and
// stores it in the asset (asset_schema.h, kLevelEliminationOrder); a solver
// then keeps that order restricted to its free vertices. Restricting an
// elimination order to a subgraph never adds fill (the filled graph of the
// subgraph is a subgraph of the filled graph), and it keeps Eigen's AMD, whose
// sparse matrices allocate outside shellik's allocator hook, off the runtime.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>
#include "shellik/allocator.h"

namespace shellik::detail {

struct BlockPattern;

// old_of_new[new] = old vertex block.
Vector<std::int32_t> amd_ordering(const BlockPattern& pattern);
Vector<std::int32_t> reverse_cuthill_mckee_ordering(const BlockPattern& pattern);

// The pattern of L (block CSC, each column's diagonal first, then rows
// ascending) of the matrix permuted by old_of_new, and its cost: the number of
// 3x3 block updates of a left-looking factorisation, Σ_j c_j (c_j + 1) / 2
// over the columns' off-diagonal counts c_j.
// A candidate is abandoned (complete = false, the pattern partial) as soon as
// it needs more than `max_updates` block updates or `max_blocks` blocks of L,
// so that a poor ordering of a large mesh costs neither time nor memory.
struct SymbolicFactor {
  Vector<std::int32_t> col_start, row;
  double block_updates = 0;
  bool complete = true;
};
SymbolicFactor symbolic_factor(const BlockPattern& pattern, const Vector<std::int32_t>& old_of_new,
                               double max_updates = 1e300, std::size_t max_blocks = SIZE_MAX);

// The better of AMD and reverse Cuthill–McKee for this pattern (fewer block
// updates; ties keep AMD), with its symbolic factor. `name`: "amd" or "rcm".
struct OrderingChoice {
  Vector<std::int32_t> old_of_new;
  SymbolicFactor factor;
  const char* name = "amd";
};
OrderingChoice choose_fill_reducing_order(const BlockPattern& pattern);

}  // namespace shellik::detail

#include "block_ordering.h"

#include <algorithm>
#include <deque>

#include <Eigen/OrderingMethods>
#include <Eigen/SparseCore>

#include "block_cholesky.h"
#include "shellik/allocator.h"

namespace shellik::detail {
namespace {

// Symmetric adjacency of the vertex graph (the pattern stores the upper triangle).
Vector<Vector<std::int32_t>> adjacency(const BlockPattern& pattern) {
  Vector<Vector<std::int32_t>> adj(static_cast<std::size_t>(pattern.block_count));
  for (std::int32_t j = 0; j < pattern.block_count; ++j)
    for (std::int32_t p = pattern.col_start[static_cast<std::size_t>(j)];
         p < pattern.col_start[static_cast<std::size_t>(j) + 1]; ++p) {
      const std::int32_t i = pattern.row[static_cast<std::size_t>(p)];
      if (i == j) continue;
      adj[static_cast<std::size_t>(i)].push_back(j);
      adj[static_cast<std::size_t>(j)].push_back(i);
    }
  return adj;
}

// Breadth-first levels from `root` inside its component; returns the last
// vertex reached with the smallest degree (a far end of the component).
std::int32_t farthest_from(const Vector<Vector<std::int32_t>>& adj, std::int32_t root,
                           Vector<std::int32_t>* level) {
  std::fill(level->begin(), level->end(), -1);
  Deque<std::int32_t> queue{root};
  (*level)[static_cast<std::size_t>(root)] = 0;
  std::int32_t best = root;
  while (!queue.empty()) {
    const std::int32_t v = queue.front();
    queue.pop_front();
    const auto lv = (*level)[static_cast<std::size_t>(v)];
    const auto lb = (*level)[static_cast<std::size_t>(best)];
    if (lv > lb || (lv == lb && adj[static_cast<std::size_t>(v)].size() < adj[static_cast<std::size_t>(best)].size()))
      best = v;
    for (std::int32_t w : adj[static_cast<std::size_t>(v)])
      if ((*level)[static_cast<std::size_t>(w)] < 0) {
        (*level)[static_cast<std::size_t>(w)] = lv + 1;
        queue.push_back(w);
      }
  }
  return best;
}

}  // namespace

Vector<std::int32_t> amd_ordering(const BlockPattern& pattern) {
  const std::int32_t n = pattern.block_count;
  Vector<Eigen::Triplet<double, std::int32_t>> entries;
  entries.reserve(pattern.row.size());
  for (std::int32_t j = 0; j < n; ++j)
    for (std::int32_t p = pattern.col_start[static_cast<std::size_t>(j)];
         p < pattern.col_start[static_cast<std::size_t>(j) + 1]; ++p)
      entries.emplace_back(pattern.row[static_cast<std::size_t>(p)], j, 1.0);
  Eigen::SparseMatrix<double, Eigen::ColMajor, std::int32_t> graph(n, n);
  graph.setFromTriplets(entries.begin(), entries.end());
  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, std::int32_t> perm;
  Eigen::AMDOrdering<std::int32_t> amd;
  amd(graph.selfadjointView<Eigen::Upper>(), perm);
  // Eigen's convention: perm.indices()(new) = old.
  return Vector<std::int32_t>(perm.indices().data(), perm.indices().data() + n);
}

Vector<std::int32_t> reverse_cuthill_mckee_ordering(const BlockPattern& pattern) {
  const auto n = static_cast<std::size_t>(pattern.block_count);
  auto adj = adjacency(pattern);
  for (auto& a : adj) {
    std::sort(a.begin(), a.end());
    a.erase(std::unique(a.begin(), a.end()), a.end());
  }
  // Neighbours by increasing degree (Cuthill–McKee's visiting rule), ties by
  // index, so the order does not depend on the sort's stability.
  Vector<std::size_t> degree(n);
  for (std::size_t v = 0; v < n; ++v) degree[v] = adj[v].size();
  for (auto& a : adj)
    std::sort(a.begin(), a.end(), [&](std::int32_t x, std::int32_t y) {
      const std::size_t dx = degree[static_cast<std::size_t>(x)], dy = degree[static_cast<std::size_t>(y)];
      return dx != dy ? dx < dy : x < y;
    });
  Vector<std::int32_t> order, level(n, -1);
  order.reserve(n);
  Vector<std::uint8_t> placed(n, 0);
  for (std::size_t seed = 0; seed < n; ++seed) {
    if (placed[seed]) continue;
    // A pseudo-peripheral start: two sweeps to a far end of the component.
    std::int32_t root = farthest_from(adj, static_cast<std::int32_t>(seed), &level);
    root = farthest_from(adj, root, &level);
    std::size_t head = order.size();
    order.push_back(root);
    placed[static_cast<std::size_t>(root)] = 1;
    while (head < order.size()) {
      const std::int32_t v = order[head++];
      for (std::int32_t w : adj[static_cast<std::size_t>(v)])
        if (!placed[static_cast<std::size_t>(w)]) {
          placed[static_cast<std::size_t>(w)] = 1;
          order.push_back(w);
        }
    }
  }
  std::reverse(order.begin(), order.end());
  return order;
}

SymbolicFactor symbolic_factor(const BlockPattern& pattern, const Vector<std::int32_t>& old_of_new,
                               double max_updates, std::size_t max_blocks) {
  const std::int32_t n = pattern.block_count;
  const auto un = static_cast<std::size_t>(n);
  Vector<std::int32_t> new_of_old(un, 0);
  for (std::int32_t i = 0; i < n; ++i) new_of_old[static_cast<std::size_t>(old_of_new[static_cast<std::size_t>(i)])] = i;

  // Lower pattern of the permuted matrix, column by column.
  Vector<Vector<std::int32_t>> a_lower(un);
  for (std::int32_t j = 0; j < n; ++j)
    for (std::int32_t p = pattern.col_start[static_cast<std::size_t>(j)];
         p < pattern.col_start[static_cast<std::size_t>(j) + 1]; ++p) {
      const std::int32_t pi = new_of_old[static_cast<std::size_t>(pattern.row[static_cast<std::size_t>(p)])];
      const std::int32_t pj = new_of_old[static_cast<std::size_t>(j)];
      if (pi != pj) a_lower[static_cast<std::size_t>(std::min(pi, pj))].push_back(std::max(pi, pj));
    }

  // struct(L_j) = struct(A_j) ∪ struct(L_c) for the elimination-tree children
  // c of j, minus rows <= j.
  SymbolicFactor out;
  Vector<Vector<std::int32_t>> children(un);
  Vector<std::int32_t> mark(un, -1);
  out.col_start.assign(un + 1, 0);
  Vector<std::int32_t> column;
  for (std::int32_t j = 0; j < n; ++j) {
    column.clear();
    mark[static_cast<std::size_t>(j)] = j;
    for (std::int32_t i : a_lower[static_cast<std::size_t>(j)])
      if (mark[static_cast<std::size_t>(i)] != j) {
        mark[static_cast<std::size_t>(i)] = j;
        column.push_back(i);
      }
    for (std::int32_t c : children[static_cast<std::size_t>(j)])
      for (std::int32_t p = out.col_start[static_cast<std::size_t>(c)] + 1; p < out.col_start[static_cast<std::size_t>(c) + 1]; ++p) {
        const std::int32_t i = out.row[static_cast<std::size_t>(p)];
        if (i > j && mark[static_cast<std::size_t>(i)] != j) {
          mark[static_cast<std::size_t>(i)] = j;
          column.push_back(i);
        }
      }
    std::sort(column.begin(), column.end());
    out.row.push_back(j);  // diagonal first
    out.row.insert(out.row.end(), column.begin(), column.end());
    out.col_start[static_cast<std::size_t>(j) + 1] = static_cast<std::int32_t>(out.row.size());
    const auto c = static_cast<double>(column.size());
    out.block_updates += c * (c + 1) / 2;
    if (out.block_updates > max_updates || out.row.size() > max_blocks) {
      out.complete = false;
      return out;
    }
    if (!column.empty()) children[static_cast<std::size_t>(column.front())].push_back(j);
  }
  return out;
}

OrderingChoice choose_fill_reducing_order(const BlockPattern& pattern) {
  OrderingChoice best;
  best.old_of_new = amd_ordering(pattern);
  best.factor = symbolic_factor(pattern, best.old_of_new);
  Vector<std::int32_t> rcm = reverse_cuthill_mckee_ordering(pattern);
  SymbolicFactor banded = symbolic_factor(pattern, rcm, best.factor.block_updates, best.factor.row.size());
  if (banded.complete && banded.block_updates < best.factor.block_updates) {
    best.factor = std::move(banded);
    best.old_of_new = std::move(rcm);
    best.name = "rcm";
  }
  return best;
}

}  // namespace shellik::detail

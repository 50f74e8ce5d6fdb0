// Disjoint sets over 0..n-1 for the baker's mesh passes (manifold_shell.cpp:
// corners into fans; glue.cpp: vertices into pieces). The smaller index is
// the root, so that the result does not depend on the order of the joins.
#pragma once

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <vector>

namespace shellik::baker::detail {

class UnionFind {
 public:
  explicit UnionFind(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }

  std::int32_t root(std::int32_t i) {
    while (parent_[static_cast<std::size_t>(i)] != i) {  // path halving
      parent_[static_cast<std::size_t>(i)] = parent_[static_cast<std::size_t>(parent_[static_cast<std::size_t>(i)])];
      i = parent_[static_cast<std::size_t>(i)];
    }
    return i;
  }
  void join(std::int32_t a, std::int32_t b) {
    const std::int32_t ra = root(a), rb = root(b);
    if (ra != rb) parent_[static_cast<std::size_t>(std::max(ra, rb))] = std::min(ra, rb);
  }

 private:
  std::vector<std::int32_t> parent_;
};

}  // namespace shellik::baker::detail

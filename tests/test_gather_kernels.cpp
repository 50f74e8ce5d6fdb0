// The gathered assembly's kernels (runtime/src/solve/gather_kernels.h): both
// builds against plain loops — the α border for widths on both sides of every
// register chunk (1 … 27 columns) and vertices with no terms at all, the
// blocks with empty, single and long pair lists, and neither writing outside
// its output.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "solve/block_kernels.h"

namespace shellik {
namespace {

void naive(double* rows, std::int32_t k, const double* h, const double* const* d, std::int32_t count) {
  for (int r = 0; r < 3; ++r)
    for (std::int32_t c = 0; c < k; ++c) {
      double sum = 0.0;
      for (std::int32_t j = 0; j < count; ++j) sum += h[3 * j + r] * d[j][c];
      rows[r * k + c] = sum;
    }
}

TEST(GatherKernels, BorderMatchesThePlainSumAndTouchesNothingElse) {
  std::vector<detail::GatherBorder> kernels = {detail::gather_border_portable};
  if (const detail::BlockKernels* avx2 = detail::find_block_kernels(detail::KernelIsa::kAvx2))
    kernels.push_back(avx2->gather_border);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (std::int32_t k = 1; k <= 27; ++k)
    for (std::int32_t count : {0, 1, 5, 18}) {
      // Each delta row exactly k doubles long, back to back: a read past its
      // end would read the next row (or past the table) and change nothing
      // here, so the guard doubles around the output catch the writes and
      // the table's last row sits at the end of its allocation (ASan).
      std::vector<double> table(static_cast<std::size_t>(k * std::max(count, 1)));
      for (double& v : table) v = u(rng);
      std::vector<const double*> d(static_cast<std::size_t>(count));
      for (std::int32_t j = 0; j < count; ++j) d[static_cast<std::size_t>(j)] = table.data() + static_cast<std::ptrdiff_t>(k) * ((j * 7) % std::max(count, 1));
      std::vector<double> h(static_cast<std::size_t>(3 * count));
      for (double& v : h) v = u(rng);
      std::vector<double> expected(static_cast<std::size_t>(3 * k));
      naive(expected.data(), k, h.data(), d.data(), count);
      for (detail::GatherBorder gather : kernels) {
        std::vector<double> out(static_cast<std::size_t>(3 * k + 8), 99.0);
        gather(out.data() + 4, k, h.data(), d.data(), count);
        for (int g = 0; g < 4; ++g) {
          EXPECT_EQ(out[static_cast<std::size_t>(g)], 99.0);
          EXPECT_EQ(out[out.size() - 1 - static_cast<std::size_t>(g)], 99.0);
        }
        for (std::int32_t i = 0; i < 3 * k; ++i)
          ASSERT_NEAR(out[static_cast<std::size_t>(i + 4)], expected[static_cast<std::size_t>(i)], 1e-13)
              << "k " << k << " count " << count << " entry " << i;
      }
    }
}

TEST(GatherKernels, BlocksMatchThePlainSumAndTouchNothingElse) {
  std::vector<detail::GatherBlocks> kernels = {detail::gather_blocks_portable};
  if (const detail::BlockKernels* avx2 = detail::find_block_kernels(detail::KernelIsa::kAvx2))
    kernels.push_back(avx2->gather_blocks);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const std::int32_t incidences = 40;
  std::vector<double> g(4 * incidences, 0.0);
  for (std::int32_t j = 0; j < incidences; ++j)
    for (int c = 0; c < 3; ++c) g[static_cast<std::size_t>(4 * j + c)] = u(rng);
  // Blocks with 0, 1, 2, 7 and 25 pairs, of random incidences (a block may pair one with itself).
  const std::vector<std::int32_t> sizes = {0, 1, 2, 7, 25, 0, 3};
  std::vector<std::int32_t> start = {0}, pairs;
  std::uniform_int_distribution<std::int32_t> pick(0, incidences - 1);
  for (std::int32_t n : sizes) {
    for (std::int32_t p = 0; p < n; ++p) pairs.insert(pairs.end(), {pick(rng), pick(rng)});
    start.push_back(start.back() + n);
  }
  const auto blocks = static_cast<std::int32_t>(sizes.size());
  for (detail::GatherBlocks gather : kernels) {
    std::vector<double> out(static_cast<std::size_t>(9 * blocks + 8), 99.0);
    gather(out.data() + 4, blocks, start.data(), pairs.data(), g.data());
    for (int guard = 0; guard < 4; ++guard) {
      EXPECT_EQ(out[static_cast<std::size_t>(guard)], 99.0);
      EXPECT_EQ(out[out.size() - 1 - static_cast<std::size_t>(guard)], 99.0);
    }
    for (std::int32_t s = 0; s < blocks; ++s)
      for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) {
          double sum = 0.0;
          for (std::int32_t p = start[static_cast<std::size_t>(s)]; p < start[static_cast<std::size_t>(s) + 1]; ++p)
            sum += g[static_cast<std::size_t>(4 * pairs[static_cast<std::size_t>(2 * p)] + r)] *
                   g[static_cast<std::size_t>(4 * pairs[static_cast<std::size_t>(2 * p + 1)] + c)];
          ASSERT_NEAR(out[static_cast<std::size_t>(4 + 9 * s + 3 * c + r)], sum, 1e-13)
              << "block " << s << " (" << r << ", " << c << ")";
        }
  }
}

}  // namespace
}  // namespace shellik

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

void naive(double* gradient, double* rows, std::int32_t k, const double* g, const double* weight,
           const double* const* d, std::int32_t count) {
  for (int r = 0; r < 3; ++r) {
    for (std::int32_t j = 0; j < count; ++j) gradient[r] += weight[2 * j] * g[4 * j + r];
    for (std::int32_t c = 0; c < k; ++c) {
      double sum = 0.0;
      for (std::int32_t j = 0; j < count; ++j) sum += g[4 * j + r] * weight[2 * j + 1] * d[j][c];
      rows[r * k + c] = sum;
    }
  }
}

TEST(GatherKernels, VertexMatchesThePlainSumAndTouchesNothingElse) {
  std::vector<detail::GatherVertex> kernels = {detail::gather_vertex_portable};
  if (const detail::BlockKernels* avx2 = detail::find_block_kernels(detail::KernelIsa::kAvx2))
    kernels.push_back(avx2->gather_vertex);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (std::int32_t k = 0; k <= 27; ++k)
    for (std::int32_t count : {0, 1, 5, 18}) {
      // Each delta row exactly k doubles long, back to back, the last at the
      // end of its allocation (a read past it: ASan); guard doubles around
      // the outputs catch writes outside them.
      std::vector<double> table(static_cast<std::size_t>(std::max(k, 1) * std::max(count, 1)));
      for (double& v : table) v = u(rng);
      std::vector<const double*> d(static_cast<std::size_t>(count));
      for (std::int32_t j = 0; j < count; ++j)
        d[static_cast<std::size_t>(j)] = table.data() + static_cast<std::ptrdiff_t>(k) * ((j * 7) % std::max(count, 1));
      std::vector<double> g(static_cast<std::size_t>(4 * count), 0.0), weight(static_cast<std::size_t>(2 * count));
      for (std::int32_t j = 0; j < count; ++j)
        for (int c = 0; c < 3; ++c) g[static_cast<std::size_t>(4 * j + c)] = u(rng);
      for (double& v : weight) v = u(rng);
      std::vector<double> expected_rows(static_cast<std::size_t>(3 * k)), expected_gradient = {0.5, -0.25, 2.0};
      naive(expected_gradient.data(), expected_rows.data(), k, g.data(), weight.data(), d.data(), count);
      for (detail::GatherVertex gather : kernels) {
        std::vector<double> rows(static_cast<std::size_t>(3 * k + 8), 99.0), gradient = {99.0, 0.5, -0.25, 2.0, 99.0};
        gather(gradient.data() + 1, rows.data() + 4, k, g.data(), weight.data(), d.data(), count);
        EXPECT_EQ(gradient[0], 99.0);
        EXPECT_EQ(gradient[4], 99.0);
        for (int c = 0; c < 3; ++c)
          EXPECT_NEAR(gradient[static_cast<std::size_t>(c) + 1], expected_gradient[static_cast<std::size_t>(c)], 1e-13);
        for (int guard = 0; guard < 4; ++guard) {
          EXPECT_EQ(rows[static_cast<std::size_t>(guard)], 99.0);
          EXPECT_EQ(rows[rows.size() - 1 - static_cast<std::size_t>(guard)], 99.0);
        }
        for (std::int32_t i = 0; i < 3 * k; ++i)
          ASSERT_NEAR(rows[static_cast<std::size_t>(i + 4)], expected_rows[static_cast<std::size_t>(i)], 1e-13)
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

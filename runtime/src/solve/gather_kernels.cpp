#include "gather_kernels.h"

#include <algorithm>

#if (defined(__x86_64__) || defined(__i386__)) && (defined(__GNUC__) || defined(__clang__))
#define SHELLIK_HAVE_AVX2_GATHER 1
#include <immintrin.h>
#endif

namespace shellik::detail {

void gather_vertex_portable(double* gradient, double* rows, std::int32_t k, const double* g, const double* weight,
                            const double* const* d, std::int32_t count) {
  double grad[3] = {};
  for (std::int32_t j = 0; j < count; ++j)
    for (int r = 0; r < 3; ++r) grad[r] += weight[2 * j] * g[4 * j + r];
  for (int r = 0; r < 3; ++r) gradient[r] += grad[r];
  // The border's columns in chunks of 8, the three rows' sums of a chunk in locals.
  for (std::int32_t c0 = 0; c0 < k; c0 += 8) {
    const std::int32_t w = std::min<std::int32_t>(8, k - c0);
    double acc[3][8] = {};
    for (std::int32_t j = 0; j < count; ++j) {
      const double* dj = d[j] + c0;
      const double* gj = g + 4 * j;
      const double s = weight[2 * j + 1];
      for (std::int32_t c = 0; c < w; ++c) {
        const double sd = s * dj[c];
        for (int r = 0; r < 3; ++r) acc[r][c] += gj[r] * sd;
      }
    }
    for (int r = 0; r < 3; ++r) std::copy(acc[r], acc[r] + w, rows + r * k + c0);
  }
}

void gather_blocks_portable(double* blocks, std::int32_t block_count, const std::int32_t* start,
                            const std::int32_t* pairs, const double* g) {
  for (std::int32_t s = 0; s < block_count; ++s) {
    double acc[9] = {};
    for (std::int32_t p = start[s]; p < start[s + 1]; ++p) {
      const double* a = g + 4 * static_cast<std::ptrdiff_t>(pairs[2 * p]);
      const double* b = g + 4 * static_cast<std::ptrdiff_t>(pairs[2 * p + 1]);
      for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) acc[3 * c + r] += a[r] * b[c];
    }
    std::copy(acc, acc + 9, blocks + 9 * static_cast<std::ptrdiff_t>(s));
  }
}

#if SHELLIK_HAVE_AVX2_GATHER
namespace {
#define SHELLIK_AVX2 __attribute__((target("avx2,fma")))

// Lanes [0, n) of a 4-double register: the mask of a load or store that must
// not touch the doubles past a row's end.
SHELLIK_AVX2 inline __m256i lane_mask(std::int32_t n) {
  return _mm256_cmpgt_epi64(_mm256_set1_epi64x(n), _mm256_setr_epi64x(0, 1, 2, 3));
}

// One chunk of V registers of the border (4 V columns, the last `tail`
// lanes wide): 3 V accumulators; per term V loads of d, V products by s,
// 3 broadcasts of G and 3 V fused multiply-adds.
template <int V>
SHELLIK_AVX2 void gather_chunk(double* rows, std::int32_t k, std::int32_t c0, std::int32_t tail, const double* g,
                               const double* weight, const double* const* d, std::int32_t count) {
  const __m256i last = lane_mask(tail);
  __m256d acc[3][V];
  for (int r = 0; r < 3; ++r)
    for (int v = 0; v < V; ++v) acc[r][v] = _mm256_setzero_pd();
  for (std::int32_t j = 0; j < count; ++j) {
    const double* dj = d[j] + c0;
    const __m256d s = _mm256_broadcast_sd(weight + 2 * j + 1);
    __m256d sd[V];
    for (int v = 0; v + 1 < V; ++v) sd[v] = _mm256_mul_pd(s, _mm256_loadu_pd(dj + 4 * v));
    sd[V - 1] = _mm256_mul_pd(s, _mm256_maskload_pd(dj + 4 * (V - 1), last));
    for (int r = 0; r < 3; ++r) {
      const __m256d gr = _mm256_broadcast_sd(g + 4 * j + r);
      for (int v = 0; v < V; ++v) acc[r][v] = _mm256_fmadd_pd(gr, sd[v], acc[r][v]);
    }
  }
  for (int r = 0; r < 3; ++r) {
    double* out = rows + r * k + c0;
    for (int v = 0; v + 1 < V; ++v) _mm256_storeu_pd(out + 4 * v, acc[r][v]);
    _mm256_maskstore_pd(out + 4 * (V - 1), last, acc[r][V - 1]);
  }
}

}  // namespace

SHELLIK_AVX2 void gather_vertex_avx2(double* gradient, double* rows, std::int32_t k, const double* g,
                                     const double* weight, const double* const* d, std::int32_t count) {
  __m256d grad = _mm256_setzero_pd();
  for (std::int32_t j = 0; j < count; ++j)
    grad = _mm256_fmadd_pd(_mm256_broadcast_sd(weight + 2 * j), _mm256_loadu_pd(g + 4 * j), grad);
  const __m256i three = lane_mask(3);
  _mm256_maskstore_pd(gradient, three, _mm256_add_pd(_mm256_maskload_pd(gradient, three), grad));
  // The border in chunks of up to 12 columns: 9 accumulators, the products
  // s d and the broadcasts in the 16 registers.
  for (std::int32_t c0 = 0; c0 < k; c0 += 12) {
    const std::int32_t w = std::min<std::int32_t>(12, k - c0);
    const std::int32_t tail = w - 4 * ((w - 1) / 4);
    if (w > 8) gather_chunk<3>(rows, k, c0, tail, g, weight, d, count);
    else if (w > 4) gather_chunk<2>(rows, k, c0, tail, g, weight, d, count);
    else gather_chunk<1>(rows, k, c0, tail, g, weight, d, count);
  }
}

SHELLIK_AVX2 void gather_blocks_avx2(double* blocks, std::int32_t block_count, const std::int32_t* start,
                                     const std::int32_t* pairs, const double* g) {
  // Column c of G_a G_bᵀ is G_a × b_c: one load, three broadcasts
  // and three fused multiply-adds per pair, the block's columns in three
  // registers (lane 3 stays 0: G's 4th double is).
  const __m256i three = lane_mask(3);
  for (std::int32_t s = 0; s < block_count; ++s) {
    __m256d c0 = _mm256_setzero_pd(), c1 = _mm256_setzero_pd(), c2 = _mm256_setzero_pd();
    for (std::int32_t p = start[s]; p < start[s + 1]; ++p) {
      const __m256d a = _mm256_loadu_pd(g + 4 * static_cast<std::ptrdiff_t>(pairs[2 * p]));
      const double* b = g + 4 * static_cast<std::ptrdiff_t>(pairs[2 * p + 1]);
      c0 = _mm256_fmadd_pd(a, _mm256_broadcast_sd(b), c0);
      c1 = _mm256_fmadd_pd(a, _mm256_broadcast_sd(b + 1), c1);
      c2 = _mm256_fmadd_pd(a, _mm256_broadcast_sd(b + 2), c2);
    }
    // Columns at 0, 3, 6: each full store's 4th lane lands on the next
    // column's first double, which that column's store then writes.
    double* out = blocks + 9 * static_cast<std::ptrdiff_t>(s);
    _mm256_storeu_pd(out, c0);
    _mm256_storeu_pd(out + 3, c1);
    _mm256_maskstore_pd(out + 6, three, c2);
  }
}
#endif

}  // namespace shellik::detail

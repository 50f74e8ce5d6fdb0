#include "block_kernels.h"

#include <Eigen/Core>


#if (defined(__x86_64__) || defined(__i386__)) && (defined(__GNUC__) || defined(__clang__))
#define SHELLIK_HAVE_AVX2_KERNELS 1
#include <immintrin.h>
#else
#define SHELLIK_HAVE_AVX2_KERNELS 0
#endif

namespace shellik::detail {
namespace {

// ---- portable: Eigen's fixed-size products on the padded blocks ----
// (Eigen emits SSE2 packets for 4-row columns; plain loops over the same
// layout stay scalar under GCC 12, measured.)
using Block4x3 = Eigen::Matrix<double, 4, 3>;
using BlockMap = Eigen::Map<Block4x3, Eigen::Aligned16>;
using ConstBlockMap = Eigen::Map<const Block4x3, Eigen::Aligned16>;

// Bᵀ of a padded block, as a 3x3 (its top three rows, transposed).
Eigen::Matrix3d transposed_top(const PaddedBlock& b) {
  return ConstBlockMap(b.v).topRows<3>().transpose();
}

void subtract_products_t_portable(PaddedBlock* work, const PaddedBlock* a, const std::int32_t* rows,
                                  std::int32_t count, const PaddedBlock& b) {
  const Eigen::Matrix3d bt = transposed_top(b);
  for (std::int32_t p = 0; p < count; ++p)
    BlockMap(work[rows[p]].v).noalias() -= ConstBlockMap(a[p].v) * bt;
}

void products_t_portable(PaddedBlock* out, const PaddedBlock* work, const std::int32_t* rows,
                         std::int32_t count, const PaddedBlock& b) {
  const Eigen::Matrix3d bt = transposed_top(b);
  for (std::int32_t p = 0; p < count; ++p)
    BlockMap(out[p].v).noalias() = ConstBlockMap(work[rows[p]].v) * bt;
}

// Border panels are at most 16 wide (4 x 4 doubles) on the fast path; wider
// ones take the plain loop.
constexpr std::int32_t kMaxLocalPanel = 16;

void subtract_border_products_portable(double* z, std::int32_t kp, const PaddedBlock* a,
                                       const std::int32_t* rows, std::int32_t count, const double* zj) {
  double local[3 * kMaxLocalPanel];
  const bool fits = kp <= kMaxLocalPanel;
  if (fits)
    for (std::int32_t k = 0; k < 3 * kp; ++k) local[k] = zj[k];
  const double* panel = fits ? local : zj;
  for (std::int32_t p = 0; p < count; ++p) {
    double* zr = z + static_cast<std::ptrdiff_t>(3 * kp) * rows[p];
    for (int r = 0; r < 3; ++r) {
      const double a0 = a[p].v[r], a1 = a[p].v[4 + r], a2 = a[p].v[8 + r];
      double* out = zr + r * kp;
      for (std::int32_t k = 0; k < kp; ++k)
        out[k] -= a0 * panel[k] + a1 * panel[kp + k] + a2 * panel[2 * kp + k];
    }
  }
}
void multiply_panel_portable(double* panel, std::int32_t kp, const PaddedBlock& b) {
  for (std::int32_t k = 0; k < kp; ++k) {
    const double x0 = panel[k], x1 = panel[kp + k], x2 = panel[2 * kp + k];
    for (int r = 0; r < 3; ++r) panel[r * kp + k] = b.v[r] * x0 + b.v[4 + r] * x1 + b.v[8 + r] * x2;
  }
}

void scatter_term_portable(const TermScatter& out, const double* g, const std::int32_t* f,
                           const std::int32_t* slots, int count, double r, const double* coeff) {
  using Block3 = Eigen::Matrix3d;
  const std::int32_t k = out.border;
  for (int a = 0; a < count; ++a) {
    if (f[a] < 0) continue;
    const Eigen::Map<const Eigen::Vector3d> ga(g + 3 * a);
    Eigen::Map<Eigen::Vector3d>(out.gradient + 3 * f[a]) += r * ga;
    double* rows = out.border_rows + static_cast<std::ptrdiff_t>(3 * f[a]) * k;
    for (int c = 0; c < 3; ++c) {
      double* row = rows + c * k;
      for (std::int32_t i = 0; i < k; ++i) row[i] += ga[c] * coeff[i];
    }
  }
  int pair = 0;
  for (int a = 0; a < count; ++a)
    for (int b = a; b < count; ++b, ++pair) {
      const std::int32_t slot = slots[pair];
      if (slot < 0) continue;
      Eigen::Map<Block3> block(out.blocks + 9 * static_cast<std::ptrdiff_t>(slot));
      const Eigen::Map<const Eigen::Vector3d> ga(g + 3 * a), gb(g + 3 * b);
      if (f[a] <= f[b]) block.noalias() += ga * gb.transpose();
      else block.noalias() += gb * ga.transpose();
    }
  for (std::int32_t i = 0; i < k; ++i) out.gradient[out.alpha_offset + i] += r * coeff[i];
}

constexpr BlockKernels kPortableKernels{"portable", hinge_angles_x4_portable, scatter_term_portable, subtract_products_t_portable,
                                        products_t_portable,
                                        subtract_border_products_portable, multiply_panel_portable, nullptr, nullptr};
constexpr BlockKernels kPortableGatherKernels{
    "portable-gather", hinge_angles_x4_portable, scatter_term_portable, subtract_products_t_portable,
    products_t_portable, subtract_border_products_portable, multiply_panel_portable, gather_vertex_portable,
    gather_blocks_portable};

#if SHELLIK_HAVE_AVX2_KERNELS
// ---- AVX2 + FMA: one register per block column ----
#define SHELLIK_AVX2 __attribute__((target("avx2,fma")))

// s[c][m] = B(c, m) in every lane, once per column: W.col(c) -= Σ_m A.col(m) B(c, m).
SHELLIK_AVX2 inline void broadcast_transposed(const PaddedBlock& b, __m256d (&s)[3][3]) {
  for (int c = 0; c < 3; ++c)
    for (int m = 0; m < 3; ++m) s[c][m] = _mm256_broadcast_sd(&b.v[4 * m + c]);
}

SHELLIK_AVX2 void subtract_products_t_avx2(PaddedBlock* work, const PaddedBlock* a, const std::int32_t* rows,
                                          std::int32_t count, const PaddedBlock& b) {
  __m256d s[3][3];
  broadcast_transposed(b, s);
  for (std::int32_t p = 0; p < count; ++p) {
    double* w = work[rows[p]].v;
    const __m256d x0 = _mm256_load_pd(a[p].v), x1 = _mm256_load_pd(a[p].v + 4), x2 = _mm256_load_pd(a[p].v + 8);
    for (int c = 0; c < 3; ++c) {
      __m256d acc = _mm256_load_pd(w + 4 * c);
      acc = _mm256_fnmadd_pd(x0, s[c][0], acc);
      acc = _mm256_fnmadd_pd(x1, s[c][1], acc);
      acc = _mm256_fnmadd_pd(x2, s[c][2], acc);
      _mm256_store_pd(w + 4 * c, acc);
    }
  }
}

SHELLIK_AVX2 void products_t_avx2(PaddedBlock* out, const PaddedBlock* work, const std::int32_t* rows,
                                 std::int32_t count, const PaddedBlock& b) {
  __m256d s[3][3];
  broadcast_transposed(b, s);
  for (std::int32_t p = 0; p < count; ++p) {
    const double* x = work[rows[p]].v;
    const __m256d x0 = _mm256_load_pd(x), x1 = _mm256_load_pd(x + 4), x2 = _mm256_load_pd(x + 8);
    for (int c = 0; c < 3; ++c) {
      __m256d acc = _mm256_mul_pd(x0, s[c][0]);
      acc = _mm256_fmadd_pd(x1, s[c][1], acc);
      acc = _mm256_fmadd_pd(x2, s[c][2], acc);
      _mm256_store_pd(out[p].v + 4 * c, acc);
    }
  }
}

SHELLIK_AVX2 void subtract_border_products_avx2(double* z, std::int32_t kp, const PaddedBlock* a,
                                               const std::int32_t* rows, std::int32_t count, const double* zj) {
  for (std::int32_t p = 0; p < count; ++p) {
    double* zr = z + static_cast<std::ptrdiff_t>(3 * kp) * rows[p];
    for (int r = 0; r < 3; ++r) {
      const __m256d a0 = _mm256_broadcast_sd(&a[p].v[r]);
      const __m256d a1 = _mm256_broadcast_sd(&a[p].v[4 + r]);
      const __m256d a2 = _mm256_broadcast_sd(&a[p].v[8 + r]);
      double* out = zr + r * kp;
      for (std::int32_t k = 0; k < kp; k += 4) {
        __m256d acc = _mm256_loadu_pd(out + k);
        acc = _mm256_fnmadd_pd(a0, _mm256_loadu_pd(zj + k), acc);
        acc = _mm256_fnmadd_pd(a1, _mm256_loadu_pd(zj + kp + k), acc);
        acc = _mm256_fnmadd_pd(a2, _mm256_loadu_pd(zj + 2 * kp + k), acc);
        _mm256_storeu_pd(out + k, acc);
      }
    }
  }
}

SHELLIK_AVX2 void multiply_panel_avx2(double* panel, std::int32_t kp, const PaddedBlock& b) {
  for (std::int32_t k = 0; k < kp; k += 4) {
    const __m256d x0 = _mm256_loadu_pd(panel + k), x1 = _mm256_loadu_pd(panel + kp + k),
                  x2 = _mm256_loadu_pd(panel + 2 * kp + k);
    for (int r = 0; r < 3; ++r) {
      __m256d acc = _mm256_mul_pd(_mm256_broadcast_sd(&b.v[r]), x0);
      acc = _mm256_fmadd_pd(_mm256_broadcast_sd(&b.v[4 + r]), x1, acc);
      acc = _mm256_fmadd_pd(_mm256_broadcast_sd(&b.v[8 + r]), x2, acc);
      _mm256_storeu_pd(panel + r * kp + k, acc);
    }
  }
}

// A 3x3 outer product x yᵀ, column-major, is 9 consecutive doubles:
//   [x0y0 x1y0 x2y0 x0y1 | x1y1 x2y1 x0y2 x1y2 | x2y2]
//  = (x0 x1 x2 x0)(y0 y0 y0 y1), (x1 x2 x0 x1)(y1 y1 y2 y2), x2 y2,
// so per vertex the "tiled" and "repeated" forms are built once and each pair
// costs two fused multiply-adds and one scalar one.
SHELLIK_AVX2 void scatter_term_avx2(const TermScatter& out, const double* g, const std::int32_t* f,
                                   const std::int32_t* slots, int count, double r, const double* coeff) {
  const std::int32_t k = out.border;
  __m256d tile1[4], tile2[4], rep1[4], rep2[4];
  for (int a = 0; a < count; ++a) {
    const double* ga = g + 3 * a;
    tile1[a] = _mm256_setr_pd(ga[0], ga[1], ga[2], ga[0]);
    tile2[a] = _mm256_setr_pd(ga[1], ga[2], ga[0], ga[1]);
    rep1[a] = _mm256_setr_pd(ga[0], ga[0], ga[0], ga[1]);
    rep2[a] = _mm256_setr_pd(ga[1], ga[1], ga[2], ga[2]);
    if (f[a] < 0) continue;
    double* grad = out.gradient + 3 * f[a];
    for (int c = 0; c < 3; ++c) grad[c] += r * ga[c];
    double* rows = out.border_rows + static_cast<std::ptrdiff_t>(3 * f[a]) * k;
    for (int c = 0; c < 3; ++c) {
      double* row = rows + c * k;
      const __m256d gc = _mm256_set1_pd(ga[c]);
      std::int32_t i = 0;
      for (; i + 4 <= k; i += 4)
        _mm256_storeu_pd(row + i, _mm256_fmadd_pd(gc, _mm256_loadu_pd(coeff + i), _mm256_loadu_pd(row + i)));
      for (; i < k; ++i) row[i] += ga[c] * coeff[i];
    }
  }
  int pair = 0;
  for (int a = 0; a < count; ++a)
    for (int b = a; b < count; ++b, ++pair) {
      const std::int32_t slot = slots[pair];
      if (slot < 0) continue;
      const int x = f[a] <= f[b] ? a : b, y = x == a ? b : a;
      double* block = out.blocks + 9 * static_cast<std::ptrdiff_t>(slot);
      _mm256_storeu_pd(block, _mm256_fmadd_pd(tile1[x], rep1[y], _mm256_loadu_pd(block)));
      _mm256_storeu_pd(block + 4, _mm256_fmadd_pd(tile2[x], rep2[y], _mm256_loadu_pd(block + 4)));
      block[8] += g[3 * x + 2] * g[3 * y + 2];
    }
  double* alpha_grad = out.gradient + out.alpha_offset;
  const __m256d rv = _mm256_set1_pd(r);
  std::int32_t i = 0;
  for (; i + 4 <= k; i += 4)
    _mm256_storeu_pd(alpha_grad + i, _mm256_fmadd_pd(rv, _mm256_loadu_pd(coeff + i), _mm256_loadu_pd(alpha_grad + i)));
  for (; i < k; ++i) alpha_grad[i] += r * coeff[i];
}

constexpr BlockKernels kAvx2Kernels{"avx2", hinge_angles_x4_avx2, scatter_term_avx2, subtract_products_t_avx2, products_t_avx2,
                                    subtract_border_products_avx2, multiply_panel_avx2, gather_vertex_avx2,
                                    gather_blocks_avx2};

bool cpu_runs_avx2() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
}
#endif

const BlockKernels* best_kernels() {
#if SHELLIK_HAVE_AVX2_KERNELS
  static const bool avx2 = cpu_runs_avx2();
  if (avx2) return &kAvx2Kernels;
#endif
  return &kPortableGatherKernels;
}

}  // namespace

bool avx2_kernels_available() {
#if SHELLIK_HAVE_AVX2_KERNELS
  return best_kernels() == &kAvx2Kernels;
#else
  return false;
#endif
}

const BlockKernels* find_block_kernels(KernelIsa isa) {
  switch (isa) {
    case KernelIsa::kBest:
      return best_kernels();
    case KernelIsa::kPortable:
      return &kPortableKernels;
    case KernelIsa::kPortableGather:
      return &kPortableGatherKernels;
    case KernelIsa::kAvx2:
#if SHELLIK_HAVE_AVX2_KERNELS
      return avx2_kernels_available() ? &kAvx2Kernels : nullptr;
#else
      return nullptr;
#endif
  }
  return nullptr;
}

}  // namespace shellik::detail

#include "upsample_kernels.h"

#include <cmath>

#if (defined(__x86_64__) || defined(__i386__)) && (defined(__GNUC__) || defined(__clang__))
#define SHELLIK_HAVE_AVX2_UPSAMPLE 1
#include <immintrin.h>
#else
#define SHELLIK_HAVE_AVX2_UPSAMPLE 0
#endif

namespace shellik::detail {
namespace {

// ---- portable: plain loops over the 8 lanes (the compiler packs them into SSE2) ----

// Rows 0-11: the blended matrix, rows 12-15: the blended quaternion.
struct BlendedRows {
  alignas(32) float row[16][kBlock];
};

void blend_portable(const BlockInputs& in, std::uint32_t block, BlendedRows* b) {
  for (std::uint32_t l = 0; l < kBlock; ++l) {
    const std::size_t v = static_cast<std::size_t>(block) * kBlock + l;
    const std::uint32_t* idx = in.index + kBlock * v;
    const float* w = in.weight + kBlock * v;
    float signed_weight[kBlock];
    const float* qw = w;
    if (!in.signs_aligned) {
      reference_signed_weights(idx, w, in.transforms, signed_weight);
      qw = signed_weight;
    }
    float acc[16] = {};
    for (std::uint32_t k = 0; k < kBlock; ++k) {
      const float* t = in.transforms[idx[k]].v;
      for (int c = 0; c < 12; ++c) acc[c] += w[k] * t[c];
      for (int c = 12; c < 16; ++c) acc[c] += qw[k] * t[c];
    }
    for (int c = 0; c < 16; ++c) b->row[c][l] = acc[c];
  }
}

unsigned block_portable(const BlockInputs& in, std::uint32_t block, BlockOutputs* out) {
  BlendedRows b;
  blend_portable(in, block, &b);
  const std::uint32_t e = in.example_count;
  const float* rec = in.blocks + static_cast<std::size_t>(block) * block_rows(e) * kBlock;
  const auto row = [&](std::uint32_t r) { return rec + static_cast<std::size_t>(r) * kBlock; };
  float d[3][kBlock] = {};
  if (in.coarse_alpha == nullptr) {
    for (std::uint32_t i = 0; i < e; ++i) {
      const float a = in.alpha[i];
      for (std::uint32_t c = 0; c < 3; ++c) {
        const float* dr = row(3 + 3 * i + c);
        for (std::uint32_t l = 0; l < kBlock; ++l) d[c][l] += a * dr[l];
      }
    }
  } else {
    for (std::uint32_t i = 0; i < e; ++i) {
      float a[kBlock];
      for (std::uint32_t l = 0; l < kBlock; ++l) a[l] = blended_alpha(in, std::size_t{block} * kBlock + l, i);
      for (std::uint32_t c = 0; c < 3; ++c) {
        const float* dr = row(3 + 3 * i + c);
        for (std::uint32_t l = 0; l < kBlock; ++l) d[c][l] += a[l] * dr[l];
      }
    }
  }
  unsigned finite = 0;
  for (std::uint32_t l = 0; l < kBlock; ++l) {
    const auto r = [&](int c) { return b.row[c][l]; };
    const float px = row(0)[l], py = row(1)[l], pz = row(2)[l];
    float x = r(12), y = r(13), z = r(14), w = r(15);
    const float qq = x * x + y * y + z * z + w * w;
    float inv = 1.0f;
    if (qq > 0.0f) {
      inv = 1.0f / qq;
    } else {
      x = y = z = 0.0f;
      w = 1.0f;
    }
    // H(q) = |q|² R(q/|q|): the rotation without a square root.
    const float xx = x * x, yy = y * y, zz = z * z, ww = w * w;
    const float xy = x * y, xz = x * z, yz = y * z, wx = w * x, wy = w * y, wz = w * z;
    const float h[9] = {ww + xx - yy - zz, 2 * (xy - wz),     2 * (xz + wy),
                        2 * (xy + wz),     ww - xx + yy - zz, 2 * (yz - wx),
                        2 * (xz - wy),     2 * (yz + wx),     ww - xx - yy + zz};
    const float dx = d[0][l], dy = d[1][l], dz = d[2][l];
    bool ok = true;
    for (int c = 0; c < 3; ++c) {
      const float p = r(4 * c) * px + r(4 * c + 1) * py + r(4 * c + 2) * pz + r(4 * c + 3) +
                      inv * (h[3 * c] * dx + h[3 * c + 1] * dy + h[3 * c + 2] * dz);
      out->row[c][l] = p;
      ok = ok && std::isfinite(p);
    }
    if (ok) finite |= 1u << l;
  }
  return finite;
}

#if SHELLIK_HAVE_AVX2_UPSAMPLE
#define SHELLIK_AVX2 __attribute__((target("avx2,fma")))

// r[c] holds 8 floats of vertex c; afterwards r[c] holds component c of the 8 vertices.
SHELLIK_AVX2 inline void transpose8(__m256 r[8]) {
  const __m256 t0 = _mm256_unpacklo_ps(r[0], r[1]), t1 = _mm256_unpackhi_ps(r[0], r[1]);
  const __m256 t2 = _mm256_unpacklo_ps(r[2], r[3]), t3 = _mm256_unpackhi_ps(r[2], r[3]);
  const __m256 t4 = _mm256_unpacklo_ps(r[4], r[5]), t5 = _mm256_unpackhi_ps(r[4], r[5]);
  const __m256 t6 = _mm256_unpacklo_ps(r[6], r[7]), t7 = _mm256_unpackhi_ps(r[6], r[7]);
  const __m256 s0 = _mm256_shuffle_ps(t0, t2, _MM_SHUFFLE(1, 0, 1, 0));
  const __m256 s1 = _mm256_shuffle_ps(t0, t2, _MM_SHUFFLE(3, 2, 3, 2));
  const __m256 s2 = _mm256_shuffle_ps(t1, t3, _MM_SHUFFLE(1, 0, 1, 0));
  const __m256 s3 = _mm256_shuffle_ps(t1, t3, _MM_SHUFFLE(3, 2, 3, 2));
  const __m256 s4 = _mm256_shuffle_ps(t4, t6, _MM_SHUFFLE(1, 0, 1, 0));
  const __m256 s5 = _mm256_shuffle_ps(t4, t6, _MM_SHUFFLE(3, 2, 3, 2));
  const __m256 s6 = _mm256_shuffle_ps(t5, t7, _MM_SHUFFLE(1, 0, 1, 0));
  const __m256 s7 = _mm256_shuffle_ps(t5, t7, _MM_SHUFFLE(3, 2, 3, 2));
  r[0] = _mm256_permute2f128_ps(s0, s4, 0x20);
  r[1] = _mm256_permute2f128_ps(s1, s5, 0x20);
  r[2] = _mm256_permute2f128_ps(s2, s6, 0x20);
  r[3] = _mm256_permute2f128_ps(s3, s7, 0x20);
  r[4] = _mm256_permute2f128_ps(s0, s4, 0x31);
  r[5] = _mm256_permute2f128_ps(s1, s5, 0x31);
  r[6] = _mm256_permute2f128_ps(s2, s6, 0x31);
  r[7] = _mm256_permute2f128_ps(s3, s7, 0x31);
}

// The blend, per vertex, SIMD over a coarse transform's 16 floats (two
// aligned loads and two fused multiply-adds per influence); then transposed
// so that the rest of the block is SIMD over its 8 vertices.
SHELLIK_AVX2 void blend_avx2(const BlockInputs& in, std::uint32_t block, __m256 lo[8], __m256 hi[8]) {
  for (std::uint32_t l = 0; l < kBlock; ++l) {
    const std::size_t v = static_cast<std::size_t>(block) * kBlock + l;
    const std::uint32_t* idx = in.index + kBlock * v;
    const float* w = in.weight + kBlock * v;
    __m256 a = _mm256_setzero_ps(), b = _mm256_setzero_ps();
    if (in.signs_aligned) {
      for (std::uint32_t k = 0; k < kBlock; ++k) {
        const float* t = in.transforms[idx[k]].v;
        const __m256 wk = _mm256_broadcast_ss(w + k);
        a = _mm256_fmadd_ps(wk, _mm256_load_ps(t), a);
        b = _mm256_fmadd_ps(wk, _mm256_load_ps(t + 8), b);
      }
    } else {
      float signed_weight[kBlock];
      reference_signed_weights(idx, w, in.transforms, signed_weight);
      for (std::uint32_t k = 0; k < kBlock; ++k) {
        const float* t = in.transforms[idx[k]].v;
        const __m256 wk = _mm256_broadcast_ss(w + k);
        const __m256 wq = _mm256_blend_ps(wk, _mm256_broadcast_ss(signed_weight + k), 0xf0);
        a = _mm256_fmadd_ps(wk, _mm256_load_ps(t), a);
        b = _mm256_fmadd_ps(wq, _mm256_load_ps(t + 8), b);
      }
    }
    lo[l] = a;
    hi[l] = b;
  }
  transpose8(lo);
  transpose8(hi);
}

// The block's influences a register per slot k, a lane per vertex: weight
// w_k and the offset index_k · example_count of the coarse vertex's row in
// coarse_alpha (fewer than 2^31 entries, so it fits a gather's int32).
SHELLIK_AVX2 void influence_lanes(const BlockInputs& in, std::uint32_t block, __m256 weight[kBlock],
                                  __m256i offset[kBlock]) {
  __m256 index[kBlock];
  for (std::uint32_t l = 0; l < kBlock; ++l) {
    const std::size_t v = static_cast<std::size_t>(block) * kBlock + l;
    weight[l] = _mm256_load_ps(in.weight + kBlock * v);
    index[l] = _mm256_castsi256_ps(_mm256_load_si256(reinterpret_cast<const __m256i*>(in.index + kBlock * v)));
  }
  transpose8(weight);
  transpose8(index);
  const __m256i stride = _mm256_set1_epi32(static_cast<int>(in.example_count));
  for (std::uint32_t k = 0; k < kBlock; ++k) offset[k] = _mm256_mullo_epi32(_mm256_castps_si256(index[k]), stride);
}

SHELLIK_AVX2 unsigned block_avx2(const BlockInputs& in, std::uint32_t block, BlockOutputs* out) {
  __m256 m[8], h8[8];
  blend_avx2(in, block, m, h8);
  const std::uint32_t e = in.example_count;
  const float* rec = in.blocks + static_cast<std::size_t>(block) * block_rows(e) * kBlock;
  const auto row_ptr = [&](std::uint32_t r) { return rec + static_cast<std::size_t>(r) * kBlock; };
  __m256 dx = _mm256_setzero_ps(), dy = dx, dz = dx;
  if (in.coarse_alpha == nullptr) {
    for (std::uint32_t i = 0; i < e; ++i) {
      const __m256 a = _mm256_broadcast_ss(in.alpha + i);
      dx = _mm256_fmadd_ps(a, _mm256_load_ps(row_ptr(3 + 3 * i)), dx);
      dy = _mm256_fmadd_ps(a, _mm256_load_ps(row_ptr(4 + 3 * i)), dy);
      dz = _mm256_fmadd_ps(a, _mm256_load_ps(row_ptr(5 + 3 * i)), dz);
    }
  } else {
    __m256 weight[kBlock];
    __m256i offset[kBlock];
    influence_lanes(in, block, weight, offset);
    for (std::uint32_t i = 0; i < e; ++i) {
      const float* column = in.coarse_alpha + i;
      __m256 a = _mm256_setzero_ps();
      for (std::uint32_t k = 0; k < kBlock; ++k)
        a = _mm256_fmadd_ps(weight[k], _mm256_i32gather_ps(column, offset[k], 4), a);
      dx = _mm256_fmadd_ps(a, _mm256_load_ps(row_ptr(3 + 3 * i)), dx);
      dy = _mm256_fmadd_ps(a, _mm256_load_ps(row_ptr(4 + 3 * i)), dy);
      dz = _mm256_fmadd_ps(a, _mm256_load_ps(row_ptr(5 + 3 * i)), dz);
    }
  }
  const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.0f), two = _mm256_set1_ps(2.0f);
  __m256 x = h8[4], y = h8[5], z = h8[6], w = h8[7];
  const __m256 qq = _mm256_fmadd_ps(x, x, _mm256_fmadd_ps(y, y, _mm256_fmadd_ps(z, z, _mm256_mul_ps(w, w))));
  // A zero blend (weights that cancel) is the identity, as in the reference.
  const __m256 valid = _mm256_cmp_ps(qq, zero, _CMP_GT_OQ);
  x = _mm256_and_ps(valid, x);
  y = _mm256_and_ps(valid, y);
  z = _mm256_and_ps(valid, z);
  w = _mm256_blendv_ps(one, w, valid);
  const __m256 inv = _mm256_blendv_ps(one, _mm256_div_ps(one, qq), valid);
  const __m256 xx = _mm256_mul_ps(x, x), yy = _mm256_mul_ps(y, y), zz = _mm256_mul_ps(z, z), ww = _mm256_mul_ps(w, w);
  const __m256 xy = _mm256_mul_ps(x, y), xz = _mm256_mul_ps(x, z), yz = _mm256_mul_ps(y, z);
  const __m256 wx = _mm256_mul_ps(w, x), wy = _mm256_mul_ps(w, y), wz = _mm256_mul_ps(w, z);
  const __m256 h[9] = {_mm256_sub_ps(_mm256_add_ps(ww, xx), _mm256_add_ps(yy, zz)),
                       _mm256_mul_ps(two, _mm256_sub_ps(xy, wz)),
                       _mm256_mul_ps(two, _mm256_add_ps(xz, wy)),
                       _mm256_mul_ps(two, _mm256_add_ps(xy, wz)),
                       _mm256_sub_ps(_mm256_add_ps(ww, yy), _mm256_add_ps(xx, zz)),
                       _mm256_mul_ps(two, _mm256_sub_ps(yz, wx)),
                       _mm256_mul_ps(two, _mm256_sub_ps(xz, wy)),
                       _mm256_mul_ps(two, _mm256_add_ps(yz, wx)),
                       _mm256_sub_ps(_mm256_add_ps(ww, zz), _mm256_add_ps(xx, yy))};
  const __m256 px = _mm256_load_ps(row_ptr(0)), py = _mm256_load_ps(row_ptr(1)), pz = _mm256_load_ps(row_ptr(2));
  const __m256 mr[12] = {m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], h8[0], h8[1], h8[2], h8[3]};
  __m256 finite = _mm256_castsi256_ps(_mm256_set1_epi32(-1));
  for (int c = 0; c < 3; ++c) {
    const __m256 rd = _mm256_fmadd_ps(h[3 * c], dx, _mm256_fmadd_ps(h[3 * c + 1], dy, _mm256_mul_ps(h[3 * c + 2], dz)));
    __m256 p = _mm256_fmadd_ps(mr[4 * c], px,
                               _mm256_fmadd_ps(mr[4 * c + 1], py, _mm256_fmadd_ps(mr[4 * c + 2], pz, mr[4 * c + 3])));
    p = _mm256_fmadd_ps(inv, rd, p);
    _mm256_store_ps(out->row[c], p);
    // x − x is 0 exactly when x is finite.
    finite = _mm256_and_ps(finite, _mm256_cmp_ps(_mm256_sub_ps(p, p), zero, _CMP_EQ_OQ));
  }
  return static_cast<unsigned>(_mm256_movemask_ps(finite));
}

bool cpu_runs_avx2() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
}
#endif

BlockKernel best_kernel() {
#if SHELLIK_HAVE_AVX2_UPSAMPLE
  static const bool avx2 = cpu_runs_avx2();
  if (avx2) return block_avx2;
#endif
  return block_portable;
}

}  // namespace

BlockKernel find_upsample_kernel(UpsampleKernel kernel) {
  switch (kernel) {
    case UpsampleKernel::kBest:
      return best_kernel();
    case UpsampleKernel::kPortable:
      return block_portable;
    case UpsampleKernel::kAvx2:
#if SHELLIK_HAVE_AVX2_UPSAMPLE
      return best_kernel() == block_avx2 ? best_kernel() : nullptr;
#else
      return nullptr;
#endif
  }
  return nullptr;
}

const char* upsample_kernel_name(BlockKernel kernel) { return kernel == block_portable ? "portable" : "avx2"; }

}  // namespace shellik::detail

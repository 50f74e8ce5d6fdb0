#include "hinge_kernels.h"

#include "shellik/features.h"

#if (defined(__x86_64__) || defined(__i386__)) && (defined(__GNUC__) || defined(__clang__))
#define SHELLIK_HAVE_AVX2_HINGES 1
#include <immintrin.h>

#include <numbers>

#include "fast_atan2.h"
#endif

namespace shellik::detail {
namespace {

Vec3 point(const double* p) { return Vec3(p[0], p[1], p[2]); }

// The scalar definition for hinge h (features.cpp).
void scalar_hinge(const double* const* points, int h, double* theta, double* gradient) {
  const Vec3 p0 = point(points[4 * h]), p1 = point(points[4 * h + 1]), p2 = point(points[4 * h + 2]),
             p3 = point(points[4 * h + 3]);
  if (gradient == nullptr) {
    theta[h] = dihedral_angle(p0, p1, p2, p3);
    return;
  }
  Vec3 g[4];
  dihedral_angle_gradient(p0, p1, p2, p3, &theta[h], g);
  for (int v = 0; v < 4; ++v)
    for (int c = 0; c < 3; ++c) gradient[12 * h + 3 * v + c] = g[v][c];
}

}  // namespace

void hinge_angles_x4_portable(const double* const* points, double* theta, double* gradient) {
  for (int h = 0; h < 4; ++h) scalar_hinge(points, h, theta, gradient);
}

#if SHELLIK_HAVE_AVX2_HINGES
namespace {

#define SHELLIK_AVX2 __attribute__((target("avx2,fma")))

// Four 3-vectors, one per lane. Plain multiplies and adds (no fused ones), in
// the scalar code's order, so that a lane rounds like the scalar code.
struct V3 {
  __m256d x, y, z;
};

SHELLIK_AVX2 inline V3 sub(const V3& a, const V3& b) {
  return {_mm256_sub_pd(a.x, b.x), _mm256_sub_pd(a.y, b.y), _mm256_sub_pd(a.z, b.z)};
}
SHELLIK_AVX2 inline V3 scale(const V3& a, __m256d s) {
  return {_mm256_mul_pd(a.x, s), _mm256_mul_pd(a.y, s), _mm256_mul_pd(a.z, s)};
}
SHELLIK_AVX2 inline V3 add(const V3& a, const V3& b) {
  return {_mm256_add_pd(a.x, b.x), _mm256_add_pd(a.y, b.y), _mm256_add_pd(a.z, b.z)};
}
SHELLIK_AVX2 inline V3 cross(const V3& a, const V3& b) {
  return {_mm256_sub_pd(_mm256_mul_pd(a.y, b.z), _mm256_mul_pd(a.z, b.y)),
          _mm256_sub_pd(_mm256_mul_pd(a.z, b.x), _mm256_mul_pd(a.x, b.z)),
          _mm256_sub_pd(_mm256_mul_pd(a.x, b.y), _mm256_mul_pd(a.y, b.x))};
}
SHELLIK_AVX2 inline __m256d dot(const V3& a, const V3& b) {
  return _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(a.x, b.x), _mm256_mul_pd(a.y, b.y)), _mm256_mul_pd(a.z, b.z));
}

// fast_atan2 lane by lane; `special` gets the lanes it leaves to std::atan2
// (zeros, huge values, NaN), whose results here are garbage.
SHELLIK_AVX2 inline __m256d atan2_x4(__m256d y, __m256d x, __m256d* special) {
  const __m256d sign_bit = _mm256_set1_pd(-0.0);
  const __m256d ax = _mm256_andnot_pd(sign_bit, x), ay = _mm256_andnot_pd(sign_bit, y);
  const __m256d steep = _mm256_cmp_pd(ay, ax, _CMP_GT_OQ);
  const __m256d num = _mm256_blendv_pd(ay, ax, steep), den = _mm256_blendv_pd(ax, ay, steep);
  const __m256d ok = _mm256_and_pd(_mm256_cmp_pd(den, _mm256_setzero_pd(), _CMP_GT_OQ),
                                   _mm256_cmp_pd(den, _mm256_set1_pd(1e300), _CMP_LE_OQ));
  *special = _mm256_xor_pd(ok, _mm256_castsi256_pd(_mm256_set1_epi64x(-1)));
  const __m256d num16 = _mm256_mul_pd(_mm256_set1_pd(16.0), num);
  __m256d k = _mm256_setzero_pd();
  for (int j = 0; j < 8; ++j) {
    const __m256d above = _mm256_cmp_pd(num16, _mm256_mul_pd(_mm256_set1_pd(2 * j + 1), den), _CMP_GT_OQ);
    k = _mm256_add_pd(k, _mm256_and_pd(above, _mm256_set1_pd(1.0)));
  }
  const __m256d c = _mm256_mul_pd(_mm256_set1_pd(0.125), k);
  const __m256d v = _mm256_div_pd(_mm256_sub_pd(num, _mm256_mul_pd(c, den)), _mm256_add_pd(den, _mm256_mul_pd(c, num)));
  const __m256d v2 = _mm256_mul_pd(v, v);
  __m256d series = _mm256_set1_pd(-1.0 / 13.0);
  series = _mm256_add_pd(_mm256_mul_pd(series, v2), _mm256_set1_pd(1.0 / 11.0));
  series = _mm256_sub_pd(_mm256_mul_pd(series, v2), _mm256_set1_pd(1.0 / 9.0));
  series = _mm256_add_pd(_mm256_mul_pd(series, v2), _mm256_set1_pd(1.0 / 7.0));
  series = _mm256_sub_pd(_mm256_mul_pd(series, v2), _mm256_set1_pd(1.0 / 5.0));
  series = _mm256_add_pd(_mm256_mul_pd(series, v2), _mm256_set1_pd(1.0 / 3.0));
  // Garbage lanes may hold NaN in k; clamp the index so the gather stays in the table.
  const __m256d k_safe = _mm256_min_pd(_mm256_max_pd(_mm256_and_pd(ok, k), _mm256_setzero_pd()), _mm256_set1_pd(8.0));
  // The masked form: the plain one reads an undefined register GCC 12 warns about.
  const __m256d anchor = _mm256_mask_i32gather_pd(_mm256_setzero_pd(), kAtanEighths, _mm256_cvttpd_epi32(k_safe),
                                                  _mm256_castsi256_pd(_mm256_set1_epi64x(-1)), 8);
  __m256d r = _mm256_add_pd(anchor, _mm256_sub_pd(v, _mm256_mul_pd(_mm256_mul_pd(v, v2), series)));
  r = _mm256_blendv_pd(r, _mm256_sub_pd(_mm256_set1_pd(std::numbers::pi / 2.0), r), steep);
  r = _mm256_blendv_pd(r, _mm256_sub_pd(_mm256_set1_pd(std::numbers::pi), r), x);  // sign bit of x
  return _mm256_or_pd(_mm256_andnot_pd(sign_bit, r), _mm256_and_pd(sign_bit, y));
}

SHELLIK_AVX2 inline V3 load_vertex(const double* const* points, int v) {
  V3 p;
  p.x = _mm256_setr_pd(points[v][0], points[4 + v][0], points[8 + v][0], points[12 + v][0]);
  p.y = _mm256_setr_pd(points[v][1], points[4 + v][1], points[8 + v][1], points[12 + v][1]);
  p.z = _mm256_setr_pd(points[v][2], points[4 + v][2], points[8 + v][2], points[12 + v][2]);
  return p;
}

}  // namespace

SHELLIK_AVX2 void hinge_angles_x4_avx2(const double* const* points, double* theta, double* gradient) {
  const V3 p0 = load_vertex(points, 0), p1 = load_vertex(points, 1), p2 = load_vertex(points, 2),
           p3 = load_vertex(points, 3);
  const V3 n1 = cross(sub(p1, p0), sub(p2, p0));
  const V3 n2 = cross(sub(p2, p3), sub(p1, p3));
  const V3 e = sub(p2, p1);
  const __m256d e_len = _mm256_sqrt_pd(dot(e, e));
  const __m256d sine = dot(cross(n1, n2), e);
  const __m256d cosine = _mm256_mul_pd(dot(n1, n2), e_len);
  __m256d special;
  _mm256_storeu_pd(theta, atan2_x4(sine, cosine, &special));
  int scalar_lanes = _mm256_movemask_pd(special);

  if (gradient != nullptr) {
    const __m256d tiny = _mm256_set1_pd(1e-300);
    const __m256d n1_sq = dot(n1, n1), n2_sq = dot(n2, n2);
    const __m256d degenerate = _mm256_or_pd(_mm256_cmp_pd(e_len, tiny, _CMP_LE_OQ),
                                            _mm256_or_pd(_mm256_cmp_pd(n1_sq, tiny, _CMP_LE_OQ),
                                                         _mm256_cmp_pd(n2_sq, tiny, _CMP_LE_OQ)));
    scalar_lanes |= _mm256_movemask_pd(degenerate);
    const __m256d one = _mm256_set1_pd(1.0), minus_one = _mm256_set1_pd(-1.0);
    const V3 e_hat = scale(e, _mm256_div_pd(one, e_len));
    const V3 t1 = scale(n1, _mm256_div_pd(minus_one, n1_sq));
    const V3 t2 = scale(n2, _mm256_div_pd(minus_one, n2_sq));
    V3 g[4];
    g[0] = scale(t1, e_len);
    g[3] = scale(t2, e_len);
    g[1] = add(scale(t1, dot(sub(p0, p2), e_hat)), scale(t2, dot(sub(p3, p2), e_hat)));
    g[2] = add(scale(t1, dot(sub(p1, p0), e_hat)), scale(t2, dot(sub(p1, p3), e_hat)));
    alignas(32) double lanes[4];
    for (int v = 0; v < 4; ++v) {
      const __m256d* comps[3] = {&g[v].x, &g[v].y, &g[v].z};
      for (int c = 0; c < 3; ++c) {
        _mm256_store_pd(lanes, *comps[c]);
        for (int h = 0; h < 4; ++h) gradient[12 * h + 3 * v + c] = lanes[h];
      }
    }
  }
  for (int h = 0; h < 4; ++h)
    if (scalar_lanes & (1 << h)) scalar_hinge(points, h, theta, gradient);
}
#endif

}  // namespace shellik::detail

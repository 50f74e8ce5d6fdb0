/* Every refused C call leaves the next frame bit-identical to a twin that
 * never saw it (issue 22): example weights above float range, settings out
 * of range, bad soft weights. The asset: a bar with a soft "top" and a hard
 * "middle" handle (test_c_api.cpp bakes it). Returns 0, or the number of the
 * first check that failed. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "shellik/shellik_c.h"

/* One accepted frame on both, then the same bits in α and on the render mesh. */
static int same_next_frame(shk_instance* a, shk_instance* b, const double* alpha, size_t k, size_t n) {
  shk_error error;
  if (shk_instance_solve(a, 1, alpha, k, NULL, &error) != SHK_OK) return 0;
  if (shk_instance_solve(b, 1, alpha, k, NULL, &error) != SHK_OK) return 0;
  float* pa = (float*)malloc(sizeof(float) * 3 * n);
  float* pb = (float*)malloc(sizeof(float) * 3 * n);
  int same = pa != NULL && pb != NULL && shk_instance_upsample(a, pa, NULL, n, &error) == SHK_OK &&
             shk_instance_upsample(b, pb, NULL, n, &error) == SHK_OK && memcmp(pa, pb, sizeof(float) * 3 * n) == 0 &&
             memcmp(shk_instance_alpha(a), shk_instance_alpha(b), sizeof(double) * k) == 0;
  free(pa);
  free(pb);
  return same;
}

int shk_test_c_api_refusals(const void* bytes, size_t size) {
  shk_error error;
  shk_asset* asset = NULL;
  if (shk_asset_open(bytes, size, &asset, &error) != SHK_OK) return 1;
  const size_t n = shk_asset_render_vertex_count(asset);
  const size_t k = shk_asset_example_count(asset);
  const int32_t top = shk_asset_find_handle(asset, "top"), middle = shk_asset_find_handle(asset, "middle");
  if (top < 0 || middle < 0 || k == 0 || k > 16) return 2;
  int failed = 0;

  /* Fixed α: weights above float range and beyond the reach are refused. */
  shk_instance *fa = NULL, *fb = NULL;
  if (shk_instance_create(asset, 0, 0, &fa, &error) != SHK_OK || shk_instance_create(asset, 0, 0, &fb, &error) != SHK_OK)
    failed = 3;
  double alpha[16] = {0}, bad[16] = {0};
  alpha[0] = 0.5;
  if (!failed && !same_next_frame(fa, fb, alpha, k, n)) failed = 4;
  const double too_big[] = {1e39, 1e300, -1e300, 1001.0};
  for (int i = 0; i < 4 && !failed; ++i) {
    memcpy(bad, alpha, sizeof bad);
    bad[0] = too_big[i];
    shk_frame_result r;
    if (shk_instance_solve_frame(fa, 1, bad, k, &r, &error) != SHK_ERROR_OUT_OF_REACH) failed = 10 + i;
    else if (!same_next_frame(fa, fb, alpha, k, n)) failed = 20 + i;
  }
  bad[0] = NAN;
  if (!failed && shk_instance_solve(fa, 1, bad, k, NULL, &error) != SHK_ERROR_NON_FINITE_INPUT) failed = 30;
  if (!failed && shk_instance_solve(fa, 10001, alpha, k, NULL, &error) != SHK_ERROR_INVALID_ARGUMENT)
    failed = 31;
  if (!failed && shk_instance_solve(fa, -1, alpha, k, NULL, &error) != SHK_ERROR_INVALID_ARGUMENT) failed = 32;
  if (!failed && !same_next_frame(fa, fb, alpha, k, n)) failed = 33;
  shk_instance_destroy(fa);
  shk_instance_destroy(fb);

  /* Example-driven with a soft "top": bad weights are refused, good ones work. */
  const int32_t soft[] = {top};
  const shk_instance_config config = {0, 1, SHK_UPSAMPLER_FAST, soft, 1};
  shk_instance *sa = NULL, *sb = NULL;
  if (!failed && (shk_instance_create_with_config(asset, &config, &sa, &error) != SHK_OK ||
                  shk_instance_create_with_config(asset, &config, &sb, &error) != SHK_OK))
    failed = 40;
  double c[3];
  if (!failed && shk_asset_handle_rest_centroid(asset, top, c, &error) != SHK_OK) failed = 41;
  c[0] += 0.1 * shk_asset_bbox_diagonal(asset);
  if (!failed && (shk_instance_set_soft_point_target(sa, top, c, 100.0, &error) != SHK_OK ||
                  shk_instance_set_soft_point_target(sb, top, c, 100.0, &error) != SHK_OK))
    failed = 42;
  if (!failed && !same_next_frame(sa, sb, NULL, 0, n)) failed = 43;
  const double weights[] = {NAN, -1.0, INFINITY, 1e13};
  const uint32_t codes[] = {SHK_ERROR_NON_FINITE_INPUT, SHK_ERROR_INVALID_ARGUMENT, SHK_ERROR_INVALID_ARGUMENT,
                            SHK_ERROR_OUT_OF_REACH};
  double moved[3] = {c[0] + 1.0, c[1], c[2]};
  for (int i = 0; i < 4 && !failed; ++i) {
    if (shk_instance_set_soft_point_target(sa, top, moved, weights[i], &error) != codes[i]) failed = 50 + i;
    else if (!same_next_frame(sa, sb, NULL, 0, n)) failed = 60 + i;
  }
  double m[12] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
  if (!failed && shk_instance_set_soft_transform_target(sa, middle, m, 10.0, &error) != SHK_ERROR_INVALID_ARGUMENT)
    failed = 70; /* a weight on a hard handle */
  if (!failed && shk_instance_set_point_target(sa, top, moved, &error) != SHK_ERROR_INVALID_ARGUMENT)
    failed = 71; /* a hard target on a soft handle */
  if (!failed && !same_next_frame(sa, sb, NULL, 0, n)) failed = 72;
  /* The frame's quality signal: the shadow stepped on an example-driven frame. */
  shk_frame_result r;
  if (!failed && shk_instance_solve_frame(sa, 1, NULL, 0, &r, &error) != SHK_OK) failed = 80;
  if (!failed && (r.iterations != 1 || !(r.energy >= 0.0) || r.took_shadow < 0 || r.far_above_reference < 0)) failed = 81;
  const int32_t frozen_or_bad[] = {99};
  const shk_instance_config bad_config = {0, 1, SHK_UPSAMPLER_FAST, frozen_or_bad, 1};
  shk_instance* none = NULL;
  if (!failed && (shk_instance_create_with_config(asset, &bad_config, &none, &error) != SHK_ERROR_INVALID_ARGUMENT ||
                  none != NULL))
    failed = 82;
  shk_instance_destroy(sa);
  shk_instance_destroy(sb);
  shk_asset_destroy(asset);
  return failed;
}

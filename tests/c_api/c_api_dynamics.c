/* The dynamic mode from C (issue 25): mass 0 is the quasi-static frame bit
 * for bit; bad dynamics are refused and change nothing; a moving handle
 * leaves the body moving (velocities) and a jump is a teleport; the crowd
 * calls take the same dynamics. The asset: the bar with a hard "top"
 * (test_c_api.cpp bakes it). Returns 0, or the number of the first check that
 * failed. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "shellik/shellik_c.h"

static shk_dynamics moving(void) {
  shk_dynamics d;
  memset(&d, 0, sizeof d);
  d.mass = 1.0;
  d.time_step = 1.0 / 60.0;
  d.damping = 1.0;
  return d;
}

/* One accepted dynamic frame on both instances, then the same bits on the render mesh. */
static int same_next_frame(shk_instance* a, shk_instance* b, const shk_dynamics* d, size_t n) {
  shk_error error;
  if (shk_instance_solve_frame_dynamic(a, 1, NULL, 0, d, NULL, &error) != SHK_OK) return 0;
  if (shk_instance_solve_frame_dynamic(b, 1, NULL, 0, d, NULL, &error) != SHK_OK) return 0;
  float* pa = (float*)malloc(sizeof(float) * 3 * n);
  float* pb = (float*)malloc(sizeof(float) * 3 * n);
  int same = pa != NULL && pb != NULL && shk_instance_upsample(a, pa, NULL, n, &error) == SHK_OK &&
             shk_instance_upsample(b, pb, NULL, n, &error) == SHK_OK && memcmp(pa, pb, sizeof(float) * 3 * n) == 0;
  free(pa);
  free(pb);
  return same;
}

static int move_top(shk_instance* instance, const shk_asset* asset, int32_t top, double dx) {
  shk_error error;
  double c[3];
  if (shk_asset_handle_rest_centroid(asset, top, c, &error) != SHK_OK) return 0;
  c[0] += dx * shk_asset_bbox_diagonal(asset);
  return shk_instance_set_point_target(instance, top, c, &error) == SHK_OK;
}

int shk_test_c_api_dynamics(const void* bytes, size_t size) {
  shk_error error;
  shk_asset* asset = NULL;
  if (shk_asset_open(bytes, size, &asset, &error) != SHK_OK) return 1;
  const size_t n = shk_asset_render_vertex_count(asset);
  const int32_t top = shk_asset_find_handle(asset, "top");
  if (top < 0) return 2;
  int failed = 0;
  shk_instance *a = NULL, *b = NULL;
  if (shk_instance_create(asset, 0, 1, &a, &error) != SHK_OK || shk_instance_create(asset, 0, 1, &b, &error) != SHK_OK)
    failed = 3;

  /* Mass 0 (every other field set) is shk_instance_solve_frame. */
  shk_dynamics off = moving();
  off.mass = 0.0;
  off.gravity[1] = -9.81;
  off.max_step = 1.0 / 240.0;
  shk_frame_result plain;
  shk_dynamic_frame_result dynamic;
  if (!failed && (!move_top(a, asset, top, 0.05) || !move_top(b, asset, top, 0.05))) failed = 4;
  if (!failed && (shk_instance_solve_frame(a, 1, NULL, 0, &plain, &error) != SHK_OK ||
                  shk_instance_solve_frame_dynamic(b, 1, NULL, 0, &off, &dynamic, &error) != SHK_OK))
    failed = 5;
  if (!failed && (plain.energy != dynamic.frame.energy || dynamic.inertia_energy != 0.0)) failed = 6;
  if (!failed && !same_next_frame(a, b, &off, n)) failed = 7;

  /* Refused, changing nothing. */
  const shk_dynamics good = moving();
  shk_dynamics bad[5];
  for (int i = 0; i < 5; ++i) bad[i] = good;
  bad[0].mass = -1.0;
  bad[1].mass = NAN;
  bad[2].time_step = 0.0;
  bad[3].damping = 1e5;
  bad[4].time_step = 1.0;
  bad[4].max_step = 1e-3; /* a thousand internal steps */
  const uint32_t codes[5] = {SHK_ERROR_INVALID_ARGUMENT, SHK_ERROR_NON_FINITE_INPUT, SHK_ERROR_INVALID_ARGUMENT,
                             SHK_ERROR_INVALID_ARGUMENT, SHK_ERROR_INVALID_ARGUMENT};
  for (int i = 0; i < 5 && !failed; ++i) {
    if (shk_instance_solve_frame_dynamic(a, 1, NULL, 0, &bad[i], &dynamic, &error) != codes[i]) failed = 10 + i;
    else if (!same_next_frame(a, b, &good, n)) failed = 20 + i;
  }

  /* A moving handle leaves the body moving; a jump of a diagonal is a teleport. */
  const uint32_t coarse = shk_instance_coarse_vertex_count(a);
  double* v = (double*)calloc(3 * (size_t)coarse + 3, sizeof(double));
  if (!failed && (coarse == 0 || v == NULL)) failed = 30;
  for (int f = 1; f <= 10 && !failed; ++f)
    if (!move_top(a, asset, top, 0.05 + 0.01 * f) ||
        shk_instance_solve_frame_dynamic(a, 1, NULL, 0, &good, &dynamic, &error) != SHK_OK)
      failed = 31;
  if (!failed && shk_instance_velocities(a, v, coarse, &error) != SHK_OK) failed = 32;
  double fastest = 0.0;
  for (uint32_t i = 0; i < coarse && !failed; ++i)
    fastest = fmax(fastest, sqrt(v[3 * i] * v[3 * i] + v[3 * i + 1] * v[3 * i + 1] + v[3 * i + 2] * v[3 * i + 2]));
  if (!failed && !(fastest > 0.0 && dynamic.inertia_energy > 0.0 && dynamic.teleported == 0)) failed = 33;
  if (!failed && shk_instance_velocities(a, v, coarse + 1, &error) != SHK_ERROR_INVALID_ARGUMENT) failed = 34;
  if (!failed && (!move_top(a, asset, top, 1.2) ||
                  shk_instance_solve_frame_dynamic(a, 1, NULL, 0, &good, &dynamic, &error) != SHK_OK ||
                  dynamic.teleported != 1))
    failed = 35;
  free(v);

  /* The root transform from C: refused when not a rotation; accepted, a
   * moving root carries the body (its velocity follows the root's). */
  const double scaled[12] = {2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0};
  const double not_finite[12] = {1, 0, 0, NAN, 0, 1, 0, 0, 0, 0, 1, 0};
  if (!failed && shk_instance_set_root_transform(b, scaled, &error) != SHK_ERROR_INVALID_ARGUMENT) failed = 36;
  if (!failed && shk_instance_set_root_transform(b, not_finite, &error) != SHK_ERROR_NON_FINITE_INPUT) failed = 37;
  double root[12] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
  for (int f = 1; f <= 5 && !failed; ++f) {
    root[3] = 0.002 * f * shk_asset_bbox_diagonal(asset); /* the root moves along x */
    if (shk_instance_set_root_transform(b, root, &error) != SHK_OK ||
        shk_instance_solve_frame_dynamic(b, 1, NULL, 0, &good, &dynamic, &error) != SHK_OK)
      failed = 38;
  }
  if (!failed && dynamic.teleported != 0) failed = 39;

  /* The crowd calls, with the dynamics and refusing bad ones. */
  shk_crowd_member members[2];
  memset(members, 0, sizeof members);
  members[0].instance = a;
  members[1].instance = b;
  members[0].update_interval = members[1].update_interval = 1;
  if (!failed && shk_crowd_validate_dynamic(members, 2, 1, &good, &error) != SHK_OK) failed = 40;
  if (!failed && shk_crowd_validate_dynamic(members, 2, 1, &bad[1], &error) != SHK_ERROR_NON_FINITE_INPUT) failed = 41;
  if (!failed && (shk_crowd_run_range_dynamic(members, 2, 0, 2, 1, &good, 0, &error) != SHK_OK || !members[0].solved ||
                  !members[1].solved))
    failed = 42;
  shk_instance_destroy(a);
  shk_instance_destroy(b);
  shk_asset_destroy(asset);
  return failed;
}

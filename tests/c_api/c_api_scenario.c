/* Compiled as C: proves shellik_c.h is a C header, and drives a baked bar
 * through it. Returns 0 on success, else the number of the failed check. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "shellik/shellik_c.h"

int shk_test_c_api_scenario(const void* bytes, size_t size) {
  shk_error error;
  shk_asset* asset = NULL;
  shk_instance* instance = NULL;
  if (shk_asset_open(bytes, size, &asset, &error) != 0) return 1;
  shk_asset* bad_asset = NULL;
  if (shk_asset_open(bytes, size / 2, &bad_asset, &error) == 0 || error.code == 0 || error.message[0] == 0 ||
      bad_asset != NULL)
    return 2;
  const int32_t top = shk_asset_find_handle(asset, "top");
  if (top < 0 || shk_asset_find_handle(asset, "nope") != -1) return 4;
  /* Version, error enum, handle queries. */
  if (shk_version() != SHELLIK_VERSION || strcmp(shk_version_string(), SHELLIK_VERSION_STRING) != 0) return 20;
  if (error.code != SHK_ERROR_CORRUPT_ASSET || strcmp(shk_status_name(SHK_ERROR_CORRUPT_ASSET), "corrupt asset") != 0)
    return 21;
  char name[8];
  if (shk_asset_handle_name(asset, (uint32_t)top, name, sizeof name) != 3 || strcmp(name, "top") != 0) return 22;
  if (shk_asset_handle_name(asset, (uint32_t)top, name, 2) != 3 || strcmp(name, "t") != 0) return 23;
  if (shk_asset_handle_name(asset, (uint32_t)top, NULL, 0) != 3) return 24;
  if (shk_asset_handle_name(asset, 999, name, sizeof name) != 0 || name[0] != 0) return 25;
  if (shk_asset_example_count(asset) == 0 || shk_asset_example_name(asset, 0, NULL, 0) == 0) return 26;
  if (shk_asset_handle_is_frozen(asset, (uint32_t)top) != 0 || shk_asset_handle_vertex_count(asset, (uint32_t)top) == 0)
    return 27;
  if (shk_asset_handle_vertex_count(asset, 999) != 0 || !(shk_asset_bbox_diagonal(asset) > 0.0)) return 28;
  double centroid[3];
  if (shk_asset_handle_rest_centroid(asset, top, centroid, &error) != SHK_OK) return 29;
  if (shk_asset_handle_rest_centroid(asset, 999, centroid, &error) != SHK_ERROR_INVALID_ARGUMENT) return 30;
  if (shk_asset_handle_rest_centroid(asset, -1, centroid, &error) != SHK_ERROR_INVALID_ARGUMENT) return 31;
  shk_instance* bad_instance = NULL;
  if (shk_instance_create(asset, 99, 1, &bad_instance, &error) == 0 || bad_instance != NULL) return 6;
  if (shk_instance_create(asset, 0, 1, &instance, &error) != 0) return 7;
  /* The rest centroid is the point a point target places: asking for it
   * from rest leaves the handle where it is. */
  shk_solve_result at_rest;
  if (shk_instance_set_point_target(instance, top, centroid, &error) != SHK_OK ||
      shk_instance_solve(instance, 10, NULL, 0, &at_rest, &error) != SHK_OK || !(at_rest.max_handle_error < 1e-9))
    return 32;

  const size_t n = shk_asset_render_vertex_count(asset);
  float* positions = malloc(3 * n * sizeof(float));
  float* normals = malloc(3 * n * sizeof(float));
  int failed = 0;
  shk_solve_result result;
  for (int frame = 1; frame <= 10 && !failed; ++frame) {
    const double xyz[3] = {0.05 * frame, 0.0, 4.0 - 0.01 * frame};
    if (shk_instance_set_point_target(instance, top, xyz, &error) != 0) failed = 8;
    else if (shk_instance_solve(instance, 10, NULL, 0, &result, &error) != 0) failed = 9;
    else if (shk_instance_upsample(instance, positions, normals, n, &error) != 0) failed = 10;
  }
  if (!failed && !(result.max_handle_error < 1e-3)) failed = 11;
  for (size_t i = 0; i < 3 * n && !failed; ++i)
    if (!isfinite(positions[i]) || !isfinite(normals[i])) failed = 12;
  const double nan_target[3] = {NAN, 0.0, 0.0};
  if (!failed && shk_instance_set_point_target(instance, top, nan_target, &error) == 0) failed = 13;
  if (!failed && shk_instance_upsample(instance, positions, normals, n - 1, &error) == 0) failed = 14;
  if (!failed && shk_instance_alpha(instance) == NULL) failed = 15;
  /* One level only: nothing coarser to start from. */
  if (!failed && (shk_instance_start_from(instance, instance, &error) == 0 || error.message[0] == 0)) failed = 16;
  if (!failed && shk_instance_start_from(instance, NULL, &error) == 0) failed = 17;

  /* The upsamplers: shk_instance_create's is the fast one, within its
   * tolerance of the reference (1e-5 of the diagonal); its ranges give the
   * bits of shk_instance_upsample. Two fresh instances, so that they solve alike. */
  shk_instance_destroy(instance);
  instance = NULL;
  shk_instance* reference = NULL;
  shk_instance* unknown = NULL;
  float* ranged = malloc(3 * n * sizeof(float));
  float* ranged_normals = malloc(3 * n * sizeof(float));
  if (!failed && (shk_instance_create_with_upsampler(asset, 0, 1, 7, &unknown, &error) != SHK_ERROR_INVALID_ARGUMENT ||
                  unknown != NULL))
    failed = 40;
  if (!failed && (shk_instance_create_with_upsampler(asset, 0, 1, SHK_UPSAMPLER_REFERENCE, &reference, &error) != 0 ||
                  shk_instance_create_with_upsampler(asset, 0, 1, SHK_UPSAMPLER_FAST, &instance, &error) != 0))
    failed = 41;
  const double xyz[3] = {0.3, 0.1, 3.8};
  if (!failed && (shk_instance_set_point_target(instance, top, xyz, &error) != 0 ||
                  shk_instance_set_point_target(reference, top, xyz, &error) != 0 ||
                  shk_instance_solve(instance, 3, NULL, 0, NULL, &error) != 0 ||
                  shk_instance_solve(reference, 3, NULL, 0, NULL, &error) != 0))
    failed = 42;
  if (!failed && (shk_instance_upsample(instance, positions, normals, n, &error) != 0 ||
                  shk_instance_upsample(reference, ranged, ranged_normals, n, &error) != 0))
    failed = 43;
  const double diagonal = shk_asset_bbox_diagonal(asset);
  for (size_t i = 0; i < 3 * n && !failed; ++i)
    if (!(fabs((double)positions[i] - (double)ranged[i]) <= 1e-5 * diagonal)) failed = 44;
  if (!failed && shk_instance_prepare_upsample(reference, &error) != SHK_ERROR_INVALID_ARGUMENT) failed = 45;
  if (!failed && shk_instance_upsample_positions(reference, 0, 1, ranged, n, &error) != SHK_ERROR_INVALID_ARGUMENT)
    failed = 46;
  const uint32_t half = (uint32_t)(n / 2), all = (uint32_t)n;
  if (!failed && (shk_instance_prepare_upsample(instance, &error) != 0 ||
                  shk_instance_upsample_positions(instance, half, all, ranged, n, &error) != 0 ||
                  shk_instance_upsample_positions(instance, 0, half, ranged, n, &error) != 0 ||
                  shk_instance_upsample_normals(instance, 0, half, ranged, ranged_normals, n, &error) != 0 ||
                  shk_instance_upsample_normals(instance, half, all, ranged, ranged_normals, n, &error) != 0))
    failed = 47;
  if (!failed && (memcmp(ranged, positions, 3 * n * sizeof(float)) != 0 ||
                  memcmp(ranged_normals, normals, 3 * n * sizeof(float)) != 0))
    failed = 48;
  if (!failed && shk_instance_upsample_positions(instance, half, all + 1, ranged, n, &error) == 0) failed = 49;
  if (!failed && shk_instance_upsample_normals(instance, 0, all, ranged, ranged_normals, n - 1, &error) == 0)
    failed = 50;
  shk_instance_destroy(reference);
  free(ranged);
  free(ranged_normals);
  free(positions);
  free(normals);
  shk_instance_destroy(instance);
  shk_asset_destroy(asset);
  return failed;
}

/* Regions from C (issue 31): the region count of a regional asset's levels,
 * the per-region weights after a frame (the global α their mix), and the
 * refusals of a wrong buffer. The asset: the bar baked with regions
 * (test_c_api.cpp), a hard "top". Returns 0, or the number of the first
 * check that failed. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "shellik/shellik_c.h"

int shk_test_c_api_regions(const void* bytes, size_t size) {
  shk_error error;
  shk_asset* asset = NULL;
  if (shk_asset_open(bytes, size, &asset, &error) != SHK_OK) return 1;
  shk_instance* body = NULL;
  if (shk_instance_create(asset, shk_asset_level_count(asset) - 1, 1, &body, &error) != SHK_OK) return 2;
  const uint32_t regions = shk_instance_region_count(body);
  const size_t k = shk_asset_example_count(asset);
  if (regions < 2 || shk_instance_region_count(NULL) != 0) return 3;
  const int32_t top = shk_asset_find_handle(asset, "top");
  double c[3];
  if (shk_asset_handle_rest_centroid(asset, top, c, &error) != SHK_OK) return 4;
  c[0] += 0.1 * shk_asset_bbox_diagonal(asset);
  if (shk_instance_set_point_target(body, top, c, &error) != SHK_OK) return 5;
  if (shk_instance_solve(body, 10, NULL, 0, NULL, &error) != SHK_OK) return 6;
  double* a = (double*)malloc(sizeof(double) * regions * k);
  if (a == NULL) return 7;
  int result = 0;
  if (shk_instance_region_alpha(body, a, regions * k - 1, &error) != SHK_ERROR_INVALID_ARGUMENT) result = 8;
  else if (strstr(error.message, "regions") == NULL) result = 9;
  else if (shk_instance_region_alpha(NULL, a, regions * k, &error) != SHK_ERROR_INVALID_ARGUMENT) result = 10;
  else if (shk_instance_region_alpha(body, a, regions * k, &error) != SHK_OK) result = 11;
  else {
    /* Every weight finite, and some region apart from another: the bar bends at one end. */
    double spread = 0.0;
    for (size_t i = 0; i < regions * k; ++i) {
      if (!isfinite(a[i])) result = 12;
      spread = fmax(spread, fabs(a[i] - a[i % k]));
    }
    const double* mean = shk_instance_alpha(body);
    if (result == 0 && (mean == NULL || !isfinite(mean[0]))) result = 13;
    if (result == 0 && !(spread > 0.0)) result = 14;
  }
  free(a);
  shk_instance_destroy(body);
  shk_asset_destroy(asset);
  return result;
}

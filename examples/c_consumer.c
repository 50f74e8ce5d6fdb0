/* The C API from an engine's (or an FFI binding's) side, on any asset: list
 * its handles, make an instance at the coarsest level, lift every target
 * handle a little for a few frames, upsample. Without an argument it checks
 * the version and an error path only. Exit 0 on success. C11. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "shellik/shellik_c.h"

static int check(uint32_t code, const shk_error* error, const char* what) {
  if (code == SHK_OK) return 0;
  fprintf(stderr, "c_consumer: %s: %s (%s)\n", what, error->message, shk_status_name(code));
  return 1;
}

static void* read_file(const char* path, size_t* size) {
  FILE* f = fopen(path, "rb");
  if (f == NULL) return NULL;
  fseek(f, 0, SEEK_END);
  const long n = ftell(f);
  fseek(f, 0, SEEK_SET);
  void* bytes = n > 0 ? malloc((size_t)n) : NULL; /* malloc: 16-byte aligned */
  if (bytes != NULL && fread(bytes, 1, (size_t)n, f) != (size_t)n) {
    free(bytes);
    bytes = NULL;
  }
  fclose(f);
  *size = bytes != NULL ? (size_t)n : 0;
  return bytes;
}

int main(int argc, char** argv) {
  printf("shellik %s (library %u, headers %d)\n", shk_version_string(), (unsigned)shk_version(), SHELLIK_VERSION);
  if (shk_version() != SHELLIK_VERSION) return 1;
  shk_error error;
  shk_asset* asset = NULL;
  static const unsigned char garbage[64] = {0};
  if (shk_asset_open(garbage, sizeof garbage, &asset, &error) != SHK_ERROR_CORRUPT_ASSET || asset != NULL) return 1;
  if (argc < 2) return 0;

  size_t size = 0;
  void* bytes = read_file(argv[1], &size);
  if (bytes == NULL) {
    fprintf(stderr, "c_consumer: cannot read %s\n", argv[1]);
    return 1;
  }
  int failed = check(shk_asset_open(bytes, size, &asset, &error), &error, "open");
  shk_instance* instance = NULL;
  const uint32_t levels = failed ? 0 : shk_asset_level_count(asset);
  if (!failed) failed = check(shk_instance_create(asset, levels - 1, 1, &instance, &error), &error, "create");

  const uint32_t handles = failed ? 0 : shk_asset_handle_count(asset);
  const double lift = failed ? 0.0 : 0.002 * shk_asset_bbox_diagonal(asset); /* per frame */
  double* rest = calloc(3 * (size_t)handles + 3, sizeof(double));
  for (uint32_t h = 0; h < handles && !failed; ++h) {
    char name[64];
    shk_asset_handle_name(asset, h, name, sizeof name);
    failed = check(shk_asset_handle_rest_centroid(asset, (int32_t)h, rest + 3 * h, &error), &error, "centroid");
    if (!failed)
      printf("  handle %u '%s': %u vertices%s, rest centroid (%.4g, %.4g, %.4g)\n", (unsigned)h, name,
             (unsigned)shk_asset_handle_vertex_count(asset, h), shk_asset_handle_is_frozen(asset, h) ? ", frozen" : "",
             rest[3 * h], rest[3 * h + 1], rest[3 * h + 2]);
  }

  const size_t n = failed ? 0 : shk_asset_render_vertex_count(asset);
  float* positions = malloc(3 * n * sizeof(float) + 1);
  float* normals = malloc(3 * n * sizeof(float) + 1);
  shk_solve_result result;
  memset(&result, 0, sizeof result);
  for (int frame = 1; frame <= 5 && !failed; ++frame) {
    for (uint32_t h = 0; h < handles && !failed; ++h) {
      if (shk_asset_handle_is_frozen(asset, h)) continue;
      const double xyz[3] = {rest[3 * h], rest[3 * h + 1] + lift * frame, rest[3 * h + 2]};
      failed = check(shk_instance_set_point_target(instance, (int32_t)h, xyz, &error), &error, "target");
    }
    if (!failed) failed = check(shk_instance_solve(instance, 3, NULL, 0, &result, &error), &error, "solve");
    if (!failed) failed = check(shk_instance_upsample(instance, positions, normals, n, &error), &error, "upsample");
  }
  for (size_t i = 0; i < 3 * n && !failed; ++i)
    if (!isfinite(positions[i]) || !isfinite(normals[i])) failed = 1;
  if (!failed)
    printf("%s: %u levels, %u handles, level %u: %d iterations, handle error %.3g\n", argv[1], (unsigned)levels,
           (unsigned)handles, (unsigned)(levels - 1), (int)result.iterations, result.max_handle_error);
  free(positions);
  free(normals);
  free(rest);
  shk_instance_destroy(instance);
  shk_asset_destroy(asset);
  free(bytes);
  return failed;
}

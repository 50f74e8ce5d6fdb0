/* The C interface of the shellik runtime (DESIGN.md §8): what C, C#, Rust or
 * any FFI binds. A thin layer over Asset, Instance and FrameJob
 * (shellik/frame_job.h): opaque handles, plain structs, error codes with a
 * message, no exceptions, no allocation per frame.
 *
 *   shk_asset* asset;   shk_asset_open(bytes, size, &asset, &error);
 *   shk_instance* lion; shk_instance_create(asset, 1, 1, &lion, &error);
 *   shk_instance_set_point_target(lion, shk_asset_find_handle(asset, "foot_fl"), xyz, &error);
 *   shk_instance_solve(lion, 3, NULL, 0, &result, &error);
 *   shk_instance_upsample(lion, positions, normals, shk_asset_render_vertex_count(asset), &error);
 *
 * The bytes given to shk_asset_open must outlive the asset and stay
 * unchanged (it is read in place), and start on a 16-byte boundary (malloc's
 * memory does). Destroy every instance before its asset. An asset may be
 * shared by instances on several threads; one instance is used by one thread
 * at a time. No C++ exception crosses this interface: an allocation failure
 * returns the out-of-memory code (15).
 * Error codes are shellik::ErrorCode's values (shellik/status.h). */
#ifndef SHELLIK_C_H
#define SHELLIK_C_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct shk_asset shk_asset;
typedef struct shk_instance shk_instance;

/* Every call that can fail returns 0 on success or an error code, and fills
 * *error (if not NULL) with the code and a message. */
typedef struct shk_error {
  uint32_t code;
  char message[256];
} shk_error;

typedef struct shk_solve_result {
  int32_t converged;  /* a stopping test was met */
  int32_t iterations;
  double energy;
  double max_handle_error;
  double solve_ms;    /* assembly + factorisation + back-substitution + line search */
} shk_solve_result;

uint32_t shk_asset_open(const void* bytes, size_t size, shk_asset** out, shk_error* error);
void shk_asset_destroy(shk_asset* asset);
uint32_t shk_asset_render_vertex_count(const shk_asset* asset);
uint32_t shk_asset_render_triangle_count(const shk_asset* asset);
/* 3 indices per triangle, render_triangle_count * 3 entries, valid while the asset lives. */
const uint32_t* shk_asset_render_triangles(const shk_asset* asset);
uint32_t shk_asset_example_count(const shk_asset* asset);
uint32_t shk_asset_level_count(const shk_asset* asset);
uint32_t shk_asset_handle_count(const shk_asset* asset);
/* The handle of that name (NUL-terminated), or -1. */
int32_t shk_asset_find_handle(const shk_asset* asset, const char* name);

/* level: 0 = finest; solve_alpha: 1 example-driven, 0 α given per solve. */
uint32_t shk_instance_create(const shk_asset* asset, uint32_t level, int32_t solve_alpha, shk_instance** out,
                             shk_error* error);
void shk_instance_destroy(shk_instance* instance);
/* Moves a handle so that its rest centroid lands on xyz[0..2]. */
uint32_t shk_instance_set_point_target(shk_instance* instance, int32_t handle, const double xyz[3], shk_error* error);
/* Places a handle rigidly: row-major 3x4 [R | t] applied to its rest positions. */
uint32_t shk_instance_set_transform_target(shk_instance* instance, int32_t handle, const double m[12],
                                           shk_error* error);
/* One frame: solve (at most max_iterations Gauss–Newton iterations) and fit
 * the frames. alpha/alpha_count: the example weights of a fixed-α instance
 * (else NULL, 0). result may be NULL. */
uint32_t shk_instance_solve(shk_instance* instance, int32_t max_iterations, const double* alpha, size_t alpha_count,
                            shk_solve_result* result, shk_error* error);
/* The render mesh: 3 floats per vertex each; normals may be NULL. count must
 * be shk_asset_render_vertex_count(). */
uint32_t shk_instance_upsample(const shk_instance* instance, float* positions, float* normals, size_t count,
                               shk_error* error);
/* The current example weights (shk_asset_example_count() entries). */
const double* shk_instance_alpha(const shk_instance* instance);
void shk_instance_reset(shk_instance* instance);
/* The next solve starts from `coarser`'s last solution (same asset, a coarser
 * level, solved since its reset), with its α and targets: Instance::start_from. */
uint32_t shk_instance_start_from(shk_instance* instance, const shk_instance* coarser, shk_error* error);

#ifdef __cplusplus
}
#endif

#endif /* SHELLIK_C_H */

/* The C interface of the shellik runtime (DESIGN.md §8): what C, C#, Rust or
 * any FFI binds. A thin layer over Asset, Instance and FrameJob
 * (shellik/frame_job.h): opaque handles, plain structs, error codes with a
 * message, no exceptions, no allocation per frame. For any asset:
 *
 *   shk_asset* asset;   shk_asset_open(bytes, size, &asset, &error);
 *   shk_instance* body; shk_instance_create(asset, shk_asset_level_count(asset) - 1, 1, &body, &error);
 *   int32_t foot = shk_asset_find_handle(asset, "foot_fl");      (or any h < shk_asset_handle_count)
 *   double xyz[3];      shk_asset_handle_rest_centroid(asset, foot, xyz, &error);
 *   xyz[1] += 0.1;      shk_instance_set_point_target(body, foot, xyz, &error);
 *   shk_instance_solve(body, 3, NULL, 0, &result, &error);
 *   shk_instance_upsample(body, positions, normals, shk_asset_render_vertex_count(asset), &error);
 *
 * (level_count - 1 is the coarsest level, what a game runs per character; 0
 * is the finest. examples/c_consumer.c does the above on any asset.)
 * The bytes given to shk_asset_open must outlive the asset and stay
 * unchanged (it is read in place), and start on a 16-byte boundary (malloc's
 * memory does). Destroy every instance before its asset. An asset may be
 * shared by instances on several threads; one instance is used by one thread
 * at a time. No C++ exception crosses this interface: an allocation failure
 * returns SHK_ERROR_OUT_OF_MEMORY.
 * Calls that can fail return a shk_status value as uint32_t (a fixed width
 * for FFI); the values are shellik::ErrorCode's (shellik/status.h). */
#ifndef SHELLIK_C_H
#define SHELLIK_C_H

#include <stddef.h>
#include <stdint.h>

#include "shellik/export.h"
#include "shellik/version.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Error codes: never renumbered, only appended (shellik::ErrorCode). */
typedef enum shk_status {
  SHK_OK = 0,
  SHK_ERROR_INVALID_ARGUMENT = 1,         /* a count, size, handle or option that makes no sense */
  SHK_ERROR_INDEX_OUT_OF_RANGE = 2,       /* a triangle or handle names a vertex that does not exist */
  SHK_ERROR_DEGENERATE_TRIANGLE = 3,
  SHK_ERROR_NON_MANIFOLD_EDGE = 4,
  SHK_ERROR_INCONSISTENT_ORIENTATION = 5,
  SHK_ERROR_ISOLATED_VERTEX = 6,
  SHK_ERROR_CONNECTIVITY_MISMATCH = 7,
  SHK_ERROR_NON_FINITE_INPUT = 8,         /* NaN or Inf in targets, weights or options */
  SHK_ERROR_EMPTY_MESH = 9,
  SHK_ERROR_NON_MANIFOLD_VERTEX = 10,
  SHK_ERROR_NUMERICAL_FAILURE = 11,
  SHK_ERROR_CORRUPT_ASSET = 12,           /* the bytes fail validation (size, offsets, checksum, ...) */
  SHK_ERROR_UNSUPPORTED_VERSION = 13,     /* an asset format newer than this runtime reads */
  SHK_ERROR_GPU_FAILURE = 14,
  SHK_ERROR_OUT_OF_MEMORY = 15,
  SHK_ERROR_OUT_OF_REACH = 16,            /* a finite target, example weight or soft weight beyond its documented reach */
  SHK_ERROR_IMPORTER_FAILED = 17          /* the baker's importer process crashed, ran out of memory or of time */
} shk_status;

/* The library's version: SHELLIK_VERSION of the headers it was built with
 * (major * 10000 + minor * 100 + patch), and as "MAJOR.MINOR.PATCH". A
 * program compares it with its own SHELLIK_VERSION to detect a mismatched
 * shared library. */
/* The engine's allocator (shellik/allocator.h): every block the runtime
 * allocates from now on comes from `allocate` and goes back to `deallocate`
 * (with the size and alignment it was asked for; `user` is passed through).
 * allocate returns NULL when it has no block: the call that needed it fails
 * with SHK_ERROR_OUT_OF_MEMORY. Install it before the first shk_asset_open;
 * objects keep the allocator they were made under. NULL restores the system
 * heap. Both functions must be thread-safe if several threads create objects. */
typedef struct shk_allocator {
  void* user;
  void* (*allocate)(void* user, size_t size, size_t alignment);
  void (*deallocate)(void* user, void* block, size_t size, size_t alignment);
} shk_allocator;
SHELLIK_API uint32_t shk_set_allocator(const shk_allocator* allocator);

SHELLIK_API uint32_t shk_version(void);
SHELLIK_API const char* shk_version_string(void);
/* A constant English name of the code ("invalid argument"); never NULL. */
SHELLIK_API const char* shk_status_name(uint32_t code);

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

SHELLIK_API uint32_t shk_asset_open(const void* bytes, size_t size, shk_asset** out, shk_error* error);
SHELLIK_API void shk_asset_destroy(shk_asset* asset);
SHELLIK_API uint32_t shk_asset_render_vertex_count(const shk_asset* asset);
SHELLIK_API uint32_t shk_asset_render_triangle_count(const shk_asset* asset);
/* 3 indices per triangle, render_triangle_count * 3 entries, valid while the asset lives. */
SHELLIK_API const uint32_t* shk_asset_render_triangles(const shk_asset* asset);
SHELLIK_API uint32_t shk_asset_example_count(const shk_asset* asset);
SHELLIK_API uint32_t shk_asset_level_count(const shk_asset* asset);
SHELLIK_API uint32_t shk_asset_handle_count(const shk_asset* asset);
/* The rest pose's bounding-box diagonal (model units): a scale for targets. */
SHELLIK_API double shk_asset_bbox_diagonal(const shk_asset* asset);
/* The handle of that name (NUL-terminated), or -1. */
SHELLIK_API int32_t shk_asset_find_handle(const shk_asset* asset, const char* name);
/* Names, snprintf-style: copies the name, NUL-terminated and cut to
 * buffer_size - 1 bytes, into buffer (which may be NULL when buffer_size is
 * 0) and returns its full length; a handle (example) out of range gives 0 and
 * an empty buffer. Names are UTF-8, as the artist's file had them. */
SHELLIK_API size_t shk_asset_handle_name(const shk_asset* asset, uint32_t handle, char* buffer,
                                         size_t buffer_size);
SHELLIK_API size_t shk_asset_example_name(const shk_asset* asset, uint32_t example, char* buffer,
                                          size_t buffer_size);
/* The render mesh's parts (glTF primitives, one per material as a rule), in
 * vertex order; at least 1 (a single-part mesh is one part). Part p owns
 * render vertices [first_vertex, first_vertex + vertex_count) of every output
 * and triangles [first_triangle, first_triangle + triangle_count), whose
 * indices stay within those vertices. */
typedef struct shk_render_part {
  uint32_t first_vertex, vertex_count;
  uint32_t first_triangle, triangle_count;
  int32_t source_index; /* the primitive's index in its glTF mesh; -1 if none */
} shk_render_part;
SHELLIK_API uint32_t shk_asset_render_part_count(const shk_asset* asset);
/* SHK_OK, or SHK_ERROR_INVALID_ARGUMENT for a part out of range (out untouched). */
SHELLIK_API uint32_t shk_asset_render_part(const shk_asset* asset, uint32_t part, shk_render_part* out,
                                           shk_error* error);
/* The part's name (its material's, else "primitive <index>"; empty for the
 * implicit whole part), snprintf-style as the names above. */
SHELLIK_API size_t shk_asset_render_part_name(const shk_asset* asset, uint32_t part, char* buffer,
                                              size_t buffer_size);
/* 1 if the handle is frozen (held at rest; it takes no targets), 0 if it is
 * a target handle or out of range. */
SHELLIK_API int32_t shk_asset_handle_is_frozen(const shk_asset* asset, uint32_t handle);
/* How many shell vertices the handle holds (0 out of range). */
SHELLIK_API uint32_t shk_asset_handle_vertex_count(const shk_asset* asset, uint32_t handle);
/* The mean rest position of the handle's vertices, in model space: the point
 * shk_instance_set_point_target places (the same on every level). */
SHELLIK_API uint32_t shk_asset_handle_rest_centroid(const shk_asset* asset, int32_t handle, double xyz[3],
                                                    shk_error* error);

/* level: 0 = finest, shk_asset_level_count() - 1 the coarsest; solve_alpha: 1 example-driven, 0 α given per solve. */
SHELLIK_API uint32_t shk_instance_create(const shk_asset* asset, uint32_t level, int32_t solve_alpha,
                                         shk_instance** out, shk_error* error);
/* Which CPU upsampler shk_instance_upsample runs (shellik::CpuUpsampler). */
typedef enum shk_upsampler {
  SHK_UPSAMPLER_FAST = 0,      /* shk_instance_create's: SIMD, within 1e-5 of the diagonal and 0.25 deg of the reference */
  SHK_UPSAMPLER_REFERENCE = 1  /* the definition, for tests and debugging */
} shk_upsampler;
/* shk_instance_create with a chosen CPU upsampler (a shk_upsampler value). */
SHELLIK_API uint32_t shk_instance_create_with_upsampler(const shk_asset* asset, uint32_t level, int32_t solve_alpha,
                                                        uint32_t upsampler, shk_instance** out, shk_error* error);
/* Everything shellik::InstanceConfig holds, soft handles included: the
 * handles in soft_handles (soft_handle_count of them; NULL when 0) take
 * weighted targets (shk_instance_set_soft_point_target), every other target
 * handle is hard. The array is read during the call only. */
typedef struct shk_instance_config {
  uint32_t level;
  int32_t solve_alpha;
  uint32_t upsampler; /* a shk_upsampler value */
  const int32_t* soft_handles;
  size_t soft_handle_count;
} shk_instance_config;
SHELLIK_API uint32_t shk_instance_create_with_config(const shk_asset* asset, const shk_instance_config* config,
                                                     shk_instance** out, shk_error* error);
SHELLIK_API void shk_instance_destroy(shk_instance* instance);
/* Moves a handle so that its rest centroid lands on xyz[0..2]. */
SHELLIK_API uint32_t shk_instance_set_point_target(shk_instance* instance, int32_t handle, const double xyz[3],
                                                   shk_error* error);
/* The character's placement in the world (shellik::Instance::set_root_transform):
 * row-major 3x4 [R | t], world_from_model, a rotation and a translation.
 * Targets set afterwards are in world space; outputs stay in model space. In
 * the dynamic mode the world is the inertial frame: the root's motion swings
 * the painted parts. Refused: not finite (SHK_ERROR_NON_FINITE_INPUT), a
 * scale or a shear (SHK_ERROR_INVALID_ARGUMENT). */
SHELLIK_API uint32_t shk_instance_set_root_transform(shk_instance* instance, const double m[12], shk_error* error);
/* Places a handle rigidly: row-major 3x4 [R | t] applied to its rest positions. */
SHELLIK_API uint32_t shk_instance_set_transform_target(shk_instance* instance, int32_t handle, const double m[12],
                                                       shk_error* error);
/* Targets of a soft handle (shk_instance_config.soft_handles) with a weight:
 * w * mean over the handle's vertices of |x - t|^2 / diag^2 joins the shell
 * energy (shellik::HandleTarget::weight); 0 turns it off. Refused, changing
 * nothing: NaN (SHK_ERROR_NON_FINITE_INPUT), negative or infinite weights and
 * hard handles (SHK_ERROR_INVALID_ARGUMENT), weights above 1e12
 * (SHK_ERROR_OUT_OF_REACH). */
SHELLIK_API uint32_t shk_instance_set_soft_point_target(shk_instance* instance, int32_t handle, const double xyz[3],
                                                        double weight, shk_error* error);
SHELLIK_API uint32_t shk_instance_set_soft_transform_target(shk_instance* instance, int32_t handle,
                                                            const double m[12], double weight, shk_error* error);
/* One frame: solve (at most max_iterations Gauss–Newton iterations) and fit
 * the frames. alpha/alpha_count: the example weights of a fixed-α instance
 * (else NULL, 0). result may be NULL. */
SHELLIK_API uint32_t shk_instance_solve(shk_instance* instance, int32_t max_iterations, const double* alpha,
                                        size_t alpha_count, shk_solve_result* result, shk_error* error);
/* shk_instance_solve with the frame's quality signal (shellik::SolveResult). */
typedef struct shk_frame_result {
  int32_t converged;
  int32_t iterations;
  double energy;
  double max_handle_error;
  double solve_ms;
  /* The shadow, a fresh solve of the same targets run beside the warm one:
   * its energy (-1 on frames where it did not step); far_above_reference: the
   * warm pose ended above twenty times that, a wrong pose; took_shadow: the
   * frame returned the shadow's pose instead (the pose may jump). */
  double reference_energy;
  int32_t far_above_reference;
  int32_t took_shadow;
  int32_t restarted; /* the frame started from the blend fitted to the targets */
} shk_frame_result;
SHELLIK_API uint32_t shk_instance_solve_frame(shk_instance* instance, int32_t max_iterations, const double* alpha,
                                              size_t alpha_count, shk_frame_result* result, shk_error* error);
/* The dynamic mode (shellik::SolveSettings::Dynamics, issue 25): each solve
 * one implicit-Euler step of the shell as an elastic body, so painted parts
 * (ears, tails, cloth) lag, overshoot and swing. mass 0 is off (the
 * quasi-static solve); time_step the frame's length in seconds; damping a
 * rate per second; gravity in model units per second squared, in the model's
 * space; max_step a fixed internal step (0: one step a frame; 1/240 gives
 * the same motion at 30, 60 and 120 Hz). Out of range (mass outside
 * [0, 1e8], time_step not in (0, 1], damping outside [0, 1e4], more than 64
 * internal steps, NaN anywhere) is refused before anything changes. */
typedef struct shk_dynamics {
  double mass;
  double time_step;
  double damping;
  double gravity[3];
  double max_step;
} shk_dynamics;
/* shk_instance_solve_frame's result and the dynamic mode's own. */
typedef struct shk_dynamic_frame_result {
  shk_frame_result frame;
  double inertia_energy; /* the mass term's share of frame.energy */
  int32_t teleported;    /* a handle jumped more than a quarter diagonal: the body started this frame at rest */
} shk_dynamic_frame_result;
/* shk_instance_solve_frame in the dynamic mode; dynamics NULL is
 * shk_instance_solve_frame. result may be NULL. */
SHELLIK_API uint32_t shk_instance_solve_frame_dynamic(shk_instance* instance, int32_t max_iterations,
                                                      const double* alpha, size_t alpha_count,
                                                      const shk_dynamics* dynamics, shk_dynamic_frame_result* result,
                                                      shk_error* error);
/* The velocity of every coarse vertex (3 doubles each, count =
 * shk_instance_coarse_vertex_count()): zero until a dynamic frame moves it. */
SHELLIK_API uint32_t shk_instance_coarse_vertex_count(const shk_instance* instance);
SHELLIK_API uint32_t shk_instance_velocities(const shk_instance* instance, double* xyz, size_t count,
                                             shk_error* error);

/* A crowd of instances of one asset and level, for an engine's job system
 * (shellik::CrowdJob, shellik/crowd_job.h): set each member's targets on its
 * instance, call shk_crowd_validate once per frame, then shk_crowd_run_range
 * over disjoint [begin, end) ranges on any threads. A member is solved on the
 * crowd frames where frame % update_interval == phase % update_interval
 * (update_interval 1 to 64; 1: every frame) and carried, untouched and at no
 * cost, on the others. positions/normals: the member's render mesh (3 floats
 * a vertex, shk_asset_render_vertex_count() of them), or NULL. Out: solved,
 * result (on solved frames) and status, the member's own shk_status; a
 * refused member is left as it was, the others run on. Nothing is
 * allocated. */
typedef struct shk_crowd_member {
  shk_instance* instance;
  float* positions;
  float* normals;
  uint32_t update_interval;
  uint32_t phase;
  int32_t solved;
  uint32_t status;
  shk_frame_result result;
} shk_crowd_member;
/* 1 to 1024 members, distinct instances of one asset and level, intervals in
 * range; max_iterations as shk_instance_solve's. */
SHELLIK_API uint32_t shk_crowd_validate(const shk_crowd_member* members, size_t count, int32_t max_iterations,
                                        shk_error* error);
/* Returns the first failing member's status in the range (0: all ok). */
SHELLIK_API uint32_t shk_crowd_run_range(shk_crowd_member* members, size_t count, size_t begin, size_t end,
                                         int32_t max_iterations, uint64_t frame, shk_error* error);
/* The crowd calls in the dynamic mode (dynamics NULL: quasi-static, the
 * calls above). Every member takes the same dynamics; a member's own refusal
 * is its status, as above. */
SHELLIK_API uint32_t shk_crowd_validate_dynamic(const shk_crowd_member* members, size_t count, int32_t max_iterations,
                                                const shk_dynamics* dynamics, shk_error* error);
SHELLIK_API uint32_t shk_crowd_run_range_dynamic(shk_crowd_member* members, size_t count, size_t begin, size_t end,
                                                 int32_t max_iterations, const shk_dynamics* dynamics, uint64_t frame,
                                                 shk_error* error);
/* The render mesh: 3 floats per vertex each; normals may be NULL. count must
 * be shk_asset_render_vertex_count(). */
SHELLIK_API uint32_t shk_instance_upsample(const shk_instance* instance, float* positions, float* normals,
                                           size_t count, shk_error* error);
/* The fast upsampler in ranges, for an engine's job system (SHK_UPSAMPLER_FAST
 * instances; Instance::prepare_upsample): once per frame after the solve
 * shk_instance_prepare_upsample, then positions of render vertices
 * [begin, end) on any threads over disjoint ranges, then, once every range's
 * positions are written, normals the same way. positions and normals hold
 * count = shk_asset_render_vertex_count() vertices of 3 floats; each call
 * writes its range only. Any split gives the bits of shk_instance_upsample.
 * Write-only: no call reads positions or normals (they may be a write-only
 * mapping); shk_instance_upsample_normals takes its positions from the
 * instance's own copy and ignores its positions argument, which may be NULL. */
SHELLIK_API uint32_t shk_instance_prepare_upsample(const shk_instance* instance, shk_error* error);
SHELLIK_API uint32_t shk_instance_upsample_positions(const shk_instance* instance, uint32_t begin, uint32_t end,
                                                     float* positions, size_t count, shk_error* error);
SHELLIK_API uint32_t shk_instance_upsample_normals(const shk_instance* instance, uint32_t begin, uint32_t end,
                                                   const float* positions, float* normals, size_t count,
                                                   shk_error* error);
/* The current example weights (shk_asset_example_count() entries); with
 * regions, their area-weighted mix over the body. */
SHELLIK_API const double* shk_instance_alpha(const shk_instance* instance);
/* Regions (issue 31): the instance's level has this many (1: one α for the
 * whole body; 0 for a null instance). */
SHELLIK_API uint32_t shk_instance_region_count(const shk_instance* instance);
/* The example weights per region, region-major: out[r * examples + i];
 * count must be shk_instance_region_count() * shk_asset_example_count(). */
SHELLIK_API uint32_t shk_instance_region_alpha(const shk_instance* instance, double* out, size_t count,
                                               shk_error* error);
SHELLIK_API void shk_instance_reset(shk_instance* instance);
/* The next solve starts from `coarser`'s last solution (same asset, a coarser
 * level, solved since its reset), with its α and targets: Instance::start_from. */
SHELLIK_API uint32_t shk_instance_start_from(shk_instance* instance, const shk_instance* coarser, shk_error* error);

#ifdef __cplusplus
}
#endif

#endif /* SHELLIK_C_H */

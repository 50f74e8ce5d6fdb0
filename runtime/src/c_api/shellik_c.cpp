// The C interface (shellik/shellik_c.h) over Asset, Instance and FrameJob.
#include "shellik/shellik_c.h"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstring>
#include <memory>
#include <new>
#include <span>
#include <string_view>

#include "shellik/asset.h"
#include "shellik/crowd_job.h"
#include "shellik/instance.h"
#include "shellik/status.h"
#include "shellik/version.h"

struct shk_asset : shellik::AllocatedObject {
  shellik::Asset asset;
};
struct shk_instance : shellik::AllocatedObject {
  std::unique_ptr<shellik::Instance> instance;
};

namespace {

// shk_set_allocator's function pointers as a shellik::Allocator.
class CAllocator final : public shellik::Allocator {
 public:
  CAllocator(const shk_allocator& a, CAllocator* older) : next(older), a_(a) {}
  void* allocate(std::size_t size, std::size_t alignment) noexcept override {
    return a_.allocate(a_.user, size, alignment);
  }
  void deallocate(void* block, std::size_t size, std::size_t alignment) noexcept override {
    a_.deallocate(a_.user, block, size, alignment);
  }

 CAllocator* next;  // the ones installed before, kept (see shk_set_allocator)

 private:
  shk_allocator a_;
};

std::atomic<CAllocator*> g_c_allocators{nullptr};

}  // namespace

namespace {

uint32_t report(const shellik::Status& s, shk_error* error) {
  if (error != nullptr) {
    error->code = static_cast<uint32_t>(s.code());
    // Cut to the buffer, NUL-terminated (a copy, not snprintf: GCC warns
    // that a Status message may be longer, which is why it is cut).
    const std::string_view m = s.message();
    const std::size_t n = std::min(m.size(), sizeof error->message - 1);
    std::memcpy(error->message, m.data(), n);
    error->message[n] = '\0';
  }
  return static_cast<uint32_t>(s.code());
}

uint32_t fail(shellik::ErrorCode code, const char* message, shk_error* error) {
  return report(shellik::Status::error(code, "%s", message), error);
}

// No C++ exception may cross the C boundary: allocation failures become an
// error code (the library itself throws nothing else).
template <class F>
uint32_t guarded(const char* what, shk_error* error, F&& f) {
  try {
    return f();
  } catch (const std::bad_alloc&) {
    return fail(shellik::ErrorCode::kOutOfMemory, what, error);
  } catch (...) {
    return fail(shellik::ErrorCode::kNumericalFailure, what, error);
  }
}

// Float3 and float[3] have the same layout; the spans reinterpret caller arrays.
static_assert(sizeof(shellik::Float3) == 3 * sizeof(float));

// The C enum is shellik::ErrorCode, value for value.
constexpr bool same_code(shk_status c, shellik::ErrorCode e) {
  return static_cast<std::uint32_t>(c) == static_cast<std::uint32_t>(e);
}
static_assert(same_code(SHK_OK, shellik::ErrorCode::kOk));
static_assert(same_code(SHK_ERROR_INVALID_ARGUMENT, shellik::ErrorCode::kInvalidArgument));
static_assert(same_code(SHK_ERROR_INDEX_OUT_OF_RANGE, shellik::ErrorCode::kIndexOutOfRange));
static_assert(same_code(SHK_ERROR_DEGENERATE_TRIANGLE, shellik::ErrorCode::kDegenerateTriangle));
static_assert(same_code(SHK_ERROR_NON_MANIFOLD_EDGE, shellik::ErrorCode::kNonManifoldEdge));
static_assert(same_code(SHK_ERROR_INCONSISTENT_ORIENTATION, shellik::ErrorCode::kInconsistentOrientation));
static_assert(same_code(SHK_ERROR_ISOLATED_VERTEX, shellik::ErrorCode::kIsolatedVertex));
static_assert(same_code(SHK_ERROR_CONNECTIVITY_MISMATCH, shellik::ErrorCode::kConnectivityMismatch));
static_assert(same_code(SHK_ERROR_NON_FINITE_INPUT, shellik::ErrorCode::kNonFiniteInput));
static_assert(same_code(SHK_ERROR_EMPTY_MESH, shellik::ErrorCode::kEmptyMesh));
static_assert(same_code(SHK_ERROR_NON_MANIFOLD_VERTEX, shellik::ErrorCode::kNonManifoldVertex));
static_assert(same_code(SHK_ERROR_NUMERICAL_FAILURE, shellik::ErrorCode::kNumericalFailure));
static_assert(same_code(SHK_ERROR_CORRUPT_ASSET, shellik::ErrorCode::kCorruptAsset));
static_assert(same_code(SHK_ERROR_UNSUPPORTED_VERSION, shellik::ErrorCode::kUnsupportedVersion));
static_assert(same_code(SHK_ERROR_GPU_FAILURE, shellik::ErrorCode::kGpuFailure));
static_assert(same_code(SHK_ERROR_OUT_OF_MEMORY, shellik::ErrorCode::kOutOfMemory));
static_assert(same_code(SHK_ERROR_OUT_OF_REACH, shellik::ErrorCode::kOutOfReach));
static_assert(same_code(SHK_ERROR_IMPORTER_FAILED, shellik::ErrorCode::kImporterFailed));

// snprintf-style copy of a name that is not NUL-terminated.
size_t copy_name(std::string_view name, char* buffer, size_t buffer_size) {
  if (buffer != nullptr && buffer_size > 0) {
    const size_t n = name.size() < buffer_size - 1 ? name.size() : buffer_size - 1;
    if (n > 0) std::memcpy(buffer, name.data(), n);
    buffer[n] = '\0';
  }
  return name.size();
}


void to_c_result(const shellik::SolveResult& r, shk_frame_result* result) {
  result->converged = r.converged ? 1 : 0;
  result->iterations = r.iterations;
  result->energy = r.energy;
  result->max_handle_error = r.max_handle_error;
  result->solve_ms = r.timings.assembly_ms + r.timings.factorization_ms + r.timings.back_substitution_ms +
                     r.timings.line_search_ms;
  result->reference_energy = r.reference_energy;
  result->far_above_reference = r.far_above_reference ? 1 : 0;
  result->took_shadow = r.took_shadow ? 1 : 0;
  result->restarted = r.restarted ? 1 : 0;
}

shellik::SolveSettings::Dynamics to_dynamics(const shk_dynamics& d) {
  shellik::SolveSettings::Dynamics out;
  out.mass = d.mass;
  out.time_step = d.time_step;
  out.damping = d.damping;
  out.gravity = shellik::Vec3(d.gravity[0], d.gravity[1], d.gravity[2]);
  out.max_step = d.max_step;
  return out;
}

// A crowd frame's settings: frame_settings() with the caller's budget and,
// when given, the dynamic mode's (outside extern "C": it returns a C++ type).
shellik::SolveSettings crowd_settings(int32_t max_iterations, const shk_dynamics* dynamics) {
  shellik::SolveSettings settings = shellik::frame_settings();
  settings.max_iterations = max_iterations;
  if (dynamics != nullptr) settings.dynamics = to_dynamics(*dynamics);
  return settings;
}

// A C crowd member as the C++ one (spans over the caller's arrays).
shellik::CrowdMember to_member(const shk_crowd_member& m) {
  shellik::CrowdMember member;
  member.instance = m.instance == nullptr ? nullptr : m.instance->instance.get();
  if (member.instance != nullptr && m.positions != nullptr) {
    const std::size_t n = member.instance->asset().render_vertex_count();
    member.positions = std::span(reinterpret_cast<shellik::Float3*>(m.positions), n);
    if (m.normals != nullptr) member.normals = std::span(reinterpret_cast<shellik::Float3*>(m.normals), n);
  }
  member.update_interval = m.update_interval;
  member.phase = m.phase;
  return member;
}

}  // namespace

extern "C" {

uint32_t shk_version(void) { return SHELLIK_VERSION; }

uint32_t shk_set_allocator(const shk_allocator* allocator) {
  // One slot per process, like the C++ set_allocator; the C wrapper lives on
  // for as long as objects made under it may (it is never freed: a few bytes,
  // and the objects' own headers point at it).
  if (allocator != nullptr && (allocator->allocate == nullptr || allocator->deallocate == nullptr))
    return static_cast<uint32_t>(shellik::ErrorCode::kInvalidArgument);
  if (allocator == nullptr) {
    shellik::set_allocator(nullptr);
    return SHK_OK;
  }
  try {
    // The wrapper itself from the system heap: it must outlive every object.
    void* block = shellik::system_allocator().allocate(sizeof(CAllocator), alignof(CAllocator));
    if (block == nullptr) return SHK_ERROR_OUT_OF_MEMORY;
    auto* wrapper = new (block) CAllocator(*allocator, g_c_allocators.load());
    g_c_allocators.store(wrapper);
    shellik::set_allocator(wrapper);
  } catch (...) {
    return SHK_ERROR_OUT_OF_MEMORY;
  }
  return SHK_OK;
}
const char* shk_version_string(void) { return shellik::version(); }
const char* shk_status_name(uint32_t code) { return shellik::to_string(static_cast<shellik::ErrorCode>(code)); }

uint32_t shk_asset_open(const void* bytes, size_t size, shk_asset** out, shk_error* error) {
  if (out == nullptr || (bytes == nullptr && size > 0))
    return fail(shellik::ErrorCode::kInvalidArgument, "shk_asset_open: null argument", error);
  *out = nullptr;
  return guarded("shk_asset_open: out of memory", error, [&] {
    auto a = std::make_unique<shk_asset>();
    const shellik::Status s = shellik::Asset::open(std::span(static_cast<const std::byte*>(bytes), size), &a->asset);
    if (s.ok()) *out = a.release();
    return report(s, error);
  });
}

void shk_asset_destroy(shk_asset* asset) { delete asset; }
uint32_t shk_asset_render_vertex_count(const shk_asset* a) { return a ? a->asset.render_vertex_count() : 0; }
uint32_t shk_asset_render_triangle_count(const shk_asset* a) { return a ? a->asset.render_triangle_count() : 0; }
const uint32_t* shk_asset_render_triangles(const shk_asset* a) { return a ? a->asset.render_triangles().data() : nullptr; }
uint32_t shk_asset_example_count(const shk_asset* a) { return a ? a->asset.example_count() : 0; }
uint32_t shk_asset_level_count(const shk_asset* a) { return a ? a->asset.level_count() : 0; }
uint32_t shk_asset_handle_count(const shk_asset* a) { return a ? a->asset.handle_count() : 0; }
double shk_asset_bbox_diagonal(const shk_asset* a) { return a ? a->asset.bbox_diagonal() : 0.0; }
int32_t shk_asset_find_handle(const shk_asset* a, const char* name) {
  return a && name ? a->asset.find_handle(name) : -1;
}

size_t shk_asset_handle_name(const shk_asset* a, uint32_t handle, char* buffer, size_t buffer_size) {
  const bool valid = a != nullptr && handle < a->asset.handle_count();
  return copy_name(valid ? a->asset.handle_name(handle) : std::string_view(), buffer, buffer_size);
}

size_t shk_asset_example_name(const shk_asset* a, uint32_t example, char* buffer, size_t buffer_size) {
  const bool valid = a != nullptr && example < a->asset.example_count();
  return copy_name(valid ? a->asset.example_name(example) : std::string_view(), buffer, buffer_size);
}

uint32_t shk_asset_render_part_count(const shk_asset* a) { return a != nullptr ? a->asset.render_part_count() : 0; }

uint32_t shk_asset_render_part(const shk_asset* a, uint32_t part, shk_render_part* out, shk_error* error) {
  if (a == nullptr || out == nullptr)
    return fail(shellik::ErrorCode::kInvalidArgument, "shk_asset_render_part: null argument", error);
  if (part >= a->asset.render_part_count())
    return report(shellik::Status::error(shellik::ErrorCode::kInvalidArgument,
                                         "shk_asset_render_part: part %u out of range (the asset has %u)", part,
                                         a->asset.render_part_count()),
                  error);
  const shellik::RenderPartView v = a->asset.render_part(part);
  out->first_vertex = v.first_vertex;
  out->vertex_count = v.vertex_count;
  out->first_triangle = v.first_triangle;
  out->triangle_count = v.triangle_count;
  out->source_index = v.source_index;
  return report(shellik::Status(), error);
}

size_t shk_asset_render_part_name(const shk_asset* a, uint32_t part, char* buffer, size_t buffer_size) {
  const bool valid = a != nullptr && part < a->asset.render_part_count();
  return copy_name(valid ? a->asset.render_part(part).name : std::string_view(), buffer, buffer_size);
}

int32_t shk_asset_handle_is_frozen(const shk_asset* a, uint32_t handle) {
  if (a == nullptr || handle >= a->asset.handle_count()) return 0;
  return a->asset.handle_kind(handle) == shellik::asset::HandleKind::kFrozen ? 1 : 0;
}

uint32_t shk_asset_handle_vertex_count(const shk_asset* a, uint32_t handle) {
  if (a == nullptr || handle >= a->asset.handle_count()) return 0;
  return static_cast<uint32_t>(a->asset.handle_shell_vertices(handle).size());
}

uint32_t shk_asset_handle_rest_centroid(const shk_asset* a, int32_t handle, double xyz[3], shk_error* error) {
  if (a == nullptr || xyz == nullptr)
    return fail(shellik::ErrorCode::kInvalidArgument, "shk_asset_handle_rest_centroid: null argument", error);
  if (handle < 0 || static_cast<uint32_t>(handle) >= a->asset.handle_count())
    return report(shellik::Status::error(shellik::ErrorCode::kInvalidArgument,
                                         "shk_asset_handle_rest_centroid: handle %d out of range (the asset has %u)",
                                         handle, a->asset.handle_count()),
                  error);
  // What Instance places: the mean of the handle's coarse rest positions
  // (coarse vertices are shell vertices, so every level gives the same point).
  const auto h = static_cast<uint32_t>(handle);
  const shellik::AssetLevel& level = a->asset.level(0);
  const std::span<const shellik::Vec3> rest = level.model.rest_positions();
  const uint32_t first = a->asset.handle_first_vertex(h);
  const size_t count = a->asset.handle_shell_vertices(h).size();
  shellik::Vec3 sum = shellik::Vec3::Zero();
  for (size_t e = first; e < first + count; ++e) sum += rest[level.handle_vertices[e]];
  sum /= static_cast<double>(count);
  for (int i = 0; i < 3; ++i) xyz[i] = sum[i];
  return report(shellik::Status(), error);
}

uint32_t shk_instance_create_with_config(const shk_asset* asset, const shk_instance_config* config,
                                         shk_instance** out, shk_error* error) {
  if (asset == nullptr || config == nullptr || out == nullptr ||
      (config->soft_handles == nullptr && config->soft_handle_count > 0))
    return fail(shellik::ErrorCode::kInvalidArgument, "shk_instance_create: null argument", error);
  *out = nullptr;
  if (config->upsampler != SHK_UPSAMPLER_FAST && config->upsampler != SHK_UPSAMPLER_REFERENCE)
    return fail(shellik::ErrorCode::kInvalidArgument, "shk_instance_create: unknown upsampler", error);
  return guarded("shk_instance_create: out of memory", error, [&] {
    auto i = std::make_unique<shk_instance>();
    shellik::InstanceConfig c;
    c.level = config->level;
    c.solve_alpha = config->solve_alpha != 0;
    c.upsampler = config->upsampler == SHK_UPSAMPLER_REFERENCE ? shellik::CpuUpsampler::kReference
                                                               : shellik::CpuUpsampler::kFast;
    c.soft_handles = std::span(config->soft_handles, config->soft_handles == nullptr ? 0 : config->soft_handle_count);
    const shellik::Status s = shellik::Instance::create(asset->asset, c, &i->instance);
    if (s.ok()) *out = i.release();
    return report(s, error);
  });
}

uint32_t shk_instance_create_with_upsampler(const shk_asset* asset, uint32_t level, int32_t solve_alpha,
                                            uint32_t upsampler, shk_instance** out, shk_error* error) {
  const shk_instance_config config{level, solve_alpha, upsampler, nullptr, 0};
  return shk_instance_create_with_config(asset, &config, out, error);
}

uint32_t shk_instance_create(const shk_asset* asset, uint32_t level, int32_t solve_alpha, shk_instance** out,
                             shk_error* error) {
  return shk_instance_create_with_upsampler(asset, level, solve_alpha, SHK_UPSAMPLER_FAST, out, error);
}

void shk_instance_destroy(shk_instance* instance) { delete instance; }

namespace {

uint32_t set_point_target(shk_instance* instance, int32_t handle, const double xyz[3], double weight,
                          shk_error* error) {
  if (instance == nullptr || xyz == nullptr)
    return fail(shellik::ErrorCode::kInvalidArgument, "shk_instance_set_point_target: null argument", error);
  shellik::HandleTarget t;
  t.handle = handle;
  t.point = shellik::Vec3(xyz[0], xyz[1], xyz[2]);
  t.weight = weight;
  return report(instance->instance->set_targets(std::span(&t, 1)), error);
}

uint32_t set_transform_target(shk_instance* instance, int32_t handle, const double m[12], double weight,
                              shk_error* error) {
  if (instance == nullptr || m == nullptr)
    return fail(shellik::ErrorCode::kInvalidArgument, "shk_instance_set_transform_target: null argument", error);
  shellik::HandleTarget t;
  t.handle = handle;
  t.kind = shellik::HandleTarget::Kind::kTransform;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) t.transform(r, c) = m[4 * r + c];
  t.weight = weight;
  return report(instance->instance->set_targets(std::span(&t, 1)), error);
}

}  // namespace

uint32_t shk_instance_set_point_target(shk_instance* instance, int32_t handle, const double xyz[3], shk_error* error) {
  return set_point_target(instance, handle, xyz, shellik::HandleTarget::kHard, error);
}

uint32_t shk_instance_set_transform_target(shk_instance* instance, int32_t handle, const double m[12],
                                           shk_error* error) {
  return set_transform_target(instance, handle, m, shellik::HandleTarget::kHard, error);
}

uint32_t shk_instance_set_root_transform(shk_instance* instance, const double m[12], shk_error* error) {
  if (instance == nullptr || m == nullptr)
    return fail(shellik::ErrorCode::kInvalidArgument, "shk_instance_set_root_transform: null argument", error);
  Eigen::Isometry3d root = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) root.matrix()(r, c) = m[4 * r + c];
  return report(instance->instance->set_root_transform(root), error);
}

uint32_t shk_instance_set_soft_point_target(shk_instance* instance, int32_t handle, const double xyz[3],
                                            double weight, shk_error* error) {
  return set_point_target(instance, handle, xyz, weight, error);
}

uint32_t shk_instance_set_soft_transform_target(shk_instance* instance, int32_t handle, const double m[12],
                                                double weight, shk_error* error) {
  return set_transform_target(instance, handle, m, weight, error);
}


namespace {

uint32_t validate_crowd(const shk_crowd_member* members, size_t count, const shellik::SolveSettings& settings,
                        shk_error* error) {
  if (members == nullptr && count > 0)
    return fail(shellik::ErrorCode::kInvalidArgument, "shk_crowd_validate: null argument", error);
  if (count == 0 || count > shellik::CrowdJob::kMaxMembers)
    return fail(shellik::ErrorCode::kInvalidArgument, "shk_crowd_validate: count must be 1 to 1024", error);
  // CrowdJob::validate's checks over the C array (no C++ copy of it, no
  // allocation): each member against the first, then every pair.
  const shellik::CrowdMember first = to_member(members[0]);
  for (size_t m = 0; m < count; ++m) {
    if (shellik::Status s = shellik::CrowdJob::validate_member(to_member(members[m]), m, first, settings); !s.ok()) {
      char message[256];
      std::snprintf(message, sizeof message, "shk_crowd_validate: member %zu: %.200s", m, s.message());
      return fail(s.code(), message, error);
    }
    for (size_t o = 0; o < m; ++o)
      if (members[o].instance == members[m].instance)
        return fail(shellik::ErrorCode::kInvalidArgument, "shk_crowd_validate: two members share one instance", error);
  }
  return 0;
}

uint32_t run_crowd_range(shk_crowd_member* members, size_t count, size_t begin, size_t end,
                         const shellik::SolveSettings& settings, uint64_t frame, shk_error* error) {
  if (members == nullptr || begin > end || end > count)
    return fail(shellik::ErrorCode::kInvalidArgument, "shk_crowd_run_range: null members or a range outside them",
                error);
  uint32_t first_failure = 0;
  for (size_t m = begin; m < end; ++m) {
    // One member's range of a one-member job: what CrowdJob::run_range does
    // for it (shk_crowd_validate has checked the crowd once this frame).
    shellik::CrowdMember member = to_member(members[m]);
    shellik::CrowdJob one;
    one.members = std::span(&member, 1);
    // A one-member job is member 0 of its own: its place in the crowd
    // staggers its shadow as CrowdJob's members are.
    one.settings = shellik::CrowdJob::member_settings(settings, m);
    one.frame = frame;
    shellik::Status s = shellik::Status::ok_status();
    const uint32_t code = guarded("shk_crowd_run_range: out of memory", error, [&] {
      s = one.run_range(0);
      return 0u;
    });
    members[m].solved = member.solved ? 1 : 0;
    if (member.solved) to_c_result(member.result, &members[m].result);
    members[m].status = code != 0 ? code : static_cast<uint32_t>(s.code());
    if (members[m].status != 0 && first_failure == 0) {
      first_failure = members[m].status;
      if (code == 0) {  // the member's own reason, under its index in the caller's array
        char message[256];
        std::snprintf(message, sizeof message, "shk_crowd_run_range: member %zu: %.200s", m,
                      member.result.status.message());
        fail(s.code(), message, error);
      }
    }
  }
  return first_failure;
}

}  // namespace

uint32_t shk_crowd_validate(const shk_crowd_member* members, size_t count, int32_t max_iterations, shk_error* error) {
  return validate_crowd(members, count, crowd_settings(max_iterations, nullptr), error);
}
uint32_t shk_crowd_validate_dynamic(const shk_crowd_member* members, size_t count, int32_t max_iterations,
                                    const shk_dynamics* dynamics, shk_error* error) {
  return validate_crowd(members, count, crowd_settings(max_iterations, dynamics), error);
}
uint32_t shk_crowd_run_range(shk_crowd_member* members, size_t count, size_t begin, size_t end,
                             int32_t max_iterations, uint64_t frame, shk_error* error) {
  return run_crowd_range(members, count, begin, end, crowd_settings(max_iterations, nullptr), frame, error);
}
uint32_t shk_crowd_run_range_dynamic(shk_crowd_member* members, size_t count, size_t begin, size_t end,
                                     int32_t max_iterations, const shk_dynamics* dynamics, uint64_t frame,
                                     shk_error* error) {
  return run_crowd_range(members, count, begin, end, crowd_settings(max_iterations, dynamics), frame, error);
}

namespace {

uint32_t solve_frame(shk_instance* instance, int32_t max_iterations, const double* alpha, size_t alpha_count,
                     const shk_dynamics* dynamics, shellik::SolveResult* r, shk_error* error) {
  if (instance == nullptr || (alpha == nullptr && alpha_count > 0))
    return fail(shellik::ErrorCode::kInvalidArgument, "shk_instance_solve: null argument", error);
  shellik::SolveSettings settings;
  settings.max_iterations = max_iterations;
  if (dynamics != nullptr) settings.dynamics = to_dynamics(*dynamics);
  if (uint32_t code = guarded("shk_instance_solve: out of memory", error, [&] {
        *r = instance->instance->solve(settings, std::span(alpha, alpha == nullptr ? 0 : alpha_count));
        return 0u;
      });
      code != 0)
    return code;
  return report(r->status, error);
}

}  // namespace

uint32_t shk_instance_solve_frame(shk_instance* instance, int32_t max_iterations, const double* alpha,
                                  size_t alpha_count, shk_frame_result* result, shk_error* error) {
  shellik::SolveResult r;
  const uint32_t code = solve_frame(instance, max_iterations, alpha, alpha_count, nullptr, &r, error);
  if (result != nullptr && instance != nullptr) to_c_result(r, result);
  return code;
}

uint32_t shk_instance_solve_frame_dynamic(shk_instance* instance, int32_t max_iterations, const double* alpha,
                                          size_t alpha_count, const shk_dynamics* dynamics,
                                          shk_dynamic_frame_result* result, shk_error* error) {
  shellik::SolveResult r;
  const uint32_t code = solve_frame(instance, max_iterations, alpha, alpha_count, dynamics, &r, error);
  if (result != nullptr && instance != nullptr) {
    to_c_result(r, &result->frame);
    result->inertia_energy = r.inertia_energy;
    result->teleported = r.teleported ? 1 : 0;
  }
  return code;
}

uint32_t shk_instance_coarse_vertex_count(const shk_instance* instance) {
  return instance == nullptr ? 0u : static_cast<uint32_t>(instance->instance->coarse_positions().size());
}

uint32_t shk_instance_velocities(const shk_instance* instance, double* xyz, size_t count, shk_error* error) {
  if (instance == nullptr || (xyz == nullptr && count > 0))
    return fail(shellik::ErrorCode::kInvalidArgument, "shk_instance_velocities: null argument", error);
  const auto v = instance->instance->velocities();
  if (count != v.size()) {
    char message[128];
    std::snprintf(message, sizeof message, "shk_instance_velocities: count %zu, the level has %zu vertices", count,
                  v.size());
    return fail(shellik::ErrorCode::kInvalidArgument, message, error);
  }
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int a = 0; a < 3; ++a) xyz[3 * i + static_cast<std::size_t>(a)] = v[i][a];
  return 0;
}

uint32_t shk_instance_solve(shk_instance* instance, int32_t max_iterations, const double* alpha, size_t alpha_count,
                            shk_solve_result* result, shk_error* error) {
  shk_frame_result frame{};
  const uint32_t code = shk_instance_solve_frame(instance, max_iterations, alpha, alpha_count, &frame, error);
  if (result != nullptr && instance != nullptr) {
    result->converged = frame.converged;
    result->iterations = frame.iterations;
    result->energy = frame.energy;
    result->max_handle_error = frame.max_handle_error;
    result->solve_ms = frame.solve_ms;
  }
  return code;
}

uint32_t shk_instance_upsample(const shk_instance* instance, float* positions, float* normals, size_t count,
                               shk_error* error) {
  if (instance == nullptr || positions == nullptr)
    return fail(shellik::ErrorCode::kInvalidArgument, "shk_instance_upsample: null argument", error);
  const std::span p(reinterpret_cast<shellik::Float3*>(positions), count);
  const std::span n(reinterpret_cast<shellik::Float3*>(normals), normals == nullptr ? 0 : count);
  return report(instance->instance->upsample(p, n), error);
}

uint32_t shk_instance_prepare_upsample(const shk_instance* instance, shk_error* error) {
  if (instance == nullptr)
    return fail(shellik::ErrorCode::kInvalidArgument, "shk_instance_prepare_upsample: null argument", error);
  return report(instance->instance->prepare_upsample(), error);
}

uint32_t shk_instance_upsample_positions(const shk_instance* instance, uint32_t begin, uint32_t end, float* positions,
                                         size_t count, shk_error* error) {
  if (instance == nullptr || positions == nullptr)
    return fail(shellik::ErrorCode::kInvalidArgument, "shk_instance_upsample_positions: null argument", error);
  const std::span p(reinterpret_cast<shellik::Float3*>(positions), count);
  return report(instance->instance->upsample_positions_job(begin, end, p).run(), error);
}

uint32_t shk_instance_upsample_normals(const shk_instance* instance, uint32_t begin, uint32_t end,
                                       const float* positions, float* normals, size_t count, shk_error* error) {
  // `positions` is not read (the instance keeps its own copy): it may be
  // NULL, and may be a write-only mapping.
  (void)positions;
  if (instance == nullptr || normals == nullptr)
    return fail(shellik::ErrorCode::kInvalidArgument, "shk_instance_upsample_normals: null argument", error);
  const std::span n(reinterpret_cast<shellik::Float3*>(normals), count);
  return report(instance->instance->upsample_normals_job(begin, end, n).run(), error);
}

const double* shk_instance_alpha(const shk_instance* instance) {
  return instance ? instance->instance->alpha().data() : nullptr;
}

uint32_t shk_instance_region_count(const shk_instance* instance) {
  return instance == nullptr ? 0u : static_cast<uint32_t>(instance->instance->region_count());
}

uint32_t shk_instance_region_alpha(const shk_instance* instance, double* out, size_t count, shk_error* error) {
  if (instance == nullptr || (out == nullptr && count > 0))
    return fail(shellik::ErrorCode::kInvalidArgument, "shk_instance_region_alpha: null argument", error);
  const auto weights = instance->instance->region_alpha();
  if (count != weights.size())
    return report(shellik::Status::error(
                      shellik::ErrorCode::kInvalidArgument,
                      "shk_instance_region_alpha: room for %zu weights; the instance has %zu (%d regions x %zu examples)",
                      count, weights.size(), instance->instance->region_count(),
                      weights.size() / static_cast<std::size_t>(std::max(1, instance->instance->region_count()))),
                  error);
  std::copy(weights.begin(), weights.end(), out);
  return report(shellik::Status::ok_status(), error);
}

void shk_instance_reset(shk_instance* instance) {
  if (instance != nullptr) instance->instance->reset();
}

uint32_t shk_instance_start_from(shk_instance* instance, const shk_instance* coarser, shk_error* error) {
  if (instance == nullptr || coarser == nullptr)
    return fail(shellik::ErrorCode::kInvalidArgument, "shk_instance_start_from: null argument", error);
  return report(instance->instance->start_from(*coarser->instance), error);
}

}  // extern "C"

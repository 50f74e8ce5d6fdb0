#include "shellik/baker/bake.h"

#include "shellik/rigid_fit.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <set>

#include "bake_output.h"
#include "regions.h"
#include "shellik/asset_schema.h"
#include "shellik/baker/binding.h"
#include "shellik/baker/decimate.h"
#include "shellik/baker/glue.h"
#include "shellik/baker/manifold_shell.h"
#include "shellik/baker/weld.h"
#include "shellik/frames.h"
#include "shellik/shell_model.h"
#include "shellik/upsample.h"

namespace shellik::baker {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

const std::vector<float>* find_attribute(const BakeExtras& extras, const std::string& name) {
  for (const auto& [n, values] : extras.vertex_attributes)
    if (n == name) return &values;
  return nullptr;
}

// The render vertices of one handle, by whichever source it names.
Status resolve_handle(const HandleSpec& spec, const PoseSet& render, const WeldedMesh& welded, const BakeExtras& extras,
                      std::vector<std::int32_t>* out) {
  const auto n = static_cast<std::int32_t>(render.rest.size());
  out->clear();
  if (!spec.vertices.empty()) {
    for (std::int32_t v : spec.vertices) {
      if (v < 0 || v >= n)
        return Status::error(ErrorCode::kIndexOutOfRange, "handle '%s': vertex %d is not one of the %d render vertices",
                             spec.name.c_str(), v, n);
      out->push_back(v);
    }
  } else if (!spec.node.empty()) {
    const Vec3* where = nullptr;
    for (const auto& [name, p] : extras.node_positions)
      if (name == spec.node) where = &p;
    if (where == nullptr)
      return Status::error(ErrorCode::kInvalidArgument, "handle '%s': the file has no node named '%s'", spec.name.c_str(),
                           spec.node.c_str());
    // The nearest distinct surface points: counted on the welded shell, so
    // seam copies of one point do not use up the count.
    const auto ns = static_cast<std::int32_t>(welded.shell.rest.size());
    if (spec.node_vertex_count < 1 || spec.node_vertex_count > ns)
      return Status::error(ErrorCode::kInvalidArgument, "handle '%s': node_vertex_count %d must lie in 1..%d",
                           spec.name.c_str(), spec.node_vertex_count, ns);
    std::vector<std::pair<double, std::int32_t>> by_distance;
    for (std::int32_t v = 0; v < ns; ++v)
      by_distance.emplace_back((welded.shell.rest[static_cast<std::size_t>(v)] - *where).squaredNorm(), v);
    std::partial_sort(by_distance.begin(), by_distance.begin() + spec.node_vertex_count, by_distance.end());
    for (std::int32_t i = 0; i < spec.node_vertex_count; ++i)
      out->push_back(static_cast<std::int32_t>(
          welded.shell_to_render[static_cast<std::size_t>(by_distance[static_cast<std::size_t>(i)].second)]));
  } else if (!spec.attribute.empty()) {
    const std::vector<float>* values = find_attribute(extras, spec.attribute);
    if (values == nullptr)
      return Status::error(ErrorCode::kInvalidArgument, "handle '%s': the mesh has no vertex attribute '%s'",
                           spec.name.c_str(), spec.attribute.c_str());
    for (std::int32_t v = 0; v < n; ++v)
      if ((*values)[static_cast<std::size_t>(v)] > 0.5f) out->push_back(v);
  }
  if (out->empty())
    return Status::error(ErrorCode::kInvalidArgument, "handle '%s' has no vertices (give vertices, a node or an attribute)",
                         spec.name.c_str());
  return Status::ok_status();
}

std::vector<std::int32_t> default_levels(std::int32_t shell_vertices) {
  if (shell_vertices > 1500) return {500, 150};
  if (shell_vertices > 300) return {150};
  return {shell_vertices};
}

// Detail offsets of every example (DESIGN.md §6): what the binding misses of
// example i at its own coarse pose, in the blended frame of each vertex.
void compute_detail(const UpsampleData& data, const ShellModel& coarse, const PoseSet& coarse_poses,
                    const PoseSet& shell, std::span<const std::uint32_t> ring_offsets,
                    std::span<const std::uint32_t> ring_vertices, std::vector<Float4>* detail, double* max_detail) {
  const std::size_t ns = data.shell_vertex_count, k = data.example_count;
  detail->assign(ns * k, Float4{});
  std::vector<CoarseFrame> frames(coarse.vertex_count());
  std::vector<Float3> scratch(ns), render(data.render_vertex_count);
  const std::vector<float> zero(k, 0.0f);
  *max_detail = 0;
  for (std::size_t i = 0; i < k; ++i) {
    reset_frames(coarse.rest_positions(), frames);
    FrameFitJob fit;
    fit.rest = coarse.rest_positions();
    fit.ring_offsets = ring_offsets;
    fit.ring_vertices = ring_vertices;
    fit.deformed = coarse_poses.examples[i];
    fit.frames = frames;
    fit.max_iterations = 16;
    fit.cold_start = true;  // as an Instance's first frame does
    (void)fit.run();
    UpsampleJob skin;
    skin.data = &data;
    skin.frames = frames;
    skin.alpha = zero;
    skin.shell_scratch = scratch;
    skin.positions = render;
    (void)skin.run();
    for (std::size_t v = 0; v < ns; ++v) {
      float q[4];
      blended_rotation(data, frames, static_cast<std::uint32_t>(v), q);
      const Vec3& x = shell.examples[i][v];
      const float rx = static_cast<float>(x.x()) - scratch[v].x, ry = static_cast<float>(x.y()) - scratch[v].y,
                  rz = static_cast<float>(x.z()) - scratch[v].z;
      // Rotate by the inverse (conjugate) quaternion: into the local frame.
      const Eigen::Quaternionf local(q[3], -q[0], -q[1], -q[2]);
      const Eigen::Vector3f d = local * Eigen::Vector3f(rx, ry, rz);
      (*detail)[i * ns + v] = {d.x(), d.y(), d.z(), 0.0f};
      *max_detail = std::max(*max_detail, static_cast<double>(d.norm()));
    }
  }
}

// Shell vertices (all present on the level) as the level's vertex indices;
// `level_shell_vertex` maps a level vertex to its shell vertex.
std::vector<std::int32_t> in_level(const std::vector<std::int32_t>& level_shell_vertex, std::int32_t shell_count,
                                   const std::vector<std::int32_t>& shell_vertices) {
  std::vector<std::int32_t> shell_to_level(static_cast<std::size_t>(shell_count), -1);
  for (std::size_t c = 0; c < level_shell_vertex.size(); ++c)
    shell_to_level[static_cast<std::size_t>(level_shell_vertex[c])] = static_cast<std::int32_t>(c);
  std::vector<std::int32_t> out;
  for (const std::int32_t v : shell_vertices) out.push_back(shell_to_level[static_cast<std::size_t>(v)]);
  return out;
}

}  // namespace

void register_examples_to_rest(PoseSet* poses) {
  for (auto& example : poses->examples) {
    if (example.size() != poses->rest.size()) continue;  // bake() reports the mismatch
    const Eigen::Isometry3d t = best_rigid_motion(example, poses->rest);
    for (Vec3& p : example) p = t * p;
  }
}

// PoseSet::parts' rules (the asset's too, asset.cpp checks them at open): in
// order, tiling vertices and triangles, each part's triangles on its own
// vertices.
static Status check_render_parts(const PoseSet& mesh) {
  std::size_t vertex = 0, triangle = 0;
  for (std::size_t p = 0; p < mesh.parts.size(); ++p) {
    const RenderPart& part = mesh.parts[p];
    if (part.first_vertex != vertex || part.first_triangle != triangle || part.vertex_count == 0 ||
        part.triangle_count == 0 || part.vertex_count > mesh.rest.size() - vertex ||
        part.triangle_count > mesh.triangles.size() - triangle)
      return Status::error(ErrorCode::kInvalidArgument,
                           "bake: render part %zu '%s' (vertices %u+%u, triangles %u+%u) does not start at vertex %zu, "
                           "triangle %zu, is empty, or runs past the mesh's %zu vertices / %zu triangles",
                           p, part.name.c_str(), part.first_vertex, part.vertex_count, part.first_triangle,
                           part.triangle_count, vertex, triangle, mesh.rest.size(), mesh.triangles.size());
    for (std::size_t t = part.first_triangle; t < std::size_t{part.first_triangle} + part.triangle_count; ++t)
      for (const std::int32_t v : mesh.triangles[t])
        if (v < static_cast<std::int64_t>(part.first_vertex) ||
            v >= static_cast<std::int64_t>(part.first_vertex) + part.vertex_count)
          return Status::error(ErrorCode::kInvalidArgument, "bake: triangle %zu of render part %zu '%s' uses vertex %d, "
                               "outside the part", t, p, part.name.c_str(), v);
    vertex += part.vertex_count;
    triangle += part.triangle_count;
  }
  if (!mesh.parts.empty() && (vertex != mesh.rest.size() || triangle != mesh.triangles.size()))
    return Status::error(ErrorCode::kInvalidArgument, "bake: the render parts cover %zu of %zu vertices and %zu of %zu triangles",
                         vertex, mesh.rest.size(), triangle, mesh.triangles.size());
  return Status::ok_status();
}

namespace {

// ---- The bake's stages, in the order bake() runs them. Each returns a
// Status naming what it refused; what they share is the BakeOutput being
// filled, the BakeReport, and the welded shell.

Status check_description(const BakeDescription& description) {
  if (RegionMethod method; description.regions < 1 || description.regions > ShellModel::kMaxRegions ||
                           !parse_region_method(description.region_method, &method) ||
                           description.region_blend_rings < -1 || description.region_blend_rings > 16)
    return Status::error(ErrorCode::kInvalidArgument,
                         "bake: regions %d with method '%s' and %d blend rings; 1 to %d regions, method 'motion' "
                         "or 'rest', -1 (from the level's size) to 16 rings",
                         description.regions, description.region_method.c_str(), description.region_blend_rings,
                         ShellModel::kMaxRegions);
  if (!std::isfinite(description.glue_stiffness) || !(description.glue_stiffness > 0))
    return Status::error(ErrorCode::kInvalidArgument, "bake: glue_stiffness %g must be > 0", description.glue_stiffness);
  if (!std::isfinite(description.bend_drop_margin) || description.bend_drop_margin < 0 ||
      description.bend_drop_margin >= 3.14159)
    return Status::error(ErrorCode::kInvalidArgument, "bake: bend_drop_margin %g must lie in [0, pi)",
                         description.bend_drop_margin);
  return Status::ok_status();
}

// Stage 1, the examples: names, exclusions, sizes; the render mesh's parts
// and the painted attributes checked against it.
Status take_examples(const PoseSet& render_in, const BakeExtras& extras, const BakeDescription& description,
                     PoseSet* render) {
  render->rest = render_in.rest;
  render->triangles = render_in.triangles;
  std::set<std::string> excluded(description.exclude_examples.begin(), description.exclude_examples.end());
  for (std::size_t i = 0; i < render_in.examples.size(); ++i) {
    std::string name = i < render_in.names.size() && !render_in.names[i].empty() ? render_in.names[i]
                                                                                  : "example_" + std::to_string(i);
    if (render_in.examples[i].size() != render_in.rest.size())
      return Status::error(ErrorCode::kConnectivityMismatch, "example '%s' has %zu vertices, the base mesh %zu",
                           name.c_str(), render_in.examples[i].size(), render_in.rest.size());
    if (excluded.erase(name)) continue;
    render->examples.push_back(render_in.examples[i]);
    render->names.push_back(name);
  }
  if (!excluded.empty())
    return Status::error(ErrorCode::kInvalidArgument, "bake: no example named '%s' to exclude", excluded.begin()->c_str());
  if (description.register_examples) register_examples_to_rest(render);
  if (render->examples.size() > asset::kMaxExamples)
    return Status::error(ErrorCode::kInvalidArgument, "bake: %zu examples; an asset holds at most %u",
                         render->examples.size(), asset::kMaxExamples);
  if (render->rest.empty() || render->triangles.empty())
    return Status::error(ErrorCode::kEmptyMesh, "bake: the mesh has no vertices or no triangles");
  if (Status s = check_render_parts(render_in); !s.ok()) return s;
  render->parts = render_in.parts;
  for (const auto& [name, values] : extras.vertex_attributes)
    if (values.size() != render->rest.size())
      return Status::error(ErrorCode::kInvalidArgument, "bake: attribute '%s' has %zu values for %zu vertices",
                           name.c_str(), values.size(), render->rest.size());
  return Status::ok_status();
}

// Stage 2, the shell: seams welded, non-manifold edges and vertices split
// (the render mesh keeps them; glue ties the copies back at every level),
// and every shell check made up front, so that a message speaks of the
// mesh, not of a level.
Status make_shell(const PoseSet& render, const BakeDescription& description, WeldedMesh* welded,
                  std::vector<std::int32_t>* welded_vertex, ShellRepairReport* repair) {
  if (Status s = weld_bit_identical(render, welded); !s.ok()) return s;
  ManifoldReport manifold;
  if (Status s = make_manifold(render, welded, welded_vertex, &manifold); !s.ok())
    return Status::error(s.code(), "the mesh (after welding seams, %zu vertices) cannot be made a manifold shell: %s",
                         welded->shell.rest.size(), s.message());
  repair->cut_edges = manifold.cut_edges;
  repair->split_vertices = manifold.split_vertices;
  repair->added_vertices = manifold.added_vertices;
  ShellModel check;
  if (Status s = ShellModel::build(welded->shell, &check, description.bend_drop_margin); !s.ok())
    return Status::error(s.code(), "the mesh (after welding seams%s, %zu vertices) is not a usable shell: %s",
                         manifold.added_vertices > 0 ? " and splitting non-manifold edges" : "",
                         welded->shell.rest.size(), s.message());
  return Status::ok_status();
}

// A painted attribute on every shell vertex (its render vertex's value),
// each value accepted by `ok` or refused naming `what` and `range`.
template <class Ok>
Status paint(const BakeExtras& extras, const std::string& attribute, const WeldedMesh& welded, const char* what,
             const char* range, Ok ok, std::vector<float>* out) {
  const std::vector<float>* values = find_attribute(extras, attribute);
  if (values == nullptr)
    return Status::error(ErrorCode::kInvalidArgument, "bake: the mesh has no vertex attribute '%s' for the %s",
                         attribute.c_str(), what);
  out->resize(welded.shell.rest.size());
  for (std::size_t v = 0; v < out->size(); ++v) {
    const float value = (*values)[welded.shell_to_render[v]];
    if (!ok(value))
      return Status::error(ErrorCode::kInvalidArgument, "bake: %s '%s' of vertex %u is %g; it must be %s", what,
                           attribute.c_str(), welded.shell_to_render[v], static_cast<double>(value), range);
    (*out)[v] = value;
  }
  return Status::ok_status();
}

// Stage 3, the painted attributes per shell vertex: the stiffness (> 0) and
// the dynamic mode's inertia (in [0, 1]).
Status paint_shell(const BakeExtras& extras, const BakeDescription& description, const WeldedMesh& welded,
                   std::vector<double>* stiffness, std::vector<float>* inertia) {
  if (!description.stiffness_attribute.empty()) {
    std::vector<float> painted;
    if (Status s = paint(extras, description.stiffness_attribute, welded, "stiffness", "> 0",
                         [](float v) { return std::isfinite(v) && v > 0.0f; }, &painted);
        !s.ok())
      return s;
    stiffness->assign(painted.begin(), painted.end());
  }
  if (!description.inertia_attribute.empty())
    return paint(extras, description.inertia_attribute, welded, "inertia", "in [0, 1]",
                 [](float v) { return v >= 0.0f && v <= 1.0f; }, inertia);
  return Status::ok_status();
}

// Stage 4, the handles as sorted unique shell vertices; `locked`: every
// handle vertex, which decimation keeps on every level.
Status resolve_handles(const BakeDescription& description, const PoseSet& render, const WeldedMesh& welded,
                       const BakeExtras& extras, std::vector<BakeOutput::Handle>* handles,
                       std::vector<std::int32_t>* locked) {
  std::set<std::string> handle_names;
  for (const HandleSpec& spec : description.handles) {
    if (spec.name.empty()) return Status::error(ErrorCode::kInvalidArgument, "bake: a handle has no name");
    if (!handle_names.insert(spec.name).second)
      return Status::error(ErrorCode::kInvalidArgument, "bake: two handles are named '%s'", spec.name.c_str());
    std::vector<std::int32_t> render_vertices;
    if (Status s = resolve_handle(spec, render, welded, extras, &render_vertices); !s.ok()) return s;
    std::set<std::uint32_t> shell_vertices;
    for (std::int32_t v : render_vertices) shell_vertices.insert(welded.render_to_shell[static_cast<std::size_t>(v)]);
    handles->push_back({spec.name, {shell_vertices.begin(), shell_vertices.end()}, spec.frozen});
  }
  // A vertex cannot be both held at rest and driven.
  std::set<std::uint32_t> frozen_vertices;
  for (const auto& h : *handles)
    if (h.frozen) frozen_vertices.insert(h.shell_vertices.begin(), h.shell_vertices.end());
  for (const auto& h : *handles)
    if (!h.frozen)
      for (std::uint32_t v : h.shell_vertices)
        if (frozen_vertices.count(v))
          return Status::error(ErrorCode::kInvalidArgument,
                               "bake: handle '%s' shares vertex %u with a frozen handle (a vertex cannot be both "
                               "held at rest and driven)",
                               h.name.c_str(), welded.shell_to_render[v]);
  for (const auto& h : *handles)
    for (std::uint32_t v : h.shell_vertices) locked->push_back(static_cast<std::int32_t>(v));
  std::sort(locked->begin(), locked->end());
  locked->erase(std::unique(locked->begin(), locked->end()), locked->end());
  return Status::ok_status();
}

// Stage 5, the level sizes, finest first, none above the shell's.
Status plan_levels(const BakeDescription& description, std::int32_t ns, std::vector<std::int32_t>* levels) {
  *levels = description.levels.empty() ? default_levels(ns) : description.levels;
  for (std::int32_t l : *levels)
    if (l < 4) return Status::error(ErrorCode::kInvalidArgument, "bake: level of %d vertices (at least 4)", l);
  if (levels->size() > 15)
    return Status::error(ErrorCode::kInvalidArgument, "bake: %zu levels (at most 15)", levels->size());
  std::sort(levels->begin(), levels->end(), std::greater<>());
  for (std::int32_t& l : *levels) l = std::min(l, ns);
  return Status::ok_status();
}

// What the levels' loop carries from one level to the next: the mesh of the
// level just made (decimated from the one before, so that coarse vertices
// stay a subset of every finer level's) and its vertices' shell vertices.
struct LevelCursor {
  PoseSet mesh;
  std::vector<std::int32_t> shell_vertex;
};

// What every level's stages read.
struct LevelInputs {
  const BakeDescription& description;
  const PoseSet& shell;
  const std::vector<std::int32_t>& welded_vertex;  // per shell vertex: its copy group (make_manifold)
  const std::vector<std::int32_t>& locked;         // handle vertices, as shell vertices
  const std::vector<double>& shell_stiffness;      // empty: uniform
  std::int32_t shell_vertex_count() const { return static_cast<std::int32_t>(shell.rest.size()); }
};

// Stage 6a: the cursor decimated to `target` vertices (or kept, when the
// mesh has no more).
Status decimate_level(const LevelInputs& in, std::int32_t target, LevelCursor* cursor, LevelReport* report) {
  if (static_cast<std::size_t>(target) >= cursor->mesh.rest.size()) {
    report->pose_error.assign(1 + in.shell.examples.size(), 0.0);
    return Status::ok_status();
  }
  const std::vector<std::int32_t> locked = in_level(cursor->shell_vertex, in.shell_vertex_count(), in.locked);
  DecimateOptions options;  // (its `locked` is a view)
  options.target_vertices = target;
  options.locked = locked;
  DecimatedMesh decimated;
  if (Status s = decimate(cursor->mesh, options, &decimated); !s.ok()) return s;
  std::vector<std::int32_t> next(decimated.fine_vertex.size());
  for (std::size_t c = 0; c < next.size(); ++c)
    next[c] = cursor->shell_vertex[static_cast<std::size_t>(decimated.fine_vertex[c])];
  cursor->shell_vertex = std::move(next);
  cursor->mesh = std::move(decimated.poses);
  report->pose_error = decimated.pose_error;
  return Status::ok_status();
}

// Stage 6b: the level's shell model: glue between split copies and parts,
// the per-edge and per-hinge tables, the regions.
Status build_level_model(const LevelInputs& in, const LevelCursor& cursor, BakeOutput::Level* level,
                         LevelReport* report) {
  GlueResult glue;
  std::vector<std::int32_t> copy_group;
  for (const std::int32_t v : cursor.shell_vertex) copy_group.push_back(in.welded_vertex[static_cast<std::size_t>(v)]);
  const std::vector<std::int32_t> held = in_level(cursor.shell_vertex, in.shell_vertex_count(), in.locked);
  if (Status s = build_glue(cursor.mesh.rest, cursor.mesh.triangles, copy_group, held, GlueOptions{}, &glue); !s.ok())
    return s;
  report->components = glue.components;
  report->glued_parts = glue.glued_parts;
  report->glue_edges = static_cast<std::int32_t>(glue.edges.size());
  report->copy_glue_edges = glue.copy_edges;
  level->shell_vertex.assign(cursor.shell_vertex.begin(), cursor.shell_vertex.end());
  std::vector<double> stiffness;
  for (std::int32_t v : cursor.shell_vertex)
    if (!in.shell_stiffness.empty()) stiffness.push_back(in.shell_stiffness[static_cast<std::size_t>(v)]);
  ShellModelDesc desc;
  desc.rest = cursor.mesh.rest;
  desc.triangles = cursor.mesh.triangles;
  desc.examples = cursor.mesh.examples;
  desc.vertex_stiffness = stiffness;
  desc.bend_drop_margin = in.description.bend_drop_margin;
  desc.glue_edges = glue.edges;
  desc.glue_stiffness = in.description.glue_stiffness;
  if (Status s = ShellModel::build(desc, &level->model); !s.ok()) return s;
  if (in.description.regions <= 1) return Status::ok_status();
  RegionOptions region_options;
  region_options.count = in.description.regions;
  region_options.blend_rings = in.description.region_blend_rings;
  parse_region_method(in.description.region_method, &region_options.method);  // checked in stage 1
  return assign_regions(region_options, &level->model);
}

// Stage 6c: the binding of the shell to the level: on the shell itself for
// the finest level; through the previous (finer) level otherwise, its
// bi-harmonic weights on that small mesh composed with its own binding.
Status bind_level(const LevelInputs& in, const LevelCursor& cursor, const BakeOutput::Level* finer,
                  BakeOutput::Level* level) {
  BindingOptions options;
  options.max_influences = in.description.max_influences;
  options.threads = in.description.threads;
  if (finer == nullptr)
    return compute_binding(in.shell.rest, in.shell.triangles, cursor.shell_vertex, options, &level->influences);
  std::vector<std::int32_t> finer_of_shell(static_cast<std::size_t>(in.shell_vertex_count()), -1);
  for (std::size_t c = 0; c < finer->shell_vertex.size(); ++c)
    finer_of_shell[finer->shell_vertex[c]] = static_cast<std::int32_t>(c);
  std::vector<std::int32_t> in_finer;
  for (std::int32_t v : cursor.shell_vertex) in_finer.push_back(finer_of_shell[static_cast<std::size_t>(v)]);
  std::vector<Influences> finer_to_this;
  if (Status s = compute_binding(finer->model.rest_positions(), finer->model.topology().triangles(), in_finer,
                                 options, &finer_to_this);
      !s.ok())
    return s;
  level->influences = compose_binding(finer->influences, finer_to_this, in.description.max_influences);
  return Status::ok_status();
}

// The level's counts in its report.
void count_level(const BakeOutput::Level& level, LevelReport* report) {
  report->vertices = level.model.vertex_count();
  report->triangles = static_cast<std::int32_t>(level.model.topology().triangles().size());
  report->edges = level.model.edge_count();
  report->bend_terms = static_cast<std::int32_t>(level.model.bend_edges().size());
  report->dropped_edges = level.model.dropped_bend_count();
  report->regions = level.model.region_count();
}

// Stage 7, the report's totals once the asset is written.
void finish_report(const PoseSet& render, const WeldedMesh& welded, const BakeOutput& output,
                   std::size_t asset_bytes, BakeReport* report) {
  report->render_vertices = static_cast<std::int32_t>(render.rest.size());
  report->render_triangles = static_cast<std::int32_t>(render.triangles.size());
  report->shell_vertices = static_cast<std::int32_t>(welded.shell.rest.size());
  report->shell_triangles = static_cast<std::int32_t>(welded.shell.triangles.size());
  report->examples = static_cast<std::int32_t>(render.examples.size());
  report->handles = static_cast<std::int32_t>(output.handles.size());
  report->welded_triangles_dropped = welded.dropped_triangles;
  ShellRepairReport& r = report->shell_repair;
  if (!report->levels.empty()) {
    r.components = report->levels.front().components;
    r.glued_parts = report->levels.front().glued_parts;
  }
  r.path = r.added_vertices > 0 ? "split" : "";
  bool glued = false;
  for (const LevelReport& l : report->levels) glued = glued || l.glue_edges > l.copy_glue_edges;
  if (glued) r.path += r.path.empty() ? "glued" : " + glued";
  if (r.path.empty()) r.path = "as given";
  report->example_names = render.names;
  report->render_parts = render.parts;
  report->asset_bytes = asset_bytes;
}

}  // namespace

// The bake, stage by stage (the stages above): examples, shell, paint,
// handles, levels (each decimated, modelled, bound and given its detail),
// then the asset. Each stage's time goes in the report.
Status bake(const PoseSet& render_in, const BakeExtras& extras, const BakeDescription& description,
            std::vector<std::byte>* asset_out, BakeReport* report_out, const ProgressFn& progress) {
  if (asset_out == nullptr) return Status::error(ErrorCode::kInvalidArgument, "bake: output is null");
  if (Status s = check_description(description); !s.ok()) return s;
  auto step = [&](const std::string& name) {
    if (progress) progress(name.c_str(), 0);
  };
  BakeReport report;
  BakeOutput output;
  const auto total_start = Clock::now();
  auto t = Clock::now();
  auto timed = [&](const std::string& name) { report.timings_ms.emplace_back(name, ms_since(t)); };

  PoseSet render;
  if (Status s = take_examples(render_in, extras, description, &render); !s.ok()) return s;
  step("weld");
  WeldedMesh welded;
  std::vector<std::int32_t> welded_vertex;
  if (Status s = make_shell(render, description, &welded, &welded_vertex, &report.shell_repair); !s.ok()) return s;
  timed("weld");
  std::vector<double> shell_stiffness;
  if (Status s = paint_shell(extras, description, welded, &shell_stiffness, &output.shell_inertia); !s.ok()) return s;
  std::vector<std::int32_t> locked;
  if (Status s = resolve_handles(description, render, welded, extras, &output.handles, &locked); !s.ok()) return s;
  const PoseSet& shell = welded.shell;
  std::vector<std::int32_t> levels;
  if (Status s = plan_levels(description, static_cast<std::int32_t>(shell.rest.size()), &levels); !s.ok()) return s;

  const LevelInputs in{description, shell, welded_vertex, locked, shell_stiffness};
  LevelCursor cursor{shell, {}};
  for (std::int32_t v = 0; v < in.shell_vertex_count(); ++v) cursor.shell_vertex.push_back(v);
  output.welded = &welded;
  output.welded_vertex = welded_vertex;
  for (std::size_t l = 0; l < levels.size(); ++l) {
    const std::string tag = "level " + std::to_string(l);
    auto failed = [&](const Status& s) { return Status::error(s.code(), "%s: %s", tag.c_str(), s.message()); };
    LevelReport level_report;
    level_report.requested_vertices = levels[l];
    BakeOutput::Level level;
    t = Clock::now();
    step("decimate " + tag);
    if (Status s = decimate_level(in, levels[l], &cursor, &level_report); !s.ok()) return failed(s);
    timed("decimate " + tag);
    step("shell tables " + tag);
    if (Status s = build_level_model(in, cursor, &level, &level_report); !s.ok()) return failed(s);
    timed("shell tables " + tag);
    step("binding " + tag);
    const BakeOutput::Level* finer = output.levels.empty() ? nullptr : &output.levels.back();
    if (Status s = bind_level(in, cursor, finer, &level); !s.ok()) return failed(s);
    timed("binding " + tag);
    step("detail " + tag);
    output.finish_level_geometry(&level);
    compute_detail(output.upsample_view(level), level.model, cursor.mesh, shell, level.ring_offsets,
                   level.ring_vertices, &level.detail, &level_report.max_detail);
    level_report.max_detail /= std::max(level.model.bbox_diagonal(), 1e-300);
    timed("detail " + tag);
    count_level(level, &level_report);
    report.levels.push_back(std::move(level_report));
    output.levels.push_back(std::move(level));
  }

  t = Clock::now();
  step("write");
  output.render = &render;
  output.bend_drop_margin = description.bend_drop_margin;
  if (Status s = output.write(asset_out, &report.section_bytes); !s.ok()) return s;
  timed("write");
  report.timings_ms.emplace_back("total", ms_since(total_start));
  finish_report(render, welded, output, asset_out->size(), &report);
  if (report_out != nullptr) *report_out = std::move(report);
  if (progress) progress("done", 1);
  return Status::ok_status();
}

}  // namespace shellik::baker

#include "shellik/asset.h"

#include "asset/asset_regions.h"

#include <algorithm>
#include <cmath>

#include "shellik/frames.h"
#include "shellik/allocator.h"

namespace shellik {
namespace {

using namespace shellik::asset;

template <class T>
Status section(const Container& c, std::uint32_t type, const char* what, std::span<const T>* out) {
  Status s = c.array(type, out);
  if (!s.ok()) return Status::error(ErrorCode::kCorruptAsset, "asset: %s: %s", what, s.message());
  return s;
}

template <class T>
Status sized_section(const Container& c, std::uint32_t type, const char* what, std::size_t count,
                     std::span<const T>* out) {
  if (Status s = section(c, type, what, out); !s.ok()) return s;
  if (out->size() != count)
    return Status::error(ErrorCode::kCorruptAsset, "asset: %s has %zu entries, expected %zu", what, out->size(), count);
  return Status::ok_status();
}

// Views a section of flat T as an array of U (U = 3 × T, same alignment).
template <class U, class T>
std::span<const U> regroup(std::span<const T> flat) {
  return {reinterpret_cast<const U*>(flat.data()), flat.size() * sizeof(T) / sizeof(U)};
}

bool finite4(const Float4& f) {
  return std::isfinite(f.x) && std::isfinite(f.y) && std::isfinite(f.z) && std::isfinite(f.w);
}

Status check_name(std::span<const char> strings, const NameRef& ref, const char* what, std::uint32_t index) {
  if (ref.offset > strings.size() || ref.length > strings.size() - ref.offset || ref.length == 0)
    return Status::error(ErrorCode::kCorruptAsset, "asset: the name of %s %u lies outside the string table", what, index);
  return Status::ok_status();
}

// The parts tile the render vertices and triangles in order, and each part's
// triangles stay within its vertices (so that an engine can draw a part from
// its own vertex range alone).
Status check_render_parts(std::span<const RenderPartRecord> parts, std::span<const char> strings,
                          std::span<const std::uint32_t> triangles, std::size_t render_vertices) {
  if (parts.empty()) return Status::error(ErrorCode::kCorruptAsset, "asset: the render parts section is empty");
  std::size_t next_vertex = 0, next_triangle = 0;
  const std::size_t triangle_count = triangles.size() / 3;
  for (std::size_t p = 0; p < parts.size(); ++p) {
    const RenderPartRecord& r = parts[p];
    if (Status s = check_name(strings, r.name, "render part", static_cast<std::uint32_t>(p)); !s.ok()) return s;
    if (r.first_vertex != next_vertex || r.vertex_count == 0 || r.vertex_count > render_vertices - next_vertex ||
        r.first_triangle != next_triangle || r.triangle_count == 0 || r.triangle_count > triangle_count - next_triangle)
      return Status::error(ErrorCode::kCorruptAsset,
                           "asset: render part %zu (vertices %u+%u, triangles %u+%u) is empty, does not start where "
                           "the part before it ends (vertex %zu, triangle %zu) or runs past %zu vertices / %zu triangles",
                           p, r.first_vertex, r.vertex_count, r.first_triangle, r.triangle_count, next_vertex,
                           next_triangle, render_vertices, triangle_count);
    for (std::size_t i = 3 * std::size_t{r.first_triangle}; i < 3 * (std::size_t{r.first_triangle} + r.triangle_count); ++i)
      if (triangles[i] < r.first_vertex || triangles[i] - r.first_vertex >= r.vertex_count)
        return Status::error(ErrorCode::kCorruptAsset, "asset: render triangle %zu of part %zu uses vertex %u, outside the part",
                             i / 3, p, triangles[i]);
    next_vertex += r.vertex_count;
    next_triangle += r.triangle_count;
  }
  if (next_vertex != render_vertices || next_triangle != triangle_count)
    return Status::error(ErrorCode::kCorruptAsset, "asset: the render parts cover %zu of %zu vertices and %zu of %zu triangles",
                         next_vertex, render_vertices, next_triangle, triangle_count);
  return Status::ok_status();
}

struct LevelViews {
  std::span<const LevelInfo> info;
  std::span<const double> rest, example_positions, rest_length, stretch_weight, length_delta, rest_angle, bend_weight,
      angle_delta;
  std::span<const std::int32_t> triangles, bend_edges, dropped, elimination_order, glue_edges;
  std::span<const std::uint32_t> shell_vertex, handle_vertices;
  std::span<const Float4> coarse_rest, detail;
  std::span<const Influences> influences;
  std::span<const float> inertia;
};

}  // namespace

Status Asset::open(std::span<const std::byte> blob, Asset* out) {
  // The installed Allocator may run dry (allocator.h): a clean error, with
  // what was allocated so far freed on the way out.
  try {
    return open_checked(blob, out);
  } catch (const std::bad_alloc&) {
    return Status::error(ErrorCode::kOutOfMemory, "asset: out of memory (the allocator returned no block)");
  }
}

Status Asset::open_checked(std::span<const std::byte> blob, Asset* out) {
  if (out == nullptr) return Status::error(ErrorCode::kInvalidArgument, "asset: output is null");
  Asset a;
  if (Status s = Container::open(blob, &a.container_); !s.ok()) return s;
  const Container& c = a.container_;

  std::span<const AssetInfo> info;
  if (Status s = sized_section(c, kInfoSection, "info", 1, &info); !s.ok()) return s;
  a.info_ = info[0];
  const AssetInfo& I = a.info_;
  if (I.render_vertex_count == 0 || I.shell_vertex_count == 0 || I.render_triangle_count == 0 ||
      // A split non-manifold mesh has more shell vertices than render ones,
      // but every shell vertex is a corner of a shell triangle.
      I.shell_triangle_count == 0 || I.shell_vertex_count > 3ull * I.shell_triangle_count)
    return Status::error(ErrorCode::kCorruptAsset, "asset: implausible counts (render %u vertices / %u triangles, shell %u / %u)",
                         I.render_vertex_count, I.render_triangle_count, I.shell_vertex_count, I.shell_triangle_count);
  if (I.level_count == 0 || I.level_count > kMaxLevels)
    return Status::error(ErrorCode::kCorruptAsset, "asset: %u levels (1..%u allowed)", I.level_count, kMaxLevels);
  if (!std::isfinite(I.bbox_diagonal) || !(I.bbox_diagonal > 0.0) || !std::isfinite(I.bend_drop_margin))
    return Status::error(ErrorCode::kCorruptAsset, "asset: bounding-box diagonal or margin not finite and positive");
  if (I.example_count > kMaxExamples)
    return Status::error(ErrorCode::kCorruptAsset, "asset: %u examples (at most %u: the solver's α border is dense)",
                         I.example_count, kMaxExamples);
  const std::size_t ns = I.shell_vertex_count, nr = I.render_vertex_count, k = I.example_count;

  if (Status s = section(c, kStringsSection, "string table", &a.strings_); !s.ok()) return s;
  if (c.find(kWriterSection).element_size != 0) {  // optional
    if (Status s = section(c, kWriterSection, "writer", &a.writer_); !s.ok()) return s;
    if (a.writer_.size() > kMaxWriterLength)
      return Status::error(ErrorCode::kCorruptAsset, "asset: writer field of %zu bytes (at most %u)", a.writer_.size(),
                           kMaxWriterLength);
    for (char ch : a.writer_)
      if (ch < 0x20 || ch > 0x7e) return Status::error(ErrorCode::kCorruptAsset, "asset: writer field not printable ASCII");
  }
  if (Status s = sized_section(c, kExampleNamesSection, "example names", k, &a.example_names_); !s.ok()) return s;
  for (std::uint32_t i = 0; i < k; ++i)
    if (Status s = check_name(a.strings_, a.example_names_[i], "example", i); !s.ok()) return s;
  if (Status s = sized_section(c, kHandlesSection, "handles", I.handle_count, &a.handles_); !s.ok()) return s;
  if (Status s = section(c, kHandleVerticesSection, "handle vertices", &a.handle_vertices_); !s.ok()) return s;
  for (std::uint32_t h = 0; h < I.handle_count; ++h) {
    const HandleRecord& r = a.handles_[h];
    if (Status s = check_name(a.strings_, r.name, "handle", h); !s.ok()) return s;
    if (r.vertex_count == 0 || r.first_vertex > a.handle_vertices_.size() ||
        r.vertex_count > a.handle_vertices_.size() - r.first_vertex || r.kind > 1)
      return Status::error(ErrorCode::kCorruptAsset, "asset: handle %u has a bad vertex range or kind", h);
  }
  for (std::size_t i = 0; i < a.handle_vertices_.size(); ++i)
    if (a.handle_vertices_[i] >= ns)
      return Status::error(ErrorCode::kCorruptAsset, "asset: handle vertex entry %zu names shell vertex %u of %zu", i,
                           a.handle_vertices_[i], ns);

  if (Status s = sized_section(c, kRenderToShellSection, "render-to-shell map", nr, &a.render_to_shell_); !s.ok()) return s;
  if (Status s = sized_section(c, kRenderTrianglesSection, "render triangles", 3 * std::size_t{I.render_triangle_count},
                               &a.render_triangles_);
      !s.ok())
    return s;
  for (std::size_t i = 0; i < a.render_triangles_.size(); ++i)
    if (a.render_triangles_[i] >= nr)
      return Status::error(ErrorCode::kCorruptAsset, "asset: render triangle %zu names vertex %u of %zu", i / 3,
                           a.render_triangles_[i], nr);
  if (c.find(kRenderPartsSection).element_size != 0) {  // optional
    if (Status s = section(c, kRenderPartsSection, "render parts", &a.render_parts_); !s.ok()) return s;
    if (Status s = check_render_parts(a.render_parts_, a.strings_, a.render_triangles_, nr); !s.ok()) return s;
  }
  if (Status s = sized_section(c, kRenderRestSection, "render rest positions", nr, &a.render_rest_); !s.ok()) return s;
  for (std::size_t v = 0; v < nr; ++v)
    if (!finite4(a.render_rest_[v]))
      return Status::error(ErrorCode::kCorruptAsset, "asset: render rest position %zu is not finite", v);
  // The stored diagonal scales every tolerance below: recompute it. Then
  // every position and offset must lie within a sane distance of the mesh
  // (finite is not enough: 3e38 overflows the float upsampler into NaN).
  Eigen::AlignedBox3d box;
  for (const Float4& p : a.render_rest_) box.extend(Vec3(p.x, p.y, p.z));
  const double diagonal = box.diagonal().norm();
  if (!(std::fabs(diagonal - I.bbox_diagonal) <= 1e-5 * diagonal))
    return Status::error(ErrorCode::kCorruptAsset, "asset: stored bounding-box diagonal %g, the render mesh's is %g",
                         I.bbox_diagonal, diagonal);
  const Vec3 centre = box.center();
  const double reach = kMaxReach * diagonal;
  auto far = [&](double x, double y, double z) { return !((Vec3(x, y, z) - centre).norm() <= reach); };

  std::span<const Float4> shell_rest;
  std::span<const std::uint32_t> shell_triangles, vt_offsets, vt_list;
  if (Status s = sized_section(c, kShellRestSection, "shell rest positions", ns, &shell_rest); !s.ok()) return s;
  if (Status s = sized_section(c, kShellTrianglesSection, "shell triangles", 3 * std::size_t{I.shell_triangle_count},
                               &shell_triangles);
      !s.ok())
    return s;
  if (Status s = sized_section(c, kVertexTriangleOffsetsSection, "vertex-triangle offsets", ns + 1, &vt_offsets); !s.ok())
    return s;
  if (Status s = section(c, kVertexTrianglesSection, "vertex-triangle list", &vt_list); !s.ok()) return s;
  for (std::size_t v = 0; v < ns; ++v)
    if (far(shell_rest[v].x, shell_rest[v].y, shell_rest[v].z))
      return Status::error(ErrorCode::kCorruptAsset, "asset: shell rest position %zu lies far outside the mesh", v);

  for (std::uint32_t l = 0; l < I.level_count; ++l) {
    auto level = std::make_unique<AssetLevel>();
    LevelViews v;
    auto id = [l](std::uint32_t kind) { return level_section(l, kind); };
    if (Status s = sized_section(c, id(kLevelInfo), "level info", 1, &v.info); !s.ok()) return s;
    const LevelInfo& L = v.info[0];
    const std::size_t nc = L.vertex_count, ne = L.edge_count, nb = L.bend_count;
    if (nc < 4 || nc > ns)
      return Status::error(ErrorCode::kCorruptAsset, "asset: level %u has %zu vertices (shell has %zu)", l, nc, ns);
    Status s;
    if (!(s = sized_section(c, id(kLevelShellVertex), "level shell vertices", nc, &v.shell_vertex)).ok() ||
        !(s = sized_section(c, id(kLevelTriangles), "level triangles", 3 * std::size_t{L.triangle_count}, &v.triangles)).ok() ||
        !(s = sized_section(c, id(kLevelRest), "level rest", 3 * nc, &v.rest)).ok() ||
        !(s = sized_section(c, id(kLevelExamplePositions), "level examples", 3 * nc * k, &v.example_positions)).ok() ||
        !(s = sized_section(c, id(kLevelRestLength), "level rest lengths", ne, &v.rest_length)).ok() ||
        !(s = sized_section(c, id(kLevelStretchWeight), "level stretch weights", ne, &v.stretch_weight)).ok() ||
        !(s = sized_section(c, id(kLevelLengthDelta), "level length deltas", ne * k, &v.length_delta)).ok() ||
        !(s = sized_section(c, id(kLevelBendEdges), "level bend edges", nb, &v.bend_edges)).ok() ||
        !(s = sized_section(c, id(kLevelRestAngle), "level rest angles", nb, &v.rest_angle)).ok() ||
        !(s = sized_section(c, id(kLevelBendWeight), "level bend weights", nb, &v.bend_weight)).ok() ||
        !(s = sized_section(c, id(kLevelAngleDelta), "level angle deltas", nb * k, &v.angle_delta)).ok() ||
        !(s = sized_section(c, id(kLevelDroppedEdges), "level dropped edges", L.dropped_bend_count, &v.dropped)).ok() ||
        !(s = sized_section(c, id(kLevelHandleVertices), "level handle vertices", a.handle_vertices_.size(),
                            &v.handle_vertices)).ok() ||
        !(s = sized_section(c, id(kLevelCoarseRest), "level coarse rest", nc, &v.coarse_rest)).ok() ||
        !(s = sized_section(c, id(kLevelInfluences), "level influences", ns, &v.influences)).ok() ||
        !(s = sized_section(c, id(kLevelDetail), "level detail", ns * k, &v.detail)).ok())
      return Status::error(s.code(), "level %u: %s", l, s.message());
    if (c.find(id(kLevelEliminationOrder)).element_size != 0) {  // optional
      if (!(s = sized_section(c, id(kLevelEliminationOrder), "level elimination order", nc, &v.elimination_order)).ok())
        return Status::error(s.code(), "level %u: %s", l, s.message());
      Vector<std::uint8_t> placed(nc, 0);
      for (std::size_t i = 0; i < nc; ++i) {
        const std::int32_t j = v.elimination_order[i];
        if (j < 0 || static_cast<std::size_t>(j) >= nc || placed[static_cast<std::size_t>(j)] != 0)
          return Status::error(ErrorCode::kCorruptAsset,
                               "asset: level %u elimination order entry %zu names vertex %d: not a permutation of %zu",
                               l, i, j, nc);
        placed[static_cast<std::size_t>(j)] = 1;
      }
    }

    if (c.find(id(kLevelInertia)).element_size != 0) {  // optional: only assets baked with an inertia paint
      if (!(s = sized_section(c, id(kLevelInertia), "level inertia", nc, &v.inertia)).ok())
        return Status::error(s.code(), "level %u: %s", l, s.message());
      for (std::size_t i = 0; i < nc; ++i)
        if (!(v.inertia[i] >= 0.0f && v.inertia[i] <= 1.0f))
          return Status::error(ErrorCode::kCorruptAsset, "asset: level %u inertia of vertex %zu is %g; it must be in [0, 1]",
                               l, i, static_cast<double>(v.inertia[i]));
    }

    if (c.find(id(kLevelGlueEdges)).element_size != 0) {  // optional: only non-manifold or many-part meshes
      if (!(s = section(c, id(kLevelGlueEdges), "level glue edges", &v.glue_edges)).ok())
        return Status::error(s.code(), "level %u: %s", l, s.message());
      if (v.glue_edges.size() % 2 != 0 || v.glue_edges.size() / 2 > ne)
        return Status::error(ErrorCode::kCorruptAsset, "asset: level %u glue edges: %zu values for %zu edges", l,
                             v.glue_edges.size(), ne);
    }

    ShellModelTables t;
    t.rest = regroup<Vec3>(v.rest);
    t.triangles = regroup<Triangle>(v.triangles);
    t.glue_edges = regroup<VertexPair>(v.glue_edges);
    t.example_count = static_cast<std::int32_t>(k);
    t.example_positions = regroup<Vec3>(v.example_positions);
    t.rest_length = v.rest_length;
    t.stretch_weight = v.stretch_weight;
    t.length_delta = v.length_delta;
    t.bend_edges = v.bend_edges;
    t.rest_angle = v.rest_angle;
    t.bend_weight = v.bend_weight;
    t.angle_delta = v.angle_delta;
    t.dropped_bend_count = static_cast<std::int32_t>(L.dropped_bend_count);
    if (Status m = ShellModel::build_from_tables(t, &level->model); !m.ok())
      return Status::error(ErrorCode::kCorruptAsset, "asset: level %u: %s", l, m.message());
    if (static_cast<std::size_t>(level->model.edge_count()) != ne)
      return Status::error(ErrorCode::kCorruptAsset, "asset: level %u stores %zu edges, its triangles have %d", l, ne,
                           level->model.edge_count());

    // The coarse vertices are distinct shell vertices at the same place.
    Vector<std::uint8_t> seen(ns, 0);
    for (std::size_t j = 0; j < nc; ++j) {
      const std::uint32_t sv = v.shell_vertex[j];
      if (sv >= ns || seen[sv])
        return Status::error(ErrorCode::kCorruptAsset, "asset: level %u coarse vertex %zu maps to shell vertex %u (of %zu, or twice)",
                             l, j, sv, ns);
      seen[sv] = 1;
      const Float4& C = v.coarse_rest[j];
      const Float4& S = shell_rest[sv];
      const Vec3& R = t.rest[j];
      if (!finite4(C) || std::fabs(C.x - R.x()) + std::fabs(C.y - R.y()) + std::fabs(C.z - R.z()) > 1e-5 * diagonal ||
          std::fabs(C.x - S.x) + std::fabs(C.y - S.y) + std::fabs(C.z - S.z) > 1e-5 * diagonal)
        return Status::error(ErrorCode::kCorruptAsset,
                             "asset: level %u coarse rest %zu disagrees with its tables or its shell vertex", l, j);
    }
    for (std::size_t i = 0; i < v.handle_vertices.size(); ++i)
      if (v.handle_vertices[i] >= nc || v.shell_vertex[v.handle_vertices[i]] != a.handle_vertices_[i])
        return Status::error(ErrorCode::kCorruptAsset,
                             "asset: level %u handle vertex entry %zu is not the coarse copy of its shell vertex", l, i);
    for (const Vec3& p : t.example_positions)
      if (far(p.x(), p.y(), p.z()))
        return Status::error(ErrorCode::kCorruptAsset, "asset: level %u: an example position lies far outside the mesh", l);
    for (std::size_t i = 0; i < v.detail.size(); ++i)
      if (!(Vec3(v.detail[i].x, v.detail[i].y, v.detail[i].z).norm() <= reach))
        return Status::error(ErrorCode::kCorruptAsset, "asset: level %u: detail entry %zu is implausibly large", l, i);
    const std::size_t edge_count = ne;
    for (std::size_t i = 0; i < v.dropped.size(); ++i)
      if (v.dropped[i] < 0 || static_cast<std::size_t>(v.dropped[i]) >= edge_count)
        return Status::error(ErrorCode::kCorruptAsset, "asset: level %u dropped edge %zu out of range", l, i);

    UpsampleData& u = level->upsample;
    u.shell_vertex_count = I.shell_vertex_count;
    u.render_vertex_count = I.render_vertex_count;
    u.coarse_vertex_count = L.vertex_count;
    u.example_count = I.example_count;
    u.shell_rest = shell_rest;
    u.coarse_rest = v.coarse_rest;
    u.influences = v.influences;
    u.detail = v.detail;
    u.shell_triangles = shell_triangles;
    u.vertex_triangle_offsets = vt_offsets;
    u.vertex_triangles = vt_list;
    u.render_to_shell = a.render_to_shell_;
    if (Status e = u.validate(); !e.ok()) return Status::error(ErrorCode::kCorruptAsset, "asset: level %u: %s", l, e.message());
    level->shell_vertex = v.shell_vertex;
    level->handle_vertices = v.handle_vertices;
    level->dropped_edges = v.dropped;
    level->elimination_order = v.elimination_order;
    level->inertia = v.inertia;
    if (Status r = detail::open_level_regions(c, l, level.get()); !r.ok()) return r;
    build_one_rings(level->model.topology(), &level->ring_offsets, &level->ring_vertices);
    a.levels_.push_back(std::move(level));
  }
  *out = std::move(a);
  return Status::ok_status();
}

std::string_view Asset::example_name(std::uint32_t example) const {
  const NameRef& r = example_names_[example];
  return {strings_.data() + r.offset, r.length};
}

std::uint32_t Asset::render_part_count() const {
  return render_parts_.empty() ? 1u : static_cast<std::uint32_t>(render_parts_.size());
}

RenderPartView Asset::render_part(std::uint32_t part) const {
  RenderPartView v;
  if (render_parts_.empty()) {
    v.vertex_count = info_.render_vertex_count;
    v.triangle_count = info_.render_triangle_count;
    return v;
  }
  const RenderPartRecord& r = render_parts_[part];
  v.name = {strings_.data() + r.name.offset, r.name.length};
  v.first_vertex = r.first_vertex;
  v.vertex_count = r.vertex_count;
  v.first_triangle = r.first_triangle;
  v.triangle_count = r.triangle_count;
  v.source_index = r.source_index;
  return v;
}

std::string_view Asset::handle_name(std::uint32_t handle) const {
  const NameRef& r = handles_[handle].name;
  return {strings_.data() + r.offset, r.length};
}

HandleKind Asset::handle_kind(std::uint32_t handle) const { return static_cast<HandleKind>(handles_[handle].kind); }

std::span<const std::uint32_t> Asset::handle_shell_vertices(std::uint32_t handle) const {
  return handle_vertices_.subspan(handles_[handle].first_vertex, handles_[handle].vertex_count);
}

std::int32_t Asset::find_handle(std::string_view name) const {
  for (std::uint32_t h = 0; h < info_.handle_count; ++h)
    if (handle_name(h) == name) return static_cast<std::int32_t>(h);
  return -1;
}

}  // namespace shellik

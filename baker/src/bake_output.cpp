#include "bake_output.h"

#include <map>

#include "shellik/asset_schema.h"
#include "shellik/baker/asset_writer.h"
#include "shellik/frames.h"
#include "shellik/solver.h"
#include "shellik/version.h"

namespace shellik::baker {
namespace {

Float4 to_float4(const Vec3& p) {
  return {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()), 0.0f};
}

}  // namespace

void BakeOutput::finish_level_geometry(Level* level) {
  if (shell_rest.empty()) {
    const PoseSet& shell = welded->shell;
    for (const Vec3& p : shell.rest) shell_rest.push_back(to_float4(p));
    const std::size_t ns = shell.rest.size();
    // The normals' triangles (the only use of the stored shell triangles)
    // name, for a split copy that no render vertex binds to, the copy that
    // one does: so a render vertex's normal averages every face at its point,
    // as the artist's mesh has it, and every corner has a render vertex
    // (the fast upsampler reads the corners' render positions).
    std::vector<std::int32_t> corner_of(ns);
    {
      std::vector<std::uint8_t> has_render(ns, 0);
      for (const std::uint32_t s : welded->render_to_shell) has_render[s] = 1;
      std::vector<std::int32_t> bound_copy(ns, -1);  // per welded source: its lowest copy with a render vertex
      auto source = [&](std::size_t v) { return welded_vertex.empty() ? v : static_cast<std::size_t>(welded_vertex[v]); };
      for (std::size_t v = ns; v-- > 0;)
        if (has_render[v]) bound_copy[source(v)] = static_cast<std::int32_t>(v);
      for (std::size_t v = 0; v < ns; ++v)
        corner_of[v] = has_render[v] || bound_copy[source(v)] < 0 ? static_cast<std::int32_t>(v) : bound_copy[source(v)];
    }
    vertex_triangle_offsets.assign(ns + 1, 0);
    for (const Triangle& t : shell.triangles)
      for (std::int32_t v : t) {
        const std::int32_t c = corner_of[static_cast<std::size_t>(v)];
        shell_triangles.push_back(static_cast<std::uint32_t>(c));
        ++vertex_triangle_offsets[static_cast<std::size_t>(c) + 1];
      }
    for (std::size_t v = 0; v < ns; ++v) vertex_triangle_offsets[v + 1] += vertex_triangle_offsets[v];
    vertex_triangles.assign(vertex_triangle_offsets.back(), 0);
    std::vector<std::uint32_t> fill(vertex_triangle_offsets.begin(), vertex_triangle_offsets.end() - 1);
    for (std::size_t t = 0; t < shell.triangles.size(); ++t)
      for (std::size_t k = 0; k < 3; ++k) {
        const auto c = static_cast<std::size_t>(shell_triangles[3 * t + k]);
        vertex_triangles[fill[c]++] = static_cast<std::uint32_t>(t);
      }
  }
  level->coarse_rest.clear();
  for (const Vec3& p : level->model.rest_positions()) level->coarse_rest.push_back(to_float4(p));
  build_one_rings(level->model.topology(), &level->ring_offsets, &level->ring_vertices);
}

UpsampleData BakeOutput::upsample_view(const Level& level) const {
  UpsampleData d;
  d.shell_vertex_count = static_cast<std::uint32_t>(shell_rest.size());
  d.render_vertex_count = static_cast<std::uint32_t>(welded->render_to_shell.size());
  d.coarse_vertex_count = static_cast<std::uint32_t>(level.model.vertex_count());
  d.example_count = static_cast<std::uint32_t>(level.model.example_count());
  d.shell_rest = shell_rest;
  d.coarse_rest = level.coarse_rest;
  d.influences = level.influences;
  d.detail = level.detail;
  d.shell_triangles = shell_triangles;
  d.vertex_triangle_offsets = vertex_triangle_offsets;
  d.vertex_triangles = vertex_triangles;
  d.render_to_shell = welded->render_to_shell;
  return d;
}

Status BakeOutput::write(std::vector<std::byte>* bytes,
                         std::vector<std::pair<std::string, std::size_t>>* section_bytes) const {
  using namespace shellik::asset;
  AssetWriter w;
  std::map<std::string, std::size_t> sizes;
  Status status;
  auto add = [&](std::uint32_t type, const char* kind, auto values) {
    if (!status.ok()) return;
    using T = typename decltype(values)::element_type;
    status = w.add_array<std::remove_const_t<T>>(type, values);
    sizes[kind] += values.size_bytes();
  };

  // Names: examples first, then handles.
  std::string strings;
  std::vector<NameRef> example_names;
  for (const std::string& name : render->names) {
    example_names.push_back({static_cast<std::uint32_t>(strings.size()), static_cast<std::uint32_t>(name.size())});
    strings += name;
  }
  std::vector<HandleRecord> handle_records;
  std::vector<std::uint32_t> handle_vertices;
  for (const Handle& h : handles) {
    HandleRecord r{};
    r.name = {static_cast<std::uint32_t>(strings.size()), static_cast<std::uint32_t>(h.name.size())};
    strings += h.name;
    r.first_vertex = static_cast<std::uint32_t>(handle_vertices.size());
    r.vertex_count = static_cast<std::uint32_t>(h.shell_vertices.size());
    r.kind = static_cast<std::uint32_t>(h.frozen ? HandleKind::kFrozen : HandleKind::kTarget);
    handle_records.push_back(r);
    handle_vertices.insert(handle_vertices.end(), h.shell_vertices.begin(), h.shell_vertices.end());
  }

  std::vector<RenderPartRecord> part_records;
  for (const RenderPart& part : render->parts) {
    RenderPartRecord r{};
    r.name = {static_cast<std::uint32_t>(strings.size()), static_cast<std::uint32_t>(part.name.size())};
    strings += part.name;
    r.first_vertex = part.first_vertex;
    r.vertex_count = part.vertex_count;
    r.first_triangle = part.first_triangle;
    r.triangle_count = part.triangle_count;
    r.source_index = part.source_index;
    part_records.push_back(r);
  }

  AssetInfo info{};
  info.render_vertex_count = static_cast<std::uint32_t>(render->rest.size());
  info.render_triangle_count = static_cast<std::uint32_t>(render->triangles.size());
  info.shell_vertex_count = static_cast<std::uint32_t>(shell_rest.size());
  info.shell_triangle_count = static_cast<std::uint32_t>(shell_triangles.size() / 3);
  info.example_count = static_cast<std::uint32_t>(render->examples.size());
  info.level_count = static_cast<std::uint32_t>(levels.size());
  info.handle_count = static_cast<std::uint32_t>(handles.size());
  {
    Eigen::AlignedBox3d box;
    for (const Vec3& p : render->rest) box.extend(p);
    info.bbox_diagonal = box.diagonal().norm();
  }
  info.bend_drop_margin = bend_drop_margin;

  std::vector<std::uint32_t> render_triangles;
  for (const Triangle& t : render->triangles)
    for (std::int32_t v : t) render_triangles.push_back(static_cast<std::uint32_t>(v));
  std::vector<Float4> render_rest;
  for (const Vec3& p : render->rest) render_rest.push_back(to_float4(p));

  add(kInfoSection, "info", std::span<const AssetInfo>(&info, 1));
  const std::string writer = std::string("shellik ") + shellik::version();
  add(kWriterSection, "info", std::span<const char>(writer.data(), writer.size()));
  add(kStringsSection, "names", std::span<const char>(strings.data(), strings.size()));
  add(kExampleNamesSection, "names", std::span<const NameRef>(example_names));
  add(kHandlesSection, "handles", std::span<const HandleRecord>(handle_records));
  if (!part_records.empty()) add(kRenderPartsSection, "render mesh", std::span<const RenderPartRecord>(part_records));
  add(kHandleVerticesSection, "handles", std::span<const std::uint32_t>(handle_vertices));
  add(kRenderToShellSection, "render mesh", std::span<const std::uint32_t>(welded->render_to_shell));
  add(kRenderTrianglesSection, "render mesh", std::span<const std::uint32_t>(render_triangles));
  add(kRenderRestSection, "render mesh", std::span<const Float4>(render_rest));
  add(kShellRestSection, "shell mesh", std::span<const Float4>(shell_rest));
  add(kShellTrianglesSection, "shell mesh", std::span<const std::uint32_t>(shell_triangles));
  add(kVertexTriangleOffsetsSection, "shell mesh", std::span<const std::uint32_t>(vertex_triangle_offsets));
  add(kVertexTrianglesSection, "shell mesh", std::span<const std::uint32_t>(vertex_triangles));

  for (std::size_t l = 0; l < levels.size(); ++l) {
    const Level& level = levels[l];
    const ShellModelTables t = level.model.tables();
    auto id = [l](std::uint32_t kind) { return level_section(static_cast<std::uint32_t>(l), kind); };
    LevelInfo li{};
    li.vertex_count = static_cast<std::uint32_t>(level.model.vertex_count());
    li.triangle_count = static_cast<std::uint32_t>(t.triangles.size());
    li.edge_count = static_cast<std::uint32_t>(level.model.edge_count());
    li.bend_count = static_cast<std::uint32_t>(t.bend_edges.size());
    li.dropped_bend_count = static_cast<std::uint32_t>(t.dropped_bend_count);
    // The hinges the ±π rule dropped: interior edges without a bend term.
    std::vector<std::int32_t> dropped;
    {
      std::size_t b = 0;
      const auto edges = level.model.topology().edges();
      for (std::size_t e = 0; e < edges.size(); ++e) {
        if (b < t.bend_edges.size() && t.bend_edges[b] == static_cast<std::int32_t>(e)) {
          ++b;
          continue;
        }
        if (edges[e].interior()) dropped.push_back(static_cast<std::int32_t>(e));
      }
    }
    std::vector<std::uint32_t> level_handle_vertices;
    {
      std::map<std::uint32_t, std::uint32_t> coarse_of;
      for (std::size_t c = 0; c < level.shell_vertex.size(); ++c) coarse_of[level.shell_vertex[c]] = static_cast<std::uint32_t>(c);
      for (std::uint32_t v : handle_vertices) {
        const auto it = coarse_of.find(v);
        if (it == coarse_of.end())
          return Status::error(ErrorCode::kNumericalFailure, "bake: handle vertex %u did not survive level %zu", v, l);
        level_handle_vertices.push_back(it->second);
      }
    }
    add(id(kLevelInfo), "levels: shell tables", std::span<const LevelInfo>(&li, 1));
    add(id(kLevelShellVertex), "levels: shell tables", std::span<const std::uint32_t>(level.shell_vertex));
    add(id(kLevelTriangles), "levels: shell tables",
        std::span<const std::int32_t>(t.triangles.data()->data(), 3 * t.triangles.size()));
    if (!t.glue_edges.empty())  // only meshes the baker split or whose parts it glued carry them
      add(id(kLevelGlueEdges), "levels: shell tables",
          std::span<const std::int32_t>(t.glue_edges.data()->data(), 2 * t.glue_edges.size()));
    add(id(kLevelRest), "levels: shell tables", std::span<const double>(t.rest.data()->data(), 3 * t.rest.size()));
    add(id(kLevelExamplePositions), "levels: shell tables",
        std::span<const double>(t.example_positions.empty() ? nullptr : t.example_positions.data()->data(),
                                3 * t.example_positions.size()));
    add(id(kLevelRestLength), "levels: shell tables", t.rest_length);
    add(id(kLevelStretchWeight), "levels: shell tables", t.stretch_weight);
    add(id(kLevelLengthDelta), "levels: shell tables", t.length_delta);
    add(id(kLevelBendEdges), "levels: shell tables", t.bend_edges);
    add(id(kLevelRestAngle), "levels: shell tables", t.rest_angle);
    add(id(kLevelBendWeight), "levels: shell tables", t.bend_weight);
    add(id(kLevelAngleDelta), "levels: shell tables", t.angle_delta);
    add(id(kLevelDroppedEdges), "levels: shell tables", std::span<const std::int32_t>(dropped));
    add(id(kLevelHandleVertices), "levels: shell tables", std::span<const std::uint32_t>(level_handle_vertices));
    // The solver's elimination order, chosen here once for the vertices an
    // Instance fixes (every handle vertex) instead of at every
    // Instance::create, where Eigen's AMD would allocate outside the hook.
    std::vector<std::int32_t> elimination_order;
    const std::vector<std::int32_t> fixed(level_handle_vertices.begin(), level_handle_vertices.end());
    if (Status s = Solver::plan_elimination_order(level.model, fixed, &elimination_order); !s.ok())
      return Status::error(s.code(), "bake: level %zu: %s", l, s.message());
    add(id(kLevelEliminationOrder), "levels: shell tables", std::span<const std::int32_t>(elimination_order));
    std::vector<float> level_inertia;
    if (!shell_inertia.empty()) {
      for (std::uint32_t v : level.shell_vertex) level_inertia.push_back(shell_inertia[v]);
      add(id(kLevelInertia), "levels: shell tables", std::span<const float>(level_inertia));
    }
    if (level.model.region_count() > 1) {  // issue 31; one region writes no section (bit for bit the old asset)
      const RegionInfo region_info{kRegionSectionVersion, static_cast<std::uint32_t>(level.model.region_count()), {0, 0}};
      std::vector<RegionInfluences> weights(static_cast<std::size_t>(level.model.vertex_count()));
      for (std::int32_t v = 0; v < level.model.vertex_count(); ++v) {
        RegionInfluences& r = weights[static_cast<std::size_t>(v)];
        r = {};
        const auto mine = level.model.vertex_regions(v);
        for (std::size_t slot = 0; slot < mine.size(); ++slot) {
          r.region[slot] = static_cast<std::uint32_t>(mine[slot].region);
          r.weight[slot] = static_cast<float>(mine[slot].weight);
        }
      }
      std::vector<std::uint32_t> pairs;
      for (const VertexPair& p : level.model.region_adjacency()) {
        pairs.push_back(static_cast<std::uint32_t>(p[0]));
        pairs.push_back(static_cast<std::uint32_t>(p[1]));
      }
      add(id(kLevelRegionInfo), "levels: regions", std::span<const RegionInfo>(&region_info, 1));
      add(id(kLevelRegionWeights), "levels: regions", std::span<const RegionInfluences>(weights));
      add(id(kLevelRegionAdjacency), "levels: regions", std::span<const std::uint32_t>(pairs));
    }
    add(id(kLevelCoarseRest), "levels: binding", std::span<const Float4>(level.coarse_rest));
    add(id(kLevelInfluences), "levels: binding", std::span<const Influences>(level.influences));
    add(id(kLevelDetail), "levels: detail", std::span<const Float4>(level.detail));
  }
  if (!status.ok()) return status;
  if (Status s = w.finish(bytes); !s.ok()) return s;
  if (section_bytes != nullptr) section_bytes->assign(sizes.begin(), sizes.end());
  return Status::ok_status();
}

}  // namespace shellik::baker

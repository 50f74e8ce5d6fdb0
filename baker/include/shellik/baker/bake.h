// The bake (issue 3): a render mesh with example poses in, one .shk asset out.
//
//   weld seams → split into a manifold shell → resolve handles → for each level: decimate all poses together,
//   glue (split copies, free parts), shell tables (features, weights, ±π
//   rule), binding, per-example detail →
//   write the asset (deterministic bytes) and a report.
//
// Offline code: it allocates freely and uses `threads` workers for the binding,
// but its output never depends on the thread count.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "shellik/pose_set.h"
#include "shellik/status.h"

namespace shellik::baker {

// A named set of render-mesh vertices. Exactly one source is used:
// `vertices` (render vertex indices), else `node` (the `node_vertex_count`
// surface points nearest to that glTF node's rest position, seam copies
// counted once), else
// `attribute` (every vertex whose value of that glTF vertex attribute, e.g.
// "_HANDLE_FOOT", is > 0.5).
struct HandleSpec {
  std::string name;
  std::vector<std::int32_t> vertices;
  std::string node;
  std::int32_t node_vertex_count = 1;
  std::string attribute;
  bool frozen = false;  // held at rest (a frozen torso) instead of driven per frame
};

struct BakeDescription {
  // Coarse vertex counts, finest first (e.g. 500, 150). Empty: 500 and 150
  // for meshes above 1500 shell vertices, 150 above 300, else the whole mesh.
  std::vector<std::int32_t> levels;
  std::vector<HandleSpec> handles;
  // A per-vertex scalar (a painted glTF attribute such as "_STIFFNESS") that
  // scales the shell's stiffness locally; values must be > 0.
  std::string stiffness_attribute;
  // A per-vertex scalar in [0, 1] (a painted attribute such as "_INERTIA"):
  // how much of the dynamic mode's inertia each vertex has (issue 25; 0 the
  // quasi-static body, 1 ears, tails, cloth). Stored per level
  // (kLevelInertia); empty: none stored, every vertex 1.
  std::string inertia_attribute;
  double bend_drop_margin = 0.3;            // the ±π rule (shell_model.h)
  std::vector<std::string> exclude_examples;  // left out (leave-one-out tests, trimming)
  // Register every example rigidly onto the rest pose first (Kabsch over all
  // vertices). Off by default: the examples' common frame says where the body
  // stands in each pose, which the runtime's placement anchor uses (issue 12).
  // For files that place poses arbitrarily (Sumner's lion-01 is lifted by
  // 0.15, lion-05 sunk by 0.18), where that frame means nothing.
  bool register_examples = false;
  std::uint32_t max_influences = 8;
  std::int32_t threads = 2;
  // Weight of the glue edges (glue.h) against an edge's: k / L² times this.
  // They hold what the shell's triangles do not (split copies, free parts),
  // so stiffer than the skin (docs/DECISIONS.md, "Non-manifold meshes and parts").
  double glue_stiffness = 10.0;
  // Regions (issue 31): the examples mixed per region at run time. Each
  // level gets up to `regions` regions (fewer on a level of under 8 vertices
  // a region), a smooth partition of unity from how the vertices move across
  // the examples ("motion") or from the rest pose alone ("rest"). 1: no
  // region section, the asset of a bake without this option, bit for bit.
  std::int32_t regions = 1;
  std::string region_method = "motion";
  // How many rings of neighbours a region's border blends over (0..16);
  // -1: from the level's size, half the square root of its vertices per
  // region (at least 2), so that a border is as wide on a fine level as on
  // a coarse one.
  std::int32_t region_blend_rings = -1;
};

// What the render mesh brings beyond its poses (from the glTF importer).
struct BakeExtras {
  std::vector<std::pair<std::string, Vec3>> node_positions;                 // rest-pose world positions
  std::vector<std::pair<std::string, std::vector<float>>> vertex_attributes;  // per render vertex
};

struct LevelReport {
  std::int32_t requested_vertices = 0, vertices = 0, triangles = 0, edges = 0, bend_terms = 0, dropped_edges = 0;
  std::vector<double> pose_error;  // per pose, rest first: the decimation's quadric error
  double max_detail = 0;           // largest detail offset, in bbox diagonals
  std::int32_t components = 0;     // connected pieces of the level's triangles
  std::int32_t glued_parts = 0;    // pieces glued to the body (glue.h)
  std::int32_t glue_edges = 0;     // all glue edges (copy ties + parts)
  std::int32_t copy_glue_edges = 0;
  std::int32_t regions = 1;        // the level's region count (issue 31)
};

// How the baker made the shell from the mesh (manifold_shell.h, glue.h).
struct ShellRepairReport {
  std::int32_t cut_edges = 0;       // non-manifold or wrongly oriented edges of the welded mesh
  std::int32_t split_vertices = 0;  // welded vertices split into copies
  std::int32_t added_vertices = 0;  // the copies
  std::int32_t components = 0;      // connected pieces of the finest level
  std::int32_t glued_parts = 0;     // of those, glued to the body
  // "as given" (a manifold in one piece, or every piece held by a handle), or
  // what was done: "split" and/or "glued".
  std::string path;
};

struct BakeReport {
  std::int32_t render_vertices = 0, render_triangles = 0, shell_vertices = 0, shell_triangles = 0;
  std::int32_t examples = 0, handles = 0, welded_triangles_dropped = 0;
  std::vector<std::string> example_names;
  std::vector<RenderPart> render_parts;  // as stored (empty: the mesh is one part)
  ShellRepairReport shell_repair;
  std::vector<LevelReport> levels;
  std::vector<std::pair<std::string, double>> timings_ms;  // per step, in order
  std::vector<std::pair<std::string, std::size_t>> section_bytes;  // per section kind
  std::size_t asset_bytes = 0;
};

// Called between steps and within long ones: the step's name and its progress in [0, 1].
using ProgressFn = std::function<void(const char* step, double fraction)>;

// Bakes `render` (base mesh + examples, one connectivity) into `asset`.
// Error codes: those of the mesh checks (MeshTopology) for the welded shell,
// kInvalidArgument for a description that does not fit the mesh (an unknown
// node, attribute or example name, a handle index out of range, an empty
// handle, a level below 4 vertices, render parts that do not tile the mesh or
// whose triangles reach outside them), kNumericalFailure if the binding cannot be
// solved. The messages name the handle, level or element.
Status bake(const PoseSet& render, const BakeExtras& extras, const BakeDescription& description,
            std::vector<std::byte>* asset, BakeReport* report = nullptr, const ProgressFn& progress = {});

// Moves each example by the rigid motion that best aligns it with the rest
// pose (what BakeDescription::register_examples does).
void register_examples_to_rest(PoseSet* poses);

// JSON (nlohmann) for the bake description file and the --report output.
// The description format is documented in docs/BAKING.md ("A bake description").
Status parse_bake_description(const std::string& json_text, const std::string& file_name, BakeDescription* out);
std::string report_to_json(const BakeReport& report);

}  // namespace shellik::baker

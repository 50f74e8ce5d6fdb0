// What the sections of a .shk asset hold (format version 1). The container
// (asset_container.h) guarantees bounds and alignment; this schema gives each
// section type a meaning, and Asset::open (asset.h) checks every count and
// index against it. The baker (baker/src/bake_writer.cpp) is the only writer.
//
// Type ids are part of the format: never renumber, only append. Per-level
// sections use the id level_section(level, kind): level L's sections live at
// 0x1000 · (L + 1) + kind, so an asset holds up to 15 levels.
//
// Compatibility (what an asset baked by one release promises the next):
//   - The format version is major.minor. The major is the container header's
//     version field (asset_container.h, kFormatVersion); the minor is the
//     kFormatSection's (FormatInfo), absent meaning 0. Assets of format 1.0
//     (every asset baked up to now) have no kFormatSection.
//   - A minor version only adds sections. It never changes what an existing
//     section holds, its element size or its meaning, and never renumbers a
//     type. A runtime opens any minor of its major, newer ones included.
//   - A new section is optional (a runtime that does not know it ignores it
//     and plays the asset as before; its absence has a documented default,
//     as kLevelInertia's "every vertex 1") or required: its type has
//     kRequiredSectionBit set, and a runtime that does not know the type
//     refuses the asset (kUnsupportedVersion) naming the section and the
//     asset's format, instead of playing it wrongly. Runtimes of 0.1 know no
//     such bit and ignore every unknown section.
//   - Anything else (a section's layout or meaning changed, a section
//     dropped) is a new major version. A runtime refuses a major newer than
//     its own, with both versions in the message.
//   - A section with a layout version of its own (RegionInfo::version)
//     follows the same rule inside it: a newer one is refused by name.
//   - tests/test_asset_compat.cpp plays the committed assets of earlier
//     builds (tests/data/compat/) bit for bit against their stored frames.
//
// Render side (shared by all levels):
//   the render mesh (the artist's vertices, in their order), the welded shell
//   vertices, the shell triangles with their vertex → triangle table (normals),
//   example names, named handles (sets of shell vertices).
// Per level (a coarse mesh of the shell, coarse vertices ⊂ shell vertices):
//   the shell-model tables of shell_model.h, the handle map, the binding and
//   the per-example detail of upsample.h.
#pragma once

#include <cstdint>

namespace shellik::asset {

enum SectionType : std::uint32_t {
  kInfoSection = 1,               // AssetInfo, 1 element
  kStringsSection = 2,            // char: all names, back to back (no terminators)
  kExampleNamesSection = 3,       // NameRef, example_count
  kHandlesSection = 4,            // HandleRecord, handle_count
  kHandleVerticesSection = 5,     // uint32 shell vertex, Σ handle vertex counts
  kRenderToShellSection = 6,      // uint32, render_vertex_count
  kRenderTrianglesSection = 7,    // uint32 × 3, render_triangle_count (the artist's triangles)
  kShellRestSection = 8,          // Float4, shell_vertex_count (P_v)
  kShellTrianglesSection = 9,     // uint32 × 3 (flat uint32), shell_triangle_count
  kVertexTriangleOffsetsSection = 10,  // uint32, shell_vertex_count + 1
  kVertexTrianglesSection = 11,   // uint32
  kRenderRestSection = 12,        // Float4, render_vertex_count (rest positions of the render mesh)
  kWriterSection = 13,            // char: what wrote the asset, "shellik <version>" (printable ASCII, at
                                  // most kMaxWriterLength); optional: assets baked before 0.1.0 lack it
  kRenderPartsSection = 14,       // RenderPartRecord, one per part of the render mesh (glTF primitives), in
                                  // order, tiling the render vertices and triangles; optional: without it
                                  // the whole render mesh is one part
  kFormatSection = 15,            // FormatInfo, 1 element: the format's minor version; optional: absent,
                                  // minor 0 (every asset up to format 1.0)
};

// A section type with this bit set is required: a runtime that does not know
// it refuses the asset. Types without it are optional (ignored when unknown).
inline constexpr std::uint32_t kRequiredSectionBit = 0x8000'0000u;
// The newest minor version of format kFormatVersion this runtime knows.
inline constexpr std::uint32_t kFormatMinorVersion = 0;

// Whether this runtime knows a required section type (none are defined yet;
// the first one to be added goes here).
inline constexpr bool is_known_required_section(std::uint32_t type) { return type == 0; }

struct FormatInfo {
  std::uint32_t minor;         // the format's minor version
  std::uint32_t reserved[3];   // 0
};
static_assert(sizeof(FormatInfo) == 16);

enum LevelSection : std::uint32_t {
  kLevelInfo = 0,                 // LevelInfo, 1 element
  kLevelShellVertex = 1,          // uint32 per coarse vertex: its shell vertex
  kLevelTriangles = 2,            // int32 × 3 per coarse triangle
  kLevelRest = 3,                 // double × 3 per coarse vertex
  kLevelExamplePositions = 4,     // double × 3, example-major, in the examples' common frame
                                  // (assets baked before issue 12: registered to rest)
  kLevelRestLength = 5,           // double per edge (edges in MeshTopology's order)
  kLevelStretchWeight = 6,        // double per edge
  kLevelLengthDelta = 7,          // double, edge-major × example_count
  kLevelBendEdges = 8,            // int32 per kept hinge: its edge, ascending
  kLevelRestAngle = 9,            // double per kept hinge
  kLevelBendWeight = 10,          // double per kept hinge
  kLevelAngleDelta = 11,          // double, term-major × example_count
  kLevelDroppedEdges = 12,        // int32: interior edges that lost bending to the ±π rule
  kLevelHandleVertices = 13,      // uint32 coarse vertex, parallel to kHandleVerticesSection
  kLevelCoarseRest = 14,          // Float4 per coarse vertex (C_j, float copy of kLevelRest)
  kLevelInfluences = 15,          // Influences per shell vertex
  kLevelDetail = 16,              // Float4, example-major × shell_vertex_count
  kLevelEliminationOrder = 17,    // int32 per coarse vertex: a fill-reducing elimination order of the
                                  // level's vertex graph (old_of_new, a permutation), chosen by the baker
                                  // (Solver::plan_elimination_order); optional: for assets baked before
                                  // it, Instance::create orders the graph itself
  kLevelGlueEdges = 18,           // int32 × 2 per glue edge (topology.h): length terms that tie the split
                                  // copies of a non-manifold mesh and the parts of a many-part one; they
                                  // follow the triangles' edges in every per-edge table and in
                                  // LevelInfo::edge_count; optional: absent, no glue
  kLevelInertia = 19,             // float per coarse vertex in [0, 1]: the painted inertia (issue 25;
                                  // 0 quasi-static, 1 fully dynamic), the shell vertex's value;
                                  // optional: absent, every vertex 1
  // The examples mixed per region (issue 31), optional: absent, the level has
  // one region (the global α). All three or none.
  kLevelRegionInfo = 20,          // RegionInfo, 1 element: the section's own version and the region count
  kLevelRegionWeights = 21,       // RegionInfluences per coarse vertex: a sparse partition of unity
  kLevelRegionAdjacency = 22,     // uint32 × 2 per pair of touching regions (r < s, ascending)
};

inline constexpr std::uint32_t kMaxLevels = 15;
inline constexpr std::uint32_t kMaxWriterLength = 255;
// The solver's α border is dense (O(k³) per cold start, O(k²) per iteration):
// more examples than this are refused rather than stalling a game.
inline constexpr std::uint32_t kMaxExamples = 256;
// Every stored position (and detail offset) lies within this many bounding-box
// diagonals of the render mesh's centre.
inline constexpr double kMaxReach = 1000.0;
inline constexpr std::uint32_t level_section(std::uint32_t level, std::uint32_t kind) {
  return 0x1000u * (level + 1u) + kind;
}

struct AssetInfo {
  std::uint32_t render_vertex_count;
  std::uint32_t render_triangle_count;
  std::uint32_t shell_vertex_count;
  std::uint32_t shell_triangle_count;
  std::uint32_t example_count;
  std::uint32_t level_count;
  std::uint32_t handle_count;
  std::uint32_t reserved;        // 0
  double bbox_diagonal;          // of the rest pose
  double bend_drop_margin;       // the ±π rule's margin the tables were made with
};
static_assert(sizeof(AssetInfo) == 48);

struct NameRef {
  std::uint32_t offset;  // into kStringsSection
  std::uint32_t length;
};

enum class HandleKind : std::uint32_t {
  kTarget = 0,  // driven per frame (a point for its centroid, or a rigid transform)
  kFrozen = 1,  // held at rest
};

struct HandleRecord {
  NameRef name;
  std::uint32_t first_vertex;  // into kHandleVerticesSection
  std::uint32_t vertex_count;  // >= 1
  std::uint32_t kind;          // HandleKind
  std::uint32_t reserved;      // 0
};
static_assert(sizeof(HandleRecord) == 24);

struct RenderPartRecord {
  NameRef name;
  std::uint32_t first_vertex;
  std::uint32_t vertex_count;    // >= 1
  std::uint32_t first_triangle;
  std::uint32_t triangle_count;  // >= 1
  std::int32_t source_index;     // the glTF primitive index in its mesh, -1 if none
  std::uint32_t reserved;        // 0
};
static_assert(sizeof(RenderPartRecord) == 32);

// The region section's layout version (RegionInfo::version): a runtime reads
// the versions it knows and refuses a newer one by name, with its number.
inline constexpr std::uint32_t kRegionSectionVersion = 1;
inline constexpr std::uint32_t kMaxRegionsPerVertex = 4;

struct RegionInfo {
  std::uint32_t version;       // kRegionSectionVersion
  std::uint32_t region_count;  // >= 2 (one region is stored as no section)
  std::uint32_t reserved[2];   // 0
};
static_assert(sizeof(RegionInfo) == 16);

// One coarse vertex's regions; unused slots have weight 0 and region 0. The
// used weights are in (0, 1] and sum to 1.
struct RegionInfluences {
  std::uint32_t region[kMaxRegionsPerVertex];
  float weight[kMaxRegionsPerVertex];
};
static_assert(sizeof(RegionInfluences) == 32);

struct LevelInfo {
  std::uint32_t vertex_count;
  std::uint32_t triangle_count;
  std::uint32_t edge_count;
  std::uint32_t bend_count;
  std::uint32_t dropped_bend_count;
  std::uint32_t reserved;  // 0
};
static_assert(sizeof(LevelInfo) == 24);

}  // namespace shellik::asset

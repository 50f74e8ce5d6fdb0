// A baked character (.shk, DESIGN.md §7): immutable, shareable by any number
// of Instances on any threads. Asset::open validates the whole blob once —
// sizes, offsets, alignment, checksum, every count that must agree, every
// index, finite values — so nothing downstream needs to check again, and a
// malicious file yields an error, never a crash or an out-of-bounds read.
//
// The big arrays (binding, detail, render mesh) are used in place: the blob
// must outlive the Asset (and its Instances) and stay unchanged, and it must
// start on a 16-byte boundary (operator new and malloc give that). The per-level shell tables are
// small (a few hundred coarse vertices) and are copied into a ShellModel at
// open, because the solver's model owns its tables (docs/DECISIONS.md).
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "shellik/asset_container.h"
#include "shellik/asset_schema.h"
#include "shellik/export.h"
#include "shellik/fast_upsample.h"
#include "shellik/shell_model.h"
#include "shellik/status.h"
#include "shellik/upsample.h"
#include "shellik/allocator.h"

namespace shellik {

// One level of detail: a coarse shell and its binding to the render mesh.
struct AssetLevel : AllocatedObject {
  ShellModel model;                                // the coarse shell problem
  UpsampleData upsample;                           // views into the blob
  std::span<const std::uint32_t> shell_vertex;     // per coarse vertex: its shell vertex
  std::span<const std::uint32_t> handle_vertices;  // per handle-vertex entry: its coarse vertex
  std::span<const std::int32_t> dropped_edges;     // hinges without bending (±π rule)
  std::span<const std::int32_t> elimination_order; // the baker's, a permutation; empty if not stored
  std::span<const float> inertia;                  // per coarse vertex in [0, 1] (painted); empty: all 1
  // Per coarse vertex, its regions (issue 31; model.region_count() > 1);
  // empty: one region. The model holds them too (ShellModel::vertex_regions).
  std::span<const asset::RegionInfluences> region_weights;
  Vector<std::uint32_t> ring_offsets, ring_vertices;  // coarse one-rings (frames)
  // The fast CPU upsampler's layout of `upsample` (fast_upsample.h), built by
  // the first Instance of this level that uses it and shared by all of them.
  LazyUpsampleLayout fast_upsample;
};

// One part of the render mesh (a glTF primitive: one per material, as a
// rule): render vertices [first_vertex, first_vertex + vertex_count) of every
// output, and render triangles [first_triangle, first_triangle +
// triangle_count), whose indices stay within the part's vertices.
struct RenderPartView {
  std::string_view name;  // the material's name, else "primitive <index>"; empty for the implicit whole part
  std::uint32_t first_vertex = 0, vertex_count = 0;
  std::uint32_t first_triangle = 0, triangle_count = 0;
  std::int32_t source_index = -1;  // the primitive's index in its glTF mesh; -1 if none
};

class SHELLIK_API Asset {
 public:
  // kOutOfMemory when the installed Allocator has no block (allocator.h).
  static Status open(std::span<const std::byte> blob, Asset* out);

  std::uint32_t version() const { return container_.version(); }
  std::uint32_t render_vertex_count() const { return info_.render_vertex_count; }
  std::uint32_t render_triangle_count() const { return info_.render_triangle_count; }
  std::uint32_t shell_vertex_count() const { return info_.shell_vertex_count; }
  std::uint32_t example_count() const { return info_.example_count; }
  std::uint32_t level_count() const { return info_.level_count; }
  std::uint32_t handle_count() const { return info_.handle_count; }
  double bbox_diagonal() const { return info_.bbox_diagonal; }
  // What wrote the asset ("shellik 0.1.0"); empty for assets without the
  // writer section (baked before it existed).
  std::string_view writer() const { return {writer_.data(), writer_.size()}; }

  std::string_view example_name(std::uint32_t example) const;
  std::string_view handle_name(std::uint32_t handle) const;
  asset::HandleKind handle_kind(std::uint32_t handle) const;
  // The handle's entries in the handle-vertex list: shell vertices here, and
  // level(l).handle_vertices[first + k] the same vertices on level l.
  std::uint32_t handle_first_vertex(std::uint32_t handle) const { return handles_[handle].first_vertex; }
  std::span<const std::uint32_t> handle_shell_vertices(std::uint32_t handle) const;
  // The handle of that name, or -1.
  std::int32_t find_handle(std::string_view name) const;

  // The render mesh's parts, in vertex order (at least one: an asset baked
  // from a single-part mesh, or before parts were stored, has one part that
  // is the whole mesh). Split positions and normals per part with them.
  std::uint32_t render_part_count() const;
  RenderPartView render_part(std::uint32_t part) const;

  const AssetLevel& level(std::uint32_t l) const { return *levels_[l]; }
  std::span<const Float4> render_rest() const { return render_rest_; }
  std::span<const std::uint32_t> render_triangles() const { return render_triangles_; }  // 3 per triangle
  std::span<const std::uint32_t> render_to_shell() const { return render_to_shell_; }
  const asset::Container& container() const { return container_; }

 private:
  static Status open_checked(std::span<const std::byte> blob, Asset* out);

  asset::Container container_;
  asset::AssetInfo info_{};
  std::span<const char> strings_;
  std::span<const char> writer_;
  std::span<const asset::NameRef> example_names_;
  std::span<const asset::HandleRecord> handles_;
  std::span<const asset::RenderPartRecord> render_parts_;  // empty: one implicit part
  std::span<const std::uint32_t> handle_vertices_;
  std::span<const Float4> render_rest_;
  std::span<const std::uint32_t> render_triangles_, render_to_shell_;
  Vector<std::unique_ptr<AssetLevel>> levels_;  // stable addresses: instances point here
};

}  // namespace shellik

// Everything a bake produces, before and while it becomes the .shk bytes
// (runtime/include/shellik/asset_schema.h): the one place that knows how the
// baker's results map onto sections.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "shellik/baker/weld.h"
#include "shellik/shell_model.h"
#include "shellik/status.h"
#include "shellik/upsample.h"

namespace shellik::baker {

struct BakeOutput {
  struct Handle {
    std::string name;
    std::vector<std::uint32_t> shell_vertices;  // sorted, unique
    bool frozen = false;
  };
  struct Level {
    ShellModel model;
    std::vector<std::uint32_t> shell_vertex;  // per coarse vertex
    std::vector<Influences> influences;       // per shell vertex
    std::vector<Float4> detail;               // example-major
    std::vector<Float4> coarse_rest;
    Vector<std::uint32_t> ring_offsets, ring_vertices;  // build_one_rings fills them
  };

  const PoseSet* render = nullptr;
  const WeldedMesh* welded = nullptr;
  std::span<const std::int32_t> welded_vertex;  // per shell vertex: the welded vertex it copies (manifold_shell.h)
  double bend_drop_margin = 0.3;
  std::vector<float> shell_inertia;  // per shell vertex in [0, 1], or empty: no inertia section
  std::vector<Handle> handles;
  std::vector<Level> levels;

  // Shell-side arrays shared by the levels, made on first use.
  std::vector<Float4> shell_rest;
  std::vector<std::uint32_t> shell_triangles, vertex_triangle_offsets, vertex_triangles;

  // Fills the level's coarse rest and one-rings (and the shell arrays).
  void finish_level_geometry(Level* level);
  // Views of a level as the upsampler reads it (valid while *this lives).
  UpsampleData upsample_view(const Level& level) const;
  // Serialises everything; section_bytes gets the size of each kind of section.
  Status write(std::vector<std::byte>* bytes, std::vector<std::pair<std::string, std::size_t>>* section_bytes) const;
};

}  // namespace shellik::baker

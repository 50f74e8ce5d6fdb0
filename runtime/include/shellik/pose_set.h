// A base mesh and its example poses with one connectivity: what an artist
// hands over, what the content generators make and what importers return.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "shellik/types.h"

namespace shellik {

// A contiguous piece of the render mesh that an engine draws on its own: one
// glTF primitive (a game mesh has one per material). Importers that merge
// several primitives into one render mesh list them here, in vertex order; the
// asset keeps the list so that the runtime's outputs split back per part.
struct RenderPart {
  std::string name;                  // the primitive's material name, else "primitive <index>"
  std::uint32_t first_vertex = 0, vertex_count = 0;
  std::uint32_t first_triangle = 0, triangle_count = 0;
  std::int32_t source_index = -1;    // the primitive's index in its glTF mesh; -1: not from one
};

struct PoseSet {
  std::vector<Vec3> rest;                   // the base (reference) pose
  std::vector<Triangle> triangles;          // shared by every pose
  std::vector<std::vector<Vec3>> examples;  // each the size of rest
  std::vector<std::string> names;           // one per example (may be empty strings)
  // Empty: the whole mesh is one part. Otherwise the parts tile the vertices
  // and the triangles in order, and each part's triangles use its own
  // vertices only (the baker checks it).
  std::vector<RenderPart> parts;
};

}  // namespace shellik

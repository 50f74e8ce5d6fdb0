// Generated meshes that are not closed manifolds in one piece (issue 16): the
// cases a baker meets in game characters, each with example poses from smooth
// deformations of the whole space (so every piece moves consistently and a
// glued piece has a true position in every pose).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "shellik/pose_set.h"

namespace shellik::testing {

struct BadMeshCase {
  std::string name;
  PoseSet poses;                     // rest, three examples ("bend", "twist", "taper")
  std::vector<std::int32_t> handles; // two render vertices far apart (a point handle each)
  std::int32_t expected_cut_edges = 0;   // non-manifold or flipped edges the baker must report
  std::int32_t expected_components = 1;  // pieces after the split
};

// The examples of every case: p ↦ bend / twist / taper of p, smooth in space.
std::vector<Vec3> deform(const std::vector<Vec3>& rest, int example);

// Two closed boxes sharing an edge; sharing a vertex; a box with a fin (a
// one-sided sheet standing on its top face); a sheet with a wall on it (a
// T-junction); a box with a hole (two triangles missing); a box with one
// triangle flipped.
std::vector<BadMeshCase> bad_mesh_cases();

// The content creature (coarse) with two eyes inside its head and a hat just
// above it, each a separate closed piece, as three render parts. The pieces'
// true positions in every example and gallop frame follow the head's rigid
// motion (fitted to the head vertices near them). `body_vertices` is the
// creature's count: the pieces' vertices come after.
struct PartedCreature {
  PoseSet poses;
  std::vector<std::vector<Vec3>> gallop;  // the true gallop, every vertex
  std::array<std::int32_t, 4> feet{};
  std::int32_t body_vertices = 0;
  std::vector<std::int32_t> head;         // creature vertices of the head (the pieces' reference)
};
PartedCreature parted_creature();

}  // namespace shellik::testing

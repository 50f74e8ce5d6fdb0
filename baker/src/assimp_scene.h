// An Assimp scene copied into plain, checked arrays, and its evaluation at
// any (animation, time): the one place the baker touches aiScene. The copy
// is made once per import and checked (indices, finite values), so that the
// evaluators cannot read out of bounds whatever the file held.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "shellik/pose_set.h"
#include "shellik/status.h"
#include "shellik/types.h"

struct aiScene;

namespace shellik::baker::detail {

struct AssimpNode {
  std::string name;
  int parent = -1;                   // an earlier node, or -1 for the root
  Eigen::Matrix4d local = Eigen::Matrix4d::Identity();
};

struct AssimpBone {
  int node = -1;                     // the node that moves it
  Eigen::Matrix4d offset = Eigen::Matrix4d::Identity();  // mesh space to bone space at bind
};

// One mesh as one node shows it.
struct AssimpPart {
  std::string name;                  // "<node>/<mesh>"
  int node = 0;
  std::int32_t mesh_index = 0;
  std::vector<Vec3> positions;       // the mesh's own frame
  std::vector<Triangle> triangles;   // part-local indices
  std::vector<AssimpBone> bones;
  // Per vertex, its (bone, weight) pairs in CSR form; empty when unskinned.
  std::vector<std::uint32_t> influence_begin;
  std::vector<std::pair<std::uint32_t, double>> influences;
  // Per vertex, the first vertex of the part at the bit-identical position:
  // skinned, the copies at a UV or normal seam pose as that one, so that the
  // seam stays closed (the baker welds the shell by bit-identical position)
  // even where an exporter gave the copies different weights.
  std::vector<std::uint32_t> seam_leader;
  // Morph targets: absolute positions (empty entry: the target moves nothing).
  std::vector<std::vector<Vec3>> targets;
  std::vector<std::string> target_names;
};

template <class T>
struct AssimpKey {
  double time = 0;                   // ticks
  T value;
};

struct AssimpChannel {
  int node = -1;
  std::vector<AssimpKey<Vec3>> positions, scalings;
  std::vector<AssimpKey<Eigen::Quaterniond>> rotations;
};

struct AssimpAnimation {
  std::string name;
  double ticks_per_second = 25;
  double first_tick = 0, last_tick = 0;  // over every key
  std::vector<AssimpChannel> channels;
};

struct AssimpModel {
  std::vector<AssimpNode> nodes;     // depth first: a parent before its children
  std::vector<AssimpPart> parts;     // node order
  std::vector<AssimpAnimation> animations;
  std::vector<std::string> notes;    // what was left out while copying
  // From the file's metadata, when it says (FBX).
  double unit_scale = 1;             // metres per unit
  int up_axis = -1, up_sign = 1;     // 0 x, 1 y, 2 z; -1: not said

  std::size_t vertex_count() const;
};

// Copies `scene` (already read by Assimp with aiProcess_Triangulate). `file`
// is the name shown in messages.
Status copy_assimp_scene(const aiScene& scene, const std::string& file, AssimpModel* out);

// Every part's positions in the scene root's frame, concatenated in part
// order: the nodes at animation `animation`'s time `seconds` (-1: every node
// at its own transform), skinned parts through their bones, morph target
// `target` (-1: none) in place of the mesh's positions.
Status pose_assimp_model(const AssimpModel& model, int animation, double seconds, int target,
                         std::vector<Vec3>* positions);

}  // namespace shellik::baker::detail

// Skinned glTF import: the baker evaluates a glTF 2.0 skin and its animations
// itself and samples named clips at given times into example poses. Offline
// code, with import.h's rules: it allocates freely, never throws across the
// API, never crashes or reads out of bounds on malformed input, and every
// failure is a Status whose message names the file, the element and the
// problem.
//
// The skinning follows glTF 2.0 (§3.7.3): a skinned mesh ignores its node's
// own transform, and joint j's matrix is
//   J_j = inverse(global(mesh node)) · global(joints[j]) · inverseBindMatrices[j]
// so that a vertex p (POSITION) becomes Σ_i w_i · J_{joint_i} · p, expressed
// in the mesh node's frame (the frame the node's transform would take to the
// world). global(n) is the product of the local matrices T · R · S (or the
// node's `matrix`) from the scene root down to n, each with the clip's
// channels applied at the sampled time. Every position this file returns is in
// that mesh-node frame.
#pragma once

#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "shellik/pose_set.h"
#include "shellik/status.h"
#include "shellik/types.h"

namespace shellik::baker {

// How many evenly spaced times a clip gets when its ClipSample names neither
// times nor a frame step (or when SkinnedImportOptions::samples is empty).
inline constexpr int kDefaultSamplesPerClip = 8;

// The times at which one clip is sampled. One of:
//   - times non-empty: exactly these (seconds on the glTF timeline);
//   - every_n_frames > 0: start, start + N/fps, start + 2N/fps, ... <= end;
//   - neither: kDefaultSamplesPerClip times start + k (end - start) / 8,
//     k = 0..7 (the end itself is left out: looping clips end where they start;
//     a clip whose keys all share one time gives that one time).
// start and end are the clip's first and last keyframe times (over all of its
// samplers). A requested time must lie in [0, end] (up to 1e-6 s): before a
// channel's first key, or after its last, glTF holds the first or last value,
// so t = 0 is valid for a clip whose keys start later; beyond end is refused
// rather than clamped (it is most likely a typo in the bake description).
struct ClipSample {
  std::string clip;           // the animation's name; "#<index>" names animations[index]
  std::vector<double> times;  // seconds
  int every_n_frames = 0;     // frame step, with fps
  double fps = 30.0;          // frames per second for every_n_frames
};

// Which pose becomes PoseSet::rest.
enum class SkinnedRest {
  kScenePose,  // the skin evaluated with every node at its own TRS/matrix (no animation)
  kBindPose,   // the mesh's POSITION as stored (the pose the inverse bind matrices bind)
};

struct SkinnedImportOptions {
  std::vector<ClipSample> samples;  // empty: every animation, default times (see ClipSample)
  int mesh_node = -1;               // a node index; -1: the first node with both mesh and skin
  SkinnedRest rest = SkinnedRest::kScenePose;
};

// One animation of the file.
struct ClipInfo {
  std::string name;  // the animation's name, or "animation_<index>" when it has none
  double start = 0;  // first keyframe time over the clip's samplers (seconds)
  double end = 0;    // last keyframe time
};

// A node's local transform split into glTF's parts.
struct NodeTrs {
  Vec3 translation = Vec3::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Vec3 scale = Vec3::Ones();
};

// One joint influence of a vertex, after renormalisation.
struct JointInfluence {
  std::int32_t joint = 0;  // index into the skin's joints
  double weight = 0;       // > 0; a vertex's weights sum to 1
};

// A loaded skinned mesh with its node hierarchy and animations, evaluable at
// any (clip, time). Everything is copied out of the file and validated at
// load; the evaluators only fail on a bad clip index or a non-finite time or
// result. Immutable after load, so it can be shared between threads; a
// moved-from SkinnedGltf may only be assigned to or destroyed.
//
// The mesh's primitives are merged into one vertex and triangle list in file
// order (primitive k's indices are offset by the vertex counts before it);
// each primitive must be TRIANGLES with POSITION (FLOAT VEC3), JOINTS_0
// (UNSIGNED_BYTE / SHORT VEC4) and WEIGHTS_0 (FLOAT, or normalised
// UNSIGNED_BYTE / SHORT VEC4); JOINTS_1 / WEIGHTS_1 are used when present.
// Zero weights are dropped (their joint index is not checked) and the rest
// renormalised to sum 1. Morph targets and `weights` animation channels are
// ignored. Animation samplers: LINEAR (slerp on the shorter arc for
// rotations), STEP and CUBICSPLINE (Hermite with the in/out tangents scaled by
// the key interval; rotations normalised after), held at the first and last
// key; rotation outputs may be FLOAT or normalised integers.
class SkinnedGltf {
 public:
  SkinnedGltf();
  ~SkinnedGltf();
  SkinnedGltf(SkinnedGltf&&) noexcept;
  SkinnedGltf& operator=(SkinnedGltf&&) noexcept;

  // Loads `path` (.glb or .gltf, by magic bytes, as import_pose_set_gltf) and
  // the skinned mesh of node `mesh_node` (-1: the first node with a mesh and a
  // skin), merged with the meshes of every other node that has the same skin,
  // in node order (each primitive a render part; see parts()). Error codes:
  //   kInvalidArgument   unreadable or malformed file; no skinned mesh node (or
  //                      the named node has no mesh or skin); a node hierarchy
  //                      that is not a forest; a wrongly typed, counted or
  //                      out-of-bounds accessor; a primitive that is not
  //                      TRIANGLES or lacks POSITION / JOINTS_0 / WEIGHTS_0; a
  //                      negative weight or a vertex whose weights sum to 0;
  //                      keyframe times that do not increase; an animation
  //                      channel on a node that has a matrix
  //   kIndexOutOfRange   a triangle index, a joint index (of a non-zero
  //                      weight), or a node index (skin joint, channel target,
  //                      child) that does not exist
  //   kNonFiniteInput    NaN or Inf in a position, weight, matrix, TRS value or
  //                      keyframe
  //   kEmptyMesh         no vertices or no triangles
  // On failure *out is left unchanged.
  static Status load(const std::string& path, int mesh_node, SkinnedGltf* out);

  const std::string& file() const;  // the path as shown in messages
  int mesh_node() const;
  const std::vector<int>& mesh_nodes() const;  // mesh_node(), then the other nodes merged
  std::size_t node_count() const;
  const std::vector<std::string>& node_names() const;  // "" for unnamed nodes
  const std::vector<int>& joints() const;              // node index of each skin joint
  const std::vector<Vec3>& bind_positions() const;     // POSITION, merged
  const std::vector<Triangle>& triangles() const;
  const std::vector<RenderPart>& parts() const;       // one per primitive, in vertex order
  std::span<const JointInfluence> influences(std::size_t vertex) const;
  const std::vector<ClipInfo>& clips() const;
  // The index of the clip called `name` (or "#<index>"), or -1. Names are
  // matched exactly; the first of equally named animations wins.
  int find_clip(std::string_view name) const;

  // The evaluators: clip -1 is the scene pose (every node at its own
  // transform); clip >= 0 applies that animation at `time`, which may be any
  // finite number (values hold before the first and after the last key).
  // Errors: kInvalidArgument (clip index, non-finite time, a node with a
  // matrix asked for its TRS, a singular mesh-node transform), kNonFiniteInput
  // (a result that overflowed).
  Status node_trs(int clip, double time, int node, NodeTrs* out) const;
  Status node_globals(int clip, double time, std::vector<Eigen::Matrix4d>* globals) const;
  Status joint_matrices(int clip, double time, std::vector<Eigen::Matrix4d>* matrices) const;
  Status skin(int clip, double time, std::vector<Vec3>* positions) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Loads a skinned glTF and samples its clips into a PoseSet:
//   - rest: options.rest (by default the scene pose, see SkinnedRest);
//   - triangles: the merged primitives' (see SkinnedGltf);
//   - one example per (clip, time), in the order of options.samples and of
//     each one's times, named "<clip>@<time with 3 decimals>" ("Walk@0.500").
// Error codes: SkinnedGltf::load's, and
//   kInvalidArgument   a clip name that does not exist (the message lists the
//                      clips that do), a time outside [0, end] or not finite,
//                      every_n_frames < 0, an fps that is not a finite
//                      positive number, a file without animations (when
//                      samples is empty)
//   kNonFiniteInput    a pose with NaN or Inf (an overflowing transform)
// On failure *out is left unchanged.
Status import_pose_set_skinned(const std::string& path, const SkinnedImportOptions& options,
                               PoseSet* out);

}  // namespace shellik::baker

// The project's own quadruped: a procedurally generated creature with a body,
// a neck and head (with ears), a tail and four legs with paws, standing on the
// ground plane y = 0 (up = +y, forward = +z, its left = +x, like the Sumner
// lion), and example poses for the example-driven IK demo.
//
// How it is made (deterministic, no randomness):
//   1. A signed distance field: tapered capsules and ellipsoids blended with
//      a polynomial smooth minimum, cut flat at y = 0 by a smooth maximum, so
//      the paws have flat soles on the ground.
//   2. Marching tetrahedra on a regular grid (no ambiguous cases: a closed
//      2-manifold), then isotropic remeshing (split, collapse, flip, tangential
//      relaxation, each vertex projected back onto the field's zero set).
//   3. Example poses by linear blend skinning with an internal rig (bones for
//      the neck, head, tail and each leg's three segments). Each vertex's
//      weights come from its signed distances to the primitives (a soft
//      minimum: the same blend that shaped the surface), so joints bend
//      smoothly. The rig stays inside the generator: the poses are plain
//      vertex positions with the rest pose's connectivity.
//   4. Optionally, a true gallop by the same rig (Creature::gallop): frames of
//      one periodic cycle, a ground truth for the creature's own motion.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "shellik/pose_set.h"

namespace shellik::content {

struct CreatureParams {
  // Target edge length of the remeshed surface (the creature is about 3.1
  // long): 0.04 gives about 4,400 vertices. Must be in [0.02, 0.2].
  double edge_length = 0.04;
  std::int32_t remesh_iterations = 8;  // in [1, 50]
  // Frames of the true gallop (Creature::gallop), in [0, 1000]; 0: none.
  std::int32_t gallop_frames = 24;
};

struct Creature {
  // Rest pose and the examples, in this order:
  //   "gallop_extend"  front legs reach forward, hind legs push back
  //   "gallop_gather"  front legs sweep back, hind legs reach forward under the belly
  //   "neck_raised"    neck lifted, head held level
  //   "tail_curled"    tail curled up over the back
  //   "front_lift"     front legs folded at the wrist, paws lifted (the swing)
  //   "hind_lift"      hind legs folded at the hock, paws lifted (the swing)
  PoseSet poses;
  // The four foot handles (the contact vertex under each paw, from
  // lowest_vertex_per_quadrant): front-left, front-right, back-left, back-right.
  std::array<std::int32_t, 4> feet{};
  // A patch of vertices on top of the back: the frozen "torso" region.
  std::vector<std::int32_t> torso;
  // The painted inertia per rest vertex (issue 25, the "_INERTIA" attribute
  // of creature.glb): on the tail, the vertex's skin weight on the three tail
  // bones (1 along the tail, 0 on the body, blended where it meets the rump);
  // on the ears, a smooth ramp from 0 where an ear leaves the head to 1 at
  // its tip; 0 everywhere else.
  std::vector<float> inertia;
  // The tip of each ear (left, right): its vertex farthest along the ear.
  std::array<std::int32_t, 2> ear_tips{};
  double body_length = 0;  // extent of the rest pose along +z (nose to tail tip)
  double leg_length = 0;   // shoulder and hip pivot height above the ground
  // One cycle of a rotary gallop posed by the rig (linear blend skinning, as
  // the examples), in place (no forward travel): frame f is at phase
  // f / gallop_frames of a smooth periodic motion, so the cycle closes on
  // frame 0. Each frame is a full vertex list with the rest connectivity.
  // Footfalls and stance as make_gallop_track's (back-left touches down at
  // phase 0, then back-right, front-right, front-left; 40% stance). The body
  // bobs and pitches a little; the paws in stance rest flat on the ground
  // (y = 0, up to the skinning's blend) and slide back under the body; in the
  // air the legs fold (about front_lift, hind_lift) and swing between about
  // gallop_gather and gallop_extend. The neck, head and tail bob and sway.
  std::vector<std::vector<Vec3>> gallop;
};

// Invalid parameters give an empty Creature (no vertices).
Creature make_creature(const CreatureParams& params = {});

// The names of the foot handles, in Creature::feet order.
inline constexpr std::array<const char*, 4> kFootHandleNames = {"foot_fl", "foot_fr", "foot_bl", "foot_br"};

}  // namespace shellik::content

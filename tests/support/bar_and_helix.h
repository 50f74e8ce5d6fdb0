// A morph-target glTF binary of the project's own with two primitives: the
// content library's bar and helix (the helix 3 along +x) as primitives 0 and
// 1 of mesh 0 "BarAndHelix", sharing three morph targets ("first", "second",
// "third": each shape's first three examples), shown by node 0. With
// `second_mesh`, a mesh 1 "HelixOnly" (the helix primitive alone, its own
// accessors, its own target names, so not merged by default) shown by
// node 1. With `shared_mesh`, a further mesh "Cap" (the bar again) with
// mesh 0's target names, which the importer merges after mesh 0, shown by
// two nodes: its instances land at bar + cap_shift and bar + cap_shift2 in
// mesh 0's frame. The twin, without shared data, of the tests on
// MorphStressTest (one mesh, two primitives, eight targets).
#pragma once

#include <vector>

#include "shellik/pose_set.h"

namespace shellik::testing {

struct BarAndHelix {
  PoseSet bar;    // the bar and its first three examples
  PoseSet helix;  // the helix, moved, and its three examples
  std::vector<unsigned char> glb;
  Vec3 cap_shift = Vec3::Zero(), cap_shift2 = Vec3::Zero();  // Cap's two instances (nodes CapNode, CapNode2)
};

BarAndHelix bar_and_helix_glb(bool second_mesh = false, bool shared_mesh = false);

}  // namespace shellik::testing

// A base mesh and its example poses with one connectivity: what an artist
// hands over, what the content generators make and what importers return.
#pragma once

#include <string>
#include <vector>

#include "shellik/types.h"

namespace shellik {

struct PoseSet {
  std::vector<Vec3> rest;                   // the base (reference) pose
  std::vector<Triangle> triangles;          // shared by every pose
  std::vector<std::vector<Vec3>> examples;  // each the size of rest
  std::vector<std::string> names;           // one per example (may be empty strings)
};

}  // namespace shellik

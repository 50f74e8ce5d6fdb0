// Small meshes and helpers the tests share.
#pragma once

#include <array>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "shellik/pose_set.h"

namespace shellik::testing {

// Path of a file under the shared data folder, or "" if it does not exist.
std::string shared_data_file(const std::string& relative);

// The project's own pose sets that the suites over the Sumner quadrupeds also
// run on, as the build writes them (SHELLIK_CONTENT_DIR, content/): the
// creature (content/src/creature.cpp), its rest mesh and six examples as
// morph targets; the gallop, the same rest mesh with four frames of the
// creature's true gallop; and the bar and the helix (content/src/shapes.cpp)
// with their bends, twists and stretches. The bar and the helix lie along z:
// their "feet" (the lowest vertex of each quadrant, as for a quadruped) are
// four vertices on the underside, which serve as handles all the same.
inline constexpr const char* kCreaturePoseSet = "creature.glb";
inline constexpr const char* kGallopPoseSet = "gallop.glb";
inline constexpr const char* kBarPoseSet = "bar.glb";
inline constexpr const char* kHelixPoseSet = "helix.glb";
inline constexpr std::array<const char*, 2> kOwnQuadrupeds = {kCreaturePoseSet, kGallopPoseSet};
inline constexpr std::array<const char*, 4> kOwnPoseSets = {kCreaturePoseSet, kGallopPoseSet, kBarPoseSet,
                                                            kHelixPoseSet};

// The test-name suffix for one of kOwnPoseSets: "creature", "gallop", "bar", "helix".
inline std::string own_pose_set_name(const ::testing::TestParamInfo<const char*>& info) {
  const std::string file(info.param);
  return file.substr(0, file.find('.'));
}

// Path of a pose-set glb for those suites: one of kOwnPoseSets gives the
// build's generated file (no real data), any other name the file under the
// shared data folder's poses/ (noted as real data; "" if it does not exist).
std::string pose_set_file(const std::string& name);

// A closed, outward-oriented icosphere of the given radius (12, 42, 162, 642... vertices).
PoseSet icosphere(int subdivisions, double radius = 1.0);

// positions + uniform noise in [-amount, amount]^3 (deterministic for a seed).
std::vector<Vec3> jitter(const std::vector<Vec3>& positions, double amount, std::uint32_t seed);

// x -> R x + t for a rotation R given as axis-angle.
std::vector<Vec3> rigid_transform(const std::vector<Vec3>& positions, const Vec3& axis,
                                  double angle, const Vec3& translation);

}  // namespace shellik::testing

// Small meshes and helpers the tests share.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "shellik/pose_set.h"

namespace shellik::testing {

// Path of a file under the shared data folder, or "" if it does not exist.
std::string shared_data_file(const std::string& relative);

// A closed, outward-oriented icosphere of the given radius (12, 42, 162, 642... vertices).
PoseSet icosphere(int subdivisions, double radius = 1.0);

// positions + uniform noise in [-amount, amount]^3 (deterministic for a seed).
std::vector<Vec3> jitter(const std::vector<Vec3>& positions, double amount, std::uint32_t seed);

// x -> R x + t for a rotation R given as axis-angle.
std::vector<Vec3> rigid_transform(const std::vector<Vec3>& positions, const Vec3& axis,
                                  double angle, const Vec3& translation);

}  // namespace shellik::testing

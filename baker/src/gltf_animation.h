// glTF 2.0 animation sampler evaluation (§3.11, Appendix C), free of tinygltf:
// the skinned importer copies keyframes into a Sampler and evaluates it here.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include <Eigen/Geometry>

namespace shellik::baker::detail {

enum class Interpolation { kLinear, kStep, kCubicSpline };

// One sampler's keyframes. `input` holds strictly increasing finite times;
// `output` holds `width` doubles per element: one element per key for LINEAR
// and STEP, three (in-tangent, value, out-tangent) for CUBICSPLINE. Rotations
// (width 4) are quaternions stored x, y, z, w as in glTF.
struct Sampler {
  std::vector<double> input;
  std::vector<double> output;
  std::size_t width = 0;  // 3 (translation, scale) or 4 (rotation)
  bool rotation = false;
  Interpolation interpolation = Interpolation::kLinear;
};

// The sampler's value at `time` into value[0 .. width): the first key's value
// at or before the first key, the last key's at or after the last key.
// Rotations come back normalised (x, y, z, w); LINEAR rotations are slerped on
// the shorter arc. Requires a validated sampler (non-empty, counts matching).
void evaluate(const Sampler& sampler, double time, std::array<double, 4>* value);

// Spherical linear interpolation on the shorter arc, normalised.
Eigen::Quaterniond slerp_shortest(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b,
                                  double s);

}  // namespace shellik::baker::detail

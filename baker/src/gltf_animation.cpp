// glTF animation sampler evaluation; see gltf_animation.h.
#include "gltf_animation.h"

#include <algorithm>
#include <cmath>

namespace shellik::baker::detail {
namespace {

// The element of key k: for CUBICSPLINE part 0 = in-tangent, 1 = value,
// 2 = out-tangent; other interpolations have only part 1's slot.
const double* element(const Sampler& s, std::size_t key, int part) {
  if (s.interpolation == Interpolation::kCubicSpline) {
    return s.output.data() + (3 * key + static_cast<std::size_t>(part)) * s.width;
  }
  return s.output.data() + key * s.width;
}

Eigen::Quaterniond quaternion(const double* xyzw) {
  return Eigen::Quaterniond(xyzw[3], xyzw[0], xyzw[1], xyzw[2]);  // Eigen takes w first
}

void store(const Eigen::Quaterniond& q, std::array<double, 4>* value) {
  (*value)[0] = q.x();
  (*value)[1] = q.y();
  (*value)[2] = q.z();
  (*value)[3] = q.w();
}

void copy_key(const Sampler& s, std::size_t key, std::array<double, 4>* value) {
  const double* v = element(s, key, 1);
  for (std::size_t c = 0; c < s.width; ++c) (*value)[c] = v[c];
}

void normalise_rotation(std::array<double, 4>* value) {
  const double n = std::sqrt((*value)[0] * (*value)[0] + (*value)[1] * (*value)[1] +
                             (*value)[2] * (*value)[2] + (*value)[3] * (*value)[3]);
  if (n > 0.0) {
    for (double& c : *value) c /= n;
  } else {
    *value = {0.0, 0.0, 0.0, 1.0};
  }
}

}  // namespace

Eigen::Quaterniond slerp_shortest(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b,
                                  double s) {
  Eigen::Quaterniond q0 = a.normalized();
  Eigen::Quaterniond q1 = b.normalized();
  double d = q0.dot(q1);
  if (d < 0.0) {
    q1.coeffs() = -q1.coeffs();
    d = -d;
  }
  Eigen::Quaterniond r;
  if (d > 1.0 - 1e-9) {
    r.coeffs() = (1.0 - s) * q0.coeffs() + s * q1.coeffs();  // nearly parallel: lerp
  } else {
    const double theta = std::acos(std::min(d, 1.0));
    const double sin_theta = std::sin(theta);
    r.coeffs() = (std::sin((1.0 - s) * theta) / sin_theta) * q0.coeffs() +
                 (std::sin(s * theta) / sin_theta) * q1.coeffs();
  }
  return r.normalized();
}

void evaluate(const Sampler& s, double time, std::array<double, 4>* value) {
  *value = {0.0, 0.0, 0.0, 0.0};
  const std::size_t n = s.input.size();
  if (n == 1 || time <= s.input.front()) {
    copy_key(s, 0, value);
  } else if (time >= s.input.back()) {
    copy_key(s, n - 1, value);
  } else {
    // input[k] <= time < input[k + 1]
    const auto upper = std::upper_bound(s.input.begin(), s.input.end(), time);
    const auto k = static_cast<std::size_t>(upper - s.input.begin()) - 1;
    const double t0 = s.input[k];
    const double dt = s.input[k + 1] - t0;
    const double u = (time - t0) / dt;
    switch (s.interpolation) {
      case Interpolation::kStep:
        copy_key(s, k, value);
        break;
      case Interpolation::kLinear:
        if (s.rotation) {
          store(slerp_shortest(quaternion(element(s, k, 1)), quaternion(element(s, k + 1, 1)), u),
                value);
        } else {
          const double* a = element(s, k, 1);
          const double* b = element(s, k + 1, 1);
          for (std::size_t c = 0; c < s.width; ++c) (*value)[c] = (1.0 - u) * a[c] + u * b[c];
        }
        break;
      case Interpolation::kCubicSpline: {
        // glTF 2.0 Appendix C: p(u) = (2u³ − 3u² + 1) v_k + (u³ − 2u² + u) dt b_k
        //                           + (−2u³ + 3u²) v_{k+1} + (u³ − u²) dt a_{k+1}
        const double u2 = u * u;
        const double u3 = u2 * u;
        const double h00 = 2 * u3 - 3 * u2 + 1;
        const double h10 = (u3 - 2 * u2 + u) * dt;
        const double h01 = -2 * u3 + 3 * u2;
        const double h11 = (u3 - u2) * dt;
        const double* v0 = element(s, k, 1);
        const double* b0 = element(s, k, 2);
        const double* v1 = element(s, k + 1, 1);
        const double* a1 = element(s, k + 1, 0);
        for (std::size_t c = 0; c < s.width; ++c) {
          (*value)[c] = h00 * v0[c] + h10 * b0[c] + h01 * v1[c] + h11 * a1[c];
        }
        break;
      }
    }
  }
  if (s.rotation) normalise_rotation(value);
}

}  // namespace shellik::baker::detail

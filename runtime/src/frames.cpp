#include "shellik/frames.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include "shellik/allocator.h"

namespace shellik {

void build_one_rings(const MeshTopology& topology, Vector<std::uint32_t>* ring_offsets,
                     Vector<std::uint32_t>* ring_vertices) {
  const auto n = static_cast<std::size_t>(topology.vertex_count());
  ring_offsets->assign(n + 1, 0);
  for (const EdgeStencil& e : topology.edges()) {
    ++(*ring_offsets)[static_cast<std::size_t>(e.p1) + 1];
    ++(*ring_offsets)[static_cast<std::size_t>(e.p2) + 1];
  }
  for (std::size_t v = 0; v < n; ++v) (*ring_offsets)[v + 1] += (*ring_offsets)[v];
  ring_vertices->assign(ring_offsets->back(), 0);
  Vector<std::uint32_t> fill(ring_offsets->begin(), ring_offsets->end() - 1);
  for (const EdgeStencil& e : topology.edges()) {
    (*ring_vertices)[fill[static_cast<std::size_t>(e.p1)]++] = static_cast<std::uint32_t>(e.p2);
    (*ring_vertices)[fill[static_cast<std::size_t>(e.p2)]++] = static_cast<std::uint32_t>(e.p1);
  }
}

void reset_frames(std::span<const Vec3> rest, std::span<CoarseFrame> frames) {
  for (std::size_t j = 0; j < frames.size() && j < rest.size(); ++j)
    frames[j] = {{0.0f, 0.0f, 0.0f, 1.0f},
                 {static_cast<float>(rest[j].x()), static_cast<float>(rest[j].y()), static_cast<float>(rest[j].z()), 0.0f}};
}

Status FrameFitJob::validate() const {
  const std::size_t n = rest.size();
  if (deformed.size() != n || frames.size() != n || ring_offsets.size() != n + 1)
    return Status::error(ErrorCode::kInvalidArgument,
                         "frame fit: %zu rest, %zu deformed, %zu frames, %zu ring offsets do not agree", n,
                         deformed.size(), frames.size(), ring_offsets.size());
  if (ring_offsets[n] != ring_vertices.size())
    return Status::error(ErrorCode::kInvalidArgument, "frame fit: ring table does not span its list");
  if (max_iterations < 1)
    return Status::error(ErrorCode::kInvalidArgument, "frame fit: max_iterations %d < 1", max_iterations);
  for (std::size_t v = 0; v < n; ++v)
    if (!deformed[v].allFinite() || !(deformed[v].cwiseAbs().maxCoeff() < 1e30))  // the frames are float
      return Status::error(ErrorCode::kNonFiniteInput, "frame fit: deformed vertex %zu is not finite (or beyond float range)", v);
  return Status::ok_status();
}

Status FrameFitJob::run() const {
  if (Status s = validate(); !s.ok()) return s;
  for (std::size_t j = 0; j < rest.size(); ++j) {
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    for (std::uint32_t k = ring_offsets[j]; k < ring_offsets[j + 1]; ++k) {
      const std::uint32_t o = ring_vertices[k];
      A += (deformed[o] - deformed[j]) * (rest[o] - rest[j]).transpose();
    }
    const CoarseFrame& previous = frames[j];
    Eigen::Quaterniond q(previous.rotation[3], previous.rotation[0], previous.rotation[1], previous.rotation[2]);
    if (!(q.norm() > 0.5)) q = Eigen::Quaterniond::Identity();  // garbage in: cold start
    q.normalize();
    const double scale = A.norm();
    if (scale > 0.0 && std::isfinite(scale)) {
      A /= scale;  // the iteration's ε is then relative
      if (cold_start) {
        const Eigen::JacobiSVD<Eigen::Matrix3d> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
        Eigen::Matrix3d U = svd.matrixU();
        if ((U * svd.matrixV().transpose()).determinant() < 0.0) U.col(2) = -U.col(2);
        q = Eigen::Quaterniond(Eigen::Matrix3d(U * svd.matrixV().transpose()));
        q.normalize();
      }
      for (std::int32_t it = 0; it < max_iterations; ++it) {
        const Eigen::Matrix3d R = q.toRotationMatrix();
        const Eigen::Vector3d torque =
            R.col(0).cross(A.col(0)) + R.col(1).cross(A.col(1)) + R.col(2).cross(A.col(2));
        const double denom = std::fabs(R.col(0).dot(A.col(0)) + R.col(1).dot(A.col(1)) + R.col(2).dot(A.col(2))) + 1e-9;
        const Eigen::Vector3d omega = torque / denom;
        const double angle = omega.norm();
        if (angle < 1e-7) break;
        q = Eigen::Quaterniond(Eigen::AngleAxisd(angle, omega / angle)) * q;
        q.normalize();
      }
    }
    // Keep the quaternion in the previous frame's hemisphere (q and −q are
    // the same rotation; a sign flip would break the GPU's blend between frames).
    const double same = q.x() * previous.rotation[0] + q.y() * previous.rotation[1] + q.z() * previous.rotation[2] +
                        q.w() * previous.rotation[3];
    if (same < 0.0) q.coeffs() = -q.coeffs();
    frames[j] = {{static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z()), static_cast<float>(q.w())},
                 {static_cast<float>(deformed[j].x()), static_cast<float>(deformed[j].y()),
                  static_cast<float>(deformed[j].z()), 0.0f}};
  }
  return Status::ok_status();
}

}  // namespace shellik

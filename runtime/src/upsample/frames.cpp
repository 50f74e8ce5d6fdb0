#include "shellik/frames.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include "shellik/allocator.h"
#include "upsample/rotation_lanes.h"

namespace shellik {

// The triangles' neighbours only: a glue edge ties a vertex to another part
// (or to a split copy's ring), which says nothing about how it turns.
void build_one_rings(const MeshTopology& topology, Vector<std::uint32_t>* ring_offsets,
                     Vector<std::uint32_t>* ring_vertices) {
  const auto n = static_cast<std::size_t>(topology.vertex_count());
  ring_offsets->assign(n + 1, 0);
  for (const EdgeStencil& e : topology.mesh_edges()) {
    ++(*ring_offsets)[static_cast<std::size_t>(e.p1) + 1];
    ++(*ring_offsets)[static_cast<std::size_t>(e.p2) + 1];
  }
  for (std::size_t v = 0; v < n; ++v) (*ring_offsets)[v + 1] += (*ring_offsets)[v];
  ring_vertices->assign(ring_offsets->back(), 0);
  Vector<std::uint32_t> fill(ring_offsets->begin(), ring_offsets->end() - 1);
  for (const EdgeStencil& e : topology.mesh_edges()) {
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
  for (std::size_t k = 0; k < ring_vertices.size(); ++k)
    if (ring_vertices[k] >= n)
      return Status::error(ErrorCode::kInvalidArgument, "frame fit: ring entry %zu names vertex %u of %zu", k,
                           ring_vertices[k], n);
  for (std::size_t v = 0; v < n; ++v)
    if (ring_offsets[v] > ring_offsets[v + 1])
      return Status::error(ErrorCode::kInvalidArgument, "frame fit: ring offsets decrease at vertex %zu", v);
  if (max_iterations < 1)
    return Status::error(ErrorCode::kInvalidArgument, "frame fit: max_iterations %d < 1", max_iterations);
  for (std::size_t v = 0; v < n; ++v)
    if (!deformed[v].allFinite() || !(deformed[v].cwiseAbs().maxCoeff() < 1e30))  // the frames are float
      return Status::error(ErrorCode::kNonFiniteInput, "frame fit: deformed vertex %zu is not finite (or beyond float range)", v);
  return Status::ok_status();
}

namespace {

// The ring's covariance A = Σ_k d_k r_kᵀ of vertex j (deformed edges d,
// rest edges r). Written out in nine sums: Eigen's `A += d * rᵀ` built each
// outer product on the stack with stores its next load could not forward
// from, which was 60% of the frame fit's time in a crowd (issue 24).
Eigen::Matrix3d ring_covariance(const FrameFitJob& job, std::size_t j) {
  double a[9] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  const Vec3 dj = job.deformed[j], rj = job.rest[j];
  for (std::uint32_t k = job.ring_offsets[j]; k < job.ring_offsets[j + 1]; ++k) {
    const std::uint32_t o = job.ring_vertices[k];
    const double d[3] = {job.deformed[o].x() - dj.x(), job.deformed[o].y() - dj.y(), job.deformed[o].z() - dj.z()};
    const double r[3] = {job.rest[o].x() - rj.x(), job.rest[o].y() - rj.y(), job.rest[o].z() - rj.z()};
    for (int row = 0; row < 3; ++row)
      for (int col = 0; col < 3; ++col) a[3 * row + col] += d[row] * r[col];
  }
  Eigen::Matrix3d A;
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col) A(row, col) = a[3 * row + col];
  return A;
}

// Vertex j into lane l: its covariance scaled to norm 1 (the iteration's ε
// is then relative) and its start, the previous rotation or, cold, the
// polar decomposition. A ring without a covariance keeps the previous one.
void load_lane(const FrameFitJob& job, std::size_t j, int l, detail::RotationLanes* lanes) {
  Eigen::Matrix3d A = ring_covariance(job, j);
  const CoarseFrame& previous = job.frames[j];
  Eigen::Quaterniond q(previous.rotation[3], previous.rotation[0], previous.rotation[1], previous.rotation[2]);
  if (!(q.norm() > 0.5)) q = Eigen::Quaterniond::Identity();  // garbage in: cold start
  q.normalize();
  const double scale = A.norm();
  const bool fit = scale > 0.0 && std::isfinite(scale);
  if (fit) {
    A /= scale;
    if (job.cold_start) {
      const Eigen::JacobiSVD<Eigen::Matrix3d> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
      Eigen::Matrix3d U = svd.matrixU();
      if ((U * svd.matrixV().transpose()).determinant() < 0.0) U.col(2) = -U.col(2);
      q = Eigen::Quaterniond(Eigen::Matrix3d(U * svd.matrixV().transpose()));
      q.normalize();
    }
  }
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) lanes->a[3 * r + c][l] = fit ? A(r, c) : 0.0;
  lanes->qx[l] = q.x();
  lanes->qy[l] = q.y();
  lanes->qz[l] = q.z();
  lanes->qw[l] = q.w();
  lanes->active[l] = fit ? 1.0 : 0.0;
}

void store_lane(const FrameFitJob& job, std::size_t j, int l, const detail::RotationLanes& lanes) {
  CoarseFrame& frame = job.frames[j];
  // Keep the quaternion in the previous frame's hemisphere (q and −q are
  // the same rotation; a sign flip would break the GPU's blend between frames).
  const double same = lanes.qx[l] * frame.rotation[0] + lanes.qy[l] * frame.rotation[1] +
                      lanes.qz[l] * frame.rotation[2] + lanes.qw[l] * frame.rotation[3];
  const double sign = same < 0.0 ? -1.0 : 1.0;
  frame = {{static_cast<float>(sign * lanes.qx[l]), static_cast<float>(sign * lanes.qy[l]),
            static_cast<float>(sign * lanes.qz[l]), static_cast<float>(sign * lanes.qw[l])},
           {static_cast<float>(job.deformed[j].x()), static_cast<float>(job.deformed[j].y()),
            static_cast<float>(job.deformed[j].z()), 0.0f}};
}

}  // namespace

Status FrameFitJob::run() const {
  if (Status s = validate(); !s.ok()) return s;
  constexpr auto kLanes = static_cast<std::size_t>(detail::kRotationLanes);
  for (std::size_t group = 0; group < rest.size(); group += kLanes) {
    const std::size_t count = std::min(kLanes, rest.size() - group);
    detail::RotationLanes lanes;
    for (std::size_t l = 0; l < kLanes; ++l) {
      // Past the end, a lane repeats the last vertex, inactive: it only fills the packet.
      load_lane(*this, group + std::min(l, count - 1), static_cast<int>(l), &lanes);
      if (l >= count) lanes.active[static_cast<Eigen::Index>(l)] = 0.0;
    }
    detail::refine_rotations(&lanes, max_iterations);
    for (std::size_t l = 0; l < count; ++l) store_lane(*this, group + l, static_cast<int>(l), lanes);
  }
  return Status::ok_status();
}

}  // namespace shellik

#include "shellik/frames.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include "shellik/allocator.h"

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
  if (max_iterations < 1)
    return Status::error(ErrorCode::kInvalidArgument, "frame fit: max_iterations %d < 1", max_iterations);
  for (std::size_t v = 0; v < n; ++v)
    if (!deformed[v].allFinite() || !(deformed[v].cwiseAbs().maxCoeff() < 1e30))  // the frames are float
      return Status::error(ErrorCode::kNonFiniteInput, "frame fit: deformed vertex %zu is not finite (or beyond float range)", v);
  return Status::ok_status();
}

namespace {

// H⁻¹ g with H = tr(B) I − sym(B), by a 3×3 Cholesky written out (Eigen's
// LLT was 3.6% of a crowd's frame); false where H is not positive definite.
bool newton_step(const Eigen::Matrix3d& B, double trace, const Eigen::Vector3d& g, Eigen::Vector3d* out) {
  const double h00 = trace - B(0, 0), h11 = trace - B(1, 1), h22 = trace - B(2, 2);
  const double h10 = -0.5 * (B(1, 0) + B(0, 1)), h20 = -0.5 * (B(2, 0) + B(0, 2)), h21 = -0.5 * (B(2, 1) + B(1, 2));
  if (!(h00 > 0.0)) return false;
  const double l00 = std::sqrt(h00), l10 = h10 / l00, l20 = h20 / l00;
  const double d1 = h11 - l10 * l10;
  if (!(d1 > 0.0)) return false;
  const double l11 = std::sqrt(d1), l21 = (h21 - l20 * l10) / l11;
  const double d2 = h22 - l20 * l20 - l21 * l21;
  if (!(d2 > 0.0)) return false;
  const double l22 = std::sqrt(d2);
  const double y0 = g.x() / l00, y1 = (g.y() - l10 * y0) / l11, y2 = (g.z() - l20 * y0 - l21 * y1) / l22;
  const double x2 = y2 / l22, x1 = (y1 - l21 * x2) / l11, x0 = (y0 - l10 * x1 - l20 * x2) / l00;
  *out = Eigen::Vector3d(x0, x1, x2);
  return out->allFinite();
}

}  // namespace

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
        // The rotation maximises f(R) = tr(RᵀA). With R' = exp([ω]×) R and
        // B = A Rᵀ, f(R') ≈ tr B + g·ω − ½ ωᵀ H ω, where g = axial(B − Bᵀ)
        // (Σ_i R_i × A_i, the torque of Müller et al.) and H = tr(B) I − sym(B).
        // Müller's step g / tr(B) replaces H by tr(B) I: it converges
        // linearly, at rate 1/2 on a flat one-ring (singular values s, s, 0),
        // and used to stop at the iteration cap (7.1 of 8 on average on the
        // creature's crowd, issue 15). Newton's step H⁻¹ g reaches the same
        // fixed point (g = 0) quadratically. Where H is not positive definite
        // or its step is more than 2.5x Müller's (far from the optimum, or a
        // degenerate ring whose H is singular), Müller's step is taken.
        const Eigen::Matrix3d R = q.toRotationMatrix();
        const Eigen::Matrix3d B = A * R.transpose();
        const Eigen::Vector3d torque(B(2, 1) - B(1, 2), B(0, 2) - B(2, 0), B(1, 0) - B(0, 1));
        const double trace = B.trace();
        Eigen::Vector3d omega = torque / (std::fabs(trace) + 1e-9);
        bool converging = false;  // omega is Newton's step
        if (trace > 0.0) {
          Eigen::Vector3d newton;
          if (newton_step(B, trace, torque, &newton) && newton.squaredNorm() <= 6.25 * omega.squaredNorm()) {
            omega = newton;
            converging = true;
          }
        }
        const double angle = omega.norm();
        if (angle < 1e-7) break;
        q = Eigen::Quaterniond(Eigen::AngleAxisd(angle, omega / angle)) * q;
        q.normalize();
        // After a Newton step of θ the next would be about θ² (quadratic
        // convergence): below 1e-4 rad it would be under the 1e-7 test above,
        // so the iteration that only confirms it is skipped.
        if (converging && angle < 1e-4) break;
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

#include "shellik/shell_model.h"

#include <cmath>
#include <numbers>

#include <Eigen/Geometry>

#include "shellik/features.h"
#include "shellik/rigid_fit.h"

namespace shellik {
namespace {

Status check_finite(std::span<const Vec3> points, const char* what, std::int32_t example) {
  for (std::size_t v = 0; v < points.size(); ++v)
    if (!points[v].allFinite())
      return example < 0 ? Status::error(ErrorCode::kNonFiniteInput,
                                         "%s: vertex %zu has a non-finite coordinate", what, v)
                         : Status::error(ErrorCode::kNonFiniteInput,
                                         "%s %d: vertex %zu has a non-finite coordinate", what,
                                         example, v);
  return Status::ok_status();
}

// Appends `pose` moved by the rigid motion that best aligns it with `target`.
void register_rigidly(std::span<const Vec3> pose, std::span<const Vec3> target, std::vector<Vec3>* out) {
  const Eigen::Isometry3d t = best_rigid_motion(pose, target);
  for (const Vec3& p : pose) out->push_back(t * p);
}

}  // namespace

Status ShellModel::build(const PoseSet& poses, ShellModel* out, double bend_drop_margin) {
  ShellModelDesc desc;
  desc.rest = poses.rest;
  desc.triangles = poses.triangles;
  desc.examples = poses.examples;
  desc.bend_drop_margin = bend_drop_margin;
  return build(desc, out);
}

Status ShellModel::build(const ShellModelDesc& desc, ShellModel* out) {
  if (out == nullptr) return Status::error(ErrorCode::kInvalidArgument, "output model is null");
  if (!std::isfinite(desc.bend_drop_margin) || desc.bend_drop_margin < 0.0 ||
      desc.bend_drop_margin >= std::numbers::pi)
    return Status::error(ErrorCode::kInvalidArgument,
                         "bend_drop_margin %g must lie in [0, pi)", desc.bend_drop_margin);
  ShellModel model;
  const auto n = static_cast<std::int32_t>(desc.rest.size());
  if (Status s = MeshTopology::build(n, desc.triangles, &model.topology_); !s.ok()) return s;
  if (Status s = check_finite(desc.rest, "rest pose", -1); !s.ok()) return s;
  for (std::size_t i = 0; i < desc.examples.size(); ++i) {
    if (desc.examples[i].size() != desc.rest.size())
      return Status::error(ErrorCode::kConnectivityMismatch,
                           "example %zu has %zu vertices, the base mesh has %zu", i,
                           desc.examples[i].size(), desc.rest.size());
    if (Status s = check_finite(desc.examples[i], "example", static_cast<std::int32_t>(i)); !s.ok())
      return s;
  }
  if (!desc.vertex_stiffness.empty()) {
    if (desc.vertex_stiffness.size() != desc.rest.size())
      return Status::error(ErrorCode::kInvalidArgument,
                           "vertex_stiffness has %zu values for %zu vertices",
                           desc.vertex_stiffness.size(), desc.rest.size());
    for (std::size_t v = 0; v < desc.vertex_stiffness.size(); ++v)
      if (!std::isfinite(desc.vertex_stiffness[v]) || desc.vertex_stiffness[v] <= 0.0)
        return Status::error(ErrorCode::kInvalidArgument,
                             "vertex_stiffness[%zu] = %g must be finite and > 0", v,
                             desc.vertex_stiffness[v]);
  }
  const auto& rest = desc.rest;
  for (std::size_t t = 0; t < desc.triangles.size(); ++t) {
    const Triangle& tri = desc.triangles[t];
    const double area = triangle_area(rest[static_cast<std::size_t>(tri[0])],
                                      rest[static_cast<std::size_t>(tri[1])],
                                      rest[static_cast<std::size_t>(tri[2])]);
    const double scale = (rest[static_cast<std::size_t>(tri[1])] - rest[static_cast<std::size_t>(tri[0])]).squaredNorm() +
                         (rest[static_cast<std::size_t>(tri[2])] - rest[static_cast<std::size_t>(tri[0])]).squaredNorm();
    if (!(area > 1e-12 * scale))
      return Status::error(ErrorCode::kDegenerateTriangle,
                           "triangle %zu (%d, %d, %d) has zero area in the rest pose", t, tri[0],
                           tri[1], tri[2]);
  }

  const auto k = static_cast<std::int32_t>(desc.examples.size());
  model.example_count_ = k;
  model.rest_.assign(rest.begin(), rest.end());
  model.example_positions_.reserve(rest.size() * static_cast<std::size_t>(k));
  for (const auto& example : desc.examples) register_rigidly(example, rest, &model.example_positions_);
  Eigen::AlignedBox3d box;
  for (const Vec3& p : rest) box.extend(p);
  model.bbox_diagonal_ = box.diagonal().norm();

  auto at = [](std::span<const Vec3> pts, std::int32_t v) -> const Vec3& {
    return pts[static_cast<std::size_t>(v)];
  };
  auto stiffness = [&](std::int32_t v) {
    return desc.vertex_stiffness.empty() ? 1.0 : desc.vertex_stiffness[static_cast<std::size_t>(v)];
  };
  const auto edges = model.topology_.edges();
  const std::size_t edge_count = edges.size();
  model.rest_length_.resize(edge_count);
  model.stretch_weight_.resize(edge_count);
  model.length_delta_.resize(edge_count * static_cast<std::size_t>(k));
  const double max_delta = std::numbers::pi - desc.bend_drop_margin;
  for (std::size_t e = 0; e < edge_count; ++e) {
    const EdgeStencil& s = edges[e];
    const double factor = 0.5 * (stiffness(s.p1) + stiffness(s.p2));
    const double length = edge_length(at(rest, s.p1), at(rest, s.p2));
    model.rest_length_[e] = length;
    model.stretch_weight_[e] = factor / (length * length);
    for (std::int32_t i = 0; i < k; ++i) {
      const auto& ex = desc.examples[static_cast<std::size_t>(i)];
      model.length_delta_[e * static_cast<std::size_t>(k) + static_cast<std::size_t>(i)] =
          edge_length(at(ex, s.p1), at(ex, s.p2)) - length;
    }
    if (!s.interior()) continue;
    const double theta = dihedral_angle(at(rest, s.p0), at(rest, s.p1), at(rest, s.p2), at(rest, s.p3));
    bool dropped = false;
    const std::size_t first_delta = model.angle_delta_.size();
    for (std::int32_t i = 0; i < k; ++i) {
      const auto& ex = desc.examples[static_cast<std::size_t>(i)];
      const double delta = wrap_angle(
          dihedral_angle(at(ex, s.p0), at(ex, s.p1), at(ex, s.p2), at(ex, s.p3)) - theta);
      if (std::abs(delta) > max_delta) dropped = true;
      model.angle_delta_.push_back(delta);
    }
    if (dropped) {
      model.angle_delta_.resize(first_delta);
      ++model.dropped_bend_count_;
      continue;
    }
    const double areas = triangle_area(at(rest, s.p0), at(rest, s.p1), at(rest, s.p2)) +
                         triangle_area(at(rest, s.p3), at(rest, s.p2), at(rest, s.p1));
    model.bend_edge_.push_back(static_cast<std::int32_t>(e));
    model.rest_angle_.push_back(theta);
    model.bend_weight_.push_back(factor * 3.0 * length * length / areas);
  }
  *out = std::move(model);
  return Status::ok_status();
}

}  // namespace shellik

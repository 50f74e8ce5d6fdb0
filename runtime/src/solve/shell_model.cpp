#include "shellik/shell_model.h"

#include <cmath>
#include <numbers>

#include <Eigen/Geometry>

#include "shellik/features.h"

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
  if (!std::isfinite(desc.glue_stiffness) || !(desc.glue_stiffness > 0.0))
    return Status::error(ErrorCode::kInvalidArgument, "glue_stiffness %g must be finite and > 0", desc.glue_stiffness);
  if (Status s = MeshTopology::build(n, desc.triangles, desc.glue_edges, &model.topology_); !s.ok()) return s;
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
  model.glue_.assign(desc.glue_edges.begin(), desc.glue_edges.end());
  model.example_positions_.reserve(rest.size() * static_cast<std::size_t>(k));
  // As given: the examples' common frame is the one thing that knows where the
  // body stands (the placement anchor, the fitted blend); the features do not
  // depend on it.
  for (const auto& example : desc.examples)
    model.example_positions_.insert(model.example_positions_.end(), example.begin(), example.end());
  model.make_example_offsets();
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
  const auto first_glue = static_cast<std::size_t>(model.topology_.mesh_edge_count());
  for (std::size_t e = 0; e < edge_count; ++e) {
    const EdgeStencil& s = edges[e];
    const double factor = 0.5 * (stiffness(s.p1) + stiffness(s.p2)) * (e >= first_glue ? desc.glue_stiffness : 1.0);
    const double length = edge_length(at(rest, s.p1), at(rest, s.p2));
    if (!(length > 1e-9 * model.bbox_diagonal_))
      return Status::error(ErrorCode::kDegenerateTriangle, "%s edge (%d, %d) has length %g in the rest pose",
                           e >= first_glue ? "glue" : "mesh", s.p1, s.p2, length);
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

ShellModelTables ShellModel::tables() const {
  ShellModelTables t;
  t.rest = rest_;
  t.triangles = topology_.triangles();
  t.glue_edges = glue_;
  t.example_count = example_count_;
  t.example_positions = example_positions_;
  t.rest_length = rest_length_;
  t.stretch_weight = stretch_weight_;
  t.length_delta = length_delta_;
  t.bend_edges = bend_edge_;
  t.rest_angle = rest_angle_;
  t.bend_weight = bend_weight_;
  t.angle_delta = angle_delta_;
  t.dropped_bend_count = dropped_bend_count_;
  return t;
}

namespace {

Status check_positive_finite(std::span<const double> values, const char* what) {
  for (std::size_t i = 0; i < values.size(); ++i)
    if (!std::isfinite(values[i]) || !(values[i] > 0.0))
      return Status::error(ErrorCode::kCorruptAsset, "%s[%zu] = %g must be finite and > 0", what, i, values[i]);
  return Status::ok_status();
}

Status check_finite_values(std::span<const double> values, const char* what) {
  for (std::size_t i = 0; i < values.size(); ++i)
    if (!std::isfinite(values[i]))
      return Status::error(ErrorCode::kCorruptAsset, "%s[%zu] is not finite", what, i);
  return Status::ok_status();
}

}  // namespace

Status ShellModel::build_from_tables(const ShellModelTables& t, ShellModel* out) {
  if (out == nullptr) return Status::error(ErrorCode::kInvalidArgument, "output model is null");
  ShellModel model;
  const auto n = static_cast<std::int32_t>(t.rest.size());
  if (Status s = MeshTopology::build(n, t.triangles, t.glue_edges, &model.topology_); !s.ok()) return s;
  if (Status s = check_finite(t.rest, "rest pose", -1); !s.ok()) return s;
  if (t.example_count < 0 || t.dropped_bend_count < 0)
    return Status::error(ErrorCode::kCorruptAsset, "negative example or dropped-bend count");
  const auto k = static_cast<std::size_t>(t.example_count);
  const std::size_t edge_count = model.topology_.edges().size();
  const std::size_t terms = t.bend_edges.size();
  if (t.example_positions.size() != k * t.rest.size() || t.rest_length.size() != edge_count ||
      t.stretch_weight.size() != edge_count || t.length_delta.size() != edge_count * k ||
      t.rest_angle.size() != terms || t.bend_weight.size() != terms || t.angle_delta.size() != terms * k)
    return Status::error(ErrorCode::kCorruptAsset,
                         "shell tables disagree with the mesh (%d vertices, %zu edges, %zu bend terms, %zu examples)", n,
                         edge_count, terms, k);
  if (Status s = check_finite(t.example_positions, "example positions", -1); !s.ok()) return s;
  if (Status s = check_positive_finite(t.rest_length, "rest_length"); !s.ok()) return s;
  if (Status s = check_positive_finite(t.stretch_weight, "stretch_weight"); !s.ok()) return s;
  if (Status s = check_positive_finite(t.bend_weight, "bend_weight"); !s.ok()) return s;
  if (Status s = check_finite_values(t.length_delta, "length_delta"); !s.ok()) return s;
  if (Status s = check_finite_values(t.rest_angle, "rest_angle"); !s.ok()) return s;
  if (Status s = check_finite_values(t.angle_delta, "angle_delta"); !s.ok()) return s;
  std::size_t interior = 0;
  for (const EdgeStencil& e : model.topology_.edges()) interior += e.interior() ? 1 : 0;
  for (std::size_t i = 0; i < terms; ++i) {
    const std::int32_t e = t.bend_edges[i];
    if (e < 0 || static_cast<std::size_t>(e) >= edge_count || (i > 0 && e <= t.bend_edges[i - 1]) ||
        !model.topology_.edges()[static_cast<std::size_t>(e)].interior())
      return Status::error(ErrorCode::kCorruptAsset,
                           "bend term %zu names edge %d: not an ascending interior edge of %zu", i, e, edge_count);
  }
  if (terms + static_cast<std::size_t>(t.dropped_bend_count) != interior)
    return Status::error(ErrorCode::kCorruptAsset, "%zu bend terms + %d dropped != %zu interior edges", terms,
                         t.dropped_bend_count, interior);
  model.example_count_ = t.example_count;
  model.dropped_bend_count_ = t.dropped_bend_count;
  model.rest_.assign(t.rest.begin(), t.rest.end());
  model.glue_.assign(t.glue_edges.begin(), t.glue_edges.end());
  model.example_positions_.assign(t.example_positions.begin(), t.example_positions.end());
  model.rest_length_.assign(t.rest_length.begin(), t.rest_length.end());
  model.stretch_weight_.assign(t.stretch_weight.begin(), t.stretch_weight.end());
  model.length_delta_.assign(t.length_delta.begin(), t.length_delta.end());
  model.bend_edge_.assign(t.bend_edges.begin(), t.bend_edges.end());
  model.rest_angle_.assign(t.rest_angle.begin(), t.rest_angle.end());
  model.bend_weight_.assign(t.bend_weight.begin(), t.bend_weight.end());
  model.angle_delta_.assign(t.angle_delta.begin(), t.angle_delta.end());
  model.make_example_offsets();
  Eigen::AlignedBox3d box;
  for (const Vec3& p : t.rest) box.extend(p);
  model.bbox_diagonal_ = box.diagonal().norm();
  *out = std::move(model);
  return Status::ok_status();
}

void ShellModel::make_example_offsets() {
  const std::size_t n = rest_.size(), k = static_cast<std::size_t>(example_count_);
  example_offsets_.resize(n * k);
  for (std::size_t v = 0; v < n; ++v)
    for (std::size_t i = 0; i < k; ++i) example_offsets_[v * k + i] = example_positions_[i * n + v] - rest_[v];
}

}  // namespace shellik

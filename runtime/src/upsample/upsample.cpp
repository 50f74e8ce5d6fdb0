#include "shellik/upsample.h"

#include <algorithm>
#include <cmath>

#include "quaternion_math.h"

namespace shellik {
namespace {

bool finite4(const Float4& f) {
  return std::isfinite(f.x) && std::isfinite(f.y) && std::isfinite(f.z) && std::isfinite(f.w);
}

}  // namespace

void blended_rotation(const UpsampleData& data, std::span<const CoarseFrame> frames, std::uint32_t v, float q[4]) {
  const Influences& inf = data.influences[v];
  const float* q_first = frames[inf.index[0]].rotation;
  q[0] = q[1] = q[2] = q[3] = 0.0f;
  for (std::uint32_t k = 0; k < kMaxInfluences; ++k) {
    const float w = inf.weight[k];
    if (w == 0.0f) continue;
    const float* r = frames[inf.index[k]].rotation;
    const float s = detail::dot4(r, q_first) < 0.0f ? -w : w;
    for (int c = 0; c < 4; ++c) q[c] += s * r[c];
  }
  detail::normalize4(q);
}

void UpsampleData::rest_box_centre(double out[3]) const {
  double lo[3] = {shell_rest[0].x, shell_rest[0].y, shell_rest[0].z};
  double hi[3] = {lo[0], lo[1], lo[2]};
  for (const Float4& p : shell_rest) {
    const double c[3] = {p.x, p.y, p.z};
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], c[k]);
      hi[k] = std::max(hi[k], c[k]);
    }
  }
  for (int k = 0; k < 3; ++k) out[k] = 0.5 * (lo[k] + hi[k]);
}

Status UpsampleData::validate() const {
  const std::size_t ns = shell_vertex_count, nr = render_vertex_count, nc = coarse_vertex_count;
  if (ns == 0 || nr == 0 || nc == 0)
    return Status::error(ErrorCode::kCorruptAsset, "upsample data: empty (shell %zu, render %zu, coarse %zu vertices)",
                         ns, nr, nc);
  if (shell_rest.size() != ns || influences.size() != ns || coarse_rest.size() != nc ||
      render_to_shell.size() != nr || vertex_triangle_offsets.size() != ns + 1 ||
      detail.size() != static_cast<std::size_t>(example_count) * ns || shell_triangles.size() % 3 != 0)
    return Status::error(ErrorCode::kCorruptAsset,
                         "upsample data: array sizes disagree with the counts (shell %zu, render %zu, "
                         "coarse %zu, examples %u)",
                         ns, nr, nc, example_count);
  for (std::size_t v = 0; v < ns; ++v) {
    if (!finite4(shell_rest[v]))
      return Status::error(ErrorCode::kCorruptAsset, "upsample data: shell rest position %zu is not finite", v);
    float sum = 0;
    for (std::uint32_t k = 0; k < kMaxInfluences; ++k) {
      const float w = influences[v].weight[k];
      if (!std::isfinite(w) || w < 0.0f || influences[v].index[k] >= nc)
        return Status::error(ErrorCode::kCorruptAsset,
                             "upsample data: influence %u of shell vertex %zu is invalid (coarse index %u, "
                             "weight %g)",
                             k, v, influences[v].index[k], static_cast<double>(w));
      sum += w;
    }
    if (std::fabs(sum - 1.0f) > 1e-3f)
      return Status::error(ErrorCode::kCorruptAsset,
                           "upsample data: weights of shell vertex %zu sum to %g, not 1", v, static_cast<double>(sum));
  }
  for (std::size_t j = 0; j < nc; ++j)
    if (!finite4(coarse_rest[j]))
      return Status::error(ErrorCode::kCorruptAsset, "upsample data: coarse rest position %zu is not finite", j);
  for (std::size_t i = 0; i < detail.size(); ++i)
    if (!finite4(detail[i]))
      return Status::error(ErrorCode::kCorruptAsset, "upsample data: detail entry %zu is not finite", i);
  for (std::size_t i = 0; i < shell_triangles.size(); ++i)
    if (shell_triangles[i] >= ns)
      return Status::error(ErrorCode::kCorruptAsset, "upsample data: shell triangle %zu names vertex %u of %zu",
                           i / 3, shell_triangles[i], ns);
  if (vertex_triangle_offsets[0] != 0 || vertex_triangle_offsets[ns] != vertex_triangles.size())
    return Status::error(ErrorCode::kCorruptAsset, "upsample data: vertex-triangle table does not span its list");
  for (std::size_t v = 0; v < ns; ++v)
    if (vertex_triangle_offsets[v] > vertex_triangle_offsets[v + 1])
      return Status::error(ErrorCode::kCorruptAsset, "upsample data: vertex-triangle offsets decrease at %zu", v);
  const std::size_t triangle_count = shell_triangles.size() / 3;
  for (std::size_t i = 0; i < vertex_triangles.size(); ++i)
    if (vertex_triangles[i] >= triangle_count)
      return Status::error(ErrorCode::kCorruptAsset, "upsample data: vertex-triangle entry %zu names triangle %u of %zu",
                           i, vertex_triangles[i], triangle_count);
  for (std::size_t r = 0; r < nr; ++r)
    if (render_to_shell[r] >= ns)
      return Status::error(ErrorCode::kCorruptAsset, "upsample data: render vertex %zu maps to shell vertex %u of %zu",
                           r, render_to_shell[r], ns);
  return Status::ok_status();
}

namespace {

// Everything but the render-mesh spans.
Status validate_shell_inputs(const UpsampleJob& job) {
  if (job.data == nullptr) return Status::error(ErrorCode::kInvalidArgument, "upsample job: no data");
  const UpsampleData& d = *job.data;
  if (job.frames.size() != d.coarse_vertex_count || job.alpha.size() != d.example_count ||
      job.shell_scratch.size() != d.shell_vertex_count)
    return Status::error(ErrorCode::kInvalidArgument,
                         "upsample job: span sizes (frames %zu, alpha %zu, scratch %zu) do not match the data "
                         "(coarse %u, examples %u, shell %u)",
                         job.frames.size(), job.alpha.size(), job.shell_scratch.size(), d.coarse_vertex_count,
                         d.example_count, d.shell_vertex_count);
  for (std::size_t j = 0; j < job.frames.size(); ++j)
    for (int c = 0; c < 4; ++c)
      if (!std::isfinite(job.frames[j].rotation[c]) || !std::isfinite(job.frames[j].translation[c]))
        return Status::error(ErrorCode::kNonFiniteInput, "upsample job: frame %zu is not finite", j);
  for (std::size_t i = 0; i < job.alpha.size(); ++i)
    if (!std::isfinite(job.alpha[i]))
      return Status::error(ErrorCode::kNonFiniteInput, "upsample job: alpha[%zu] is not finite", i);
  const std::size_t coarse_alpha_count = std::size_t{d.coarse_vertex_count} * d.example_count;
  if (!job.coarse_alpha.empty() && job.coarse_alpha.size() != coarse_alpha_count)
    return Status::error(ErrorCode::kInvalidArgument,
                         "upsample job: %zu coarse_alpha for %u coarse vertices × %u examples (or empty)",
                         job.coarse_alpha.size(), d.coarse_vertex_count, d.example_count);
  for (std::size_t e = 0; e < job.coarse_alpha.size(); ++e)
    if (!std::isfinite(job.coarse_alpha[e]))
      return Status::error(ErrorCode::kNonFiniteInput,
                           "upsample job: coarse_alpha[%zu] (coarse vertex %zu, example %zu) is not finite", e,
                           e / d.example_count, e % d.example_count);
  return Status::ok_status();
}

bool finite3(const Float3& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

// Example i's weight at a shell vertex with influences `inf`: the coarse
// vertices' own weights blended as the skinning blends their frames.
float blended_alpha(const UpsampleData& d, std::span<const float> coarse_alpha, const Influences& inf,
                    std::uint32_t i) {
  float a = 0;
  for (std::uint32_t k = 0; k < kMaxInfluences; ++k) {
    const float w = inf.weight[k];
    if (w == 0.0f) continue;
    a += w * coarse_alpha[static_cast<std::size_t>(inf.index[k]) * d.example_count + i];
  }
  return a;
}

// Pass 1 (the callers validated the inputs). Finite frames far out (a pose
// near float range) can still overflow: such an output is refused, never
// returned as a success.
Status shell_pass(const UpsampleJob& job) {
  const UpsampleData& d = *job.data;
  const std::span<const CoarseFrame> frames = job.frames;
  const std::span<const float> alpha = job.alpha;
  const std::span<Float3> shell_scratch = job.shell_scratch;
  const std::uint32_t ns = d.shell_vertex_count;

  // Pass 1, per shell vertex: blend the frames and add the examples' detail.
  for (std::uint32_t v = 0; v < ns; ++v) {
    const Influences& inf = d.influences[v];
    const Float4& P = d.shell_rest[v];
    float px = 0, py = 0, pz = 0;
    float qb[4] = {0, 0, 0, 0};
    const float* q_first = frames[inf.index[0]].rotation;
    for (std::uint32_t k = 0; k < kMaxInfluences; ++k) {
      const float w = inf.weight[k];
      if (w == 0.0f) continue;
      const CoarseFrame& f = frames[inf.index[k]];
      const Float4& C = d.coarse_rest[inf.index[k]];
      float r[3];
      detail::rotate(f.rotation, P.x - C.x, P.y - C.y, P.z - C.z, r);
      px += w * (r[0] + f.translation[0]);
      py += w * (r[1] + f.translation[1]);
      pz += w * (r[2] + f.translation[2]);
      const float s = detail::dot4(f.rotation, q_first) < 0.0f ? -w : w;
      for (int c = 0; c < 4; ++c) qb[c] += s * f.rotation[c];
    }
    float ox = 0, oy = 0, oz = 0;
    for (std::uint32_t i = 0; i < d.example_count; ++i) {
      const float a = job.coarse_alpha.empty() ? alpha[i] : blended_alpha(d, job.coarse_alpha, inf, i);
      if (a == 0.0f) continue;
      const Float4& dv = d.detail[static_cast<std::size_t>(i) * ns + v];
      ox += a * dv.x;
      oy += a * dv.y;
      oz += a * dv.z;
    }
    if (ox != 0.0f || oy != 0.0f || oz != 0.0f) {
      detail::normalize4(qb);
      float r[3];
      detail::rotate(qb, ox, oy, oz, r);
      px += r[0];
      py += r[1];
      pz += r[2];
    }
    shell_scratch[v] = {px, py, pz};
    if (!finite3(shell_scratch[v]))
      return Status::error(ErrorCode::kNumericalFailure,
                           "upsample: shell vertex %u is not finite (the pose overflows float range)", v);
  }
  return Status::ok_status();
}

}  // namespace

Status UpsampleJob::validate() const {
  if (Status s = validate_shell_inputs(*this); !s.ok()) return s;
  if (positions.size() != data->render_vertex_count ||
      (!normals.empty() && normals.size() != data->render_vertex_count))
    return Status::error(ErrorCode::kInvalidArgument,
                         "upsample job: %zu positions and %zu normals for %u render vertices (normals may be empty)",
                         positions.size(), normals.size(), data->render_vertex_count);
  return Status::ok_status();
}

Status UpsampleJob::run_shell_pass() const {
  if (Status s = validate_shell_inputs(*this); !s.ok()) return s;
  return shell_pass(*this);
}

Status UpsampleJob::run() const {
  if (Status s = validate(); !s.ok()) return s;
  if (Status s = shell_pass(*this); !s.ok()) return s;
  const UpsampleData& d = *data;
  // Pass 2, per render vertex: copy the position, gather the normal.
  const std::span<const Float3> p = shell_scratch;
  for (std::uint32_t r = 0; r < d.render_vertex_count; ++r) {
    const std::uint32_t v = d.render_to_shell[r];
    positions[r] = p[v];
    if (normals.empty()) continue;
    float n[3] = {0, 0, 0};
    for (std::uint32_t t = d.vertex_triangle_offsets[v]; t < d.vertex_triangle_offsets[v + 1]; ++t) {
      const std::uint32_t* tri = &d.shell_triangles[3 * static_cast<std::size_t>(d.vertex_triangles[t])];
      detail::add_face_normal(p[tri[0]], p[tri[1]], p[tri[2]], n);
    }
    // Positions far apart (around 1e19 and beyond) overflow the float cross
    // products: refused, never returned as NaN. A finite sum too long to
    // square is scaled down first.
    if (!std::isfinite(n[0]) || !std::isfinite(n[1]) || !std::isfinite(n[2]))
      return Status::error(ErrorCode::kNumericalFailure,
                           "upsample: the normal of render vertex %u (shell vertex %u) overflows float range", r, v);
    if (!std::isfinite(n[0] * n[0] + n[1] * n[1] + n[2] * n[2])) {
      const float largest = std::max(std::fabs(n[0]), std::max(std::fabs(n[1]), std::fabs(n[2])));
      for (float& c : n) c /= largest;
    }
    detail::normalize3(n);
    normals[r] = {n[0], n[1], n[2]};
  }
  return Status::ok_status();
}

}  // namespace shellik

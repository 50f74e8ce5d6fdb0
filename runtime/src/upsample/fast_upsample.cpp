// The fast upsampler's jobs (fast_upsample.h): phase 1 (coarse transforms and
// sign alignment), phase 2's driver over a range of blocks, phase 3 (the
// reference's normals), and the two scalar helpers the kernels fall back on.
#include "shellik/fast_upsample.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "quaternion_math.h"
#include "upsample_kernels.h"

namespace shellik {

using detail::kBlock;
using detail::UpsampleLayoutAccess;

const char* best_upsample_kernel_name() {
  return detail::upsample_kernel_name(detail::find_upsample_kernel(UpsampleKernel::kBest));
}

Status UpsampleFrame::create(const UpsampleLayout& layout) {
  layout_ = &layout;
  transforms_.assign(layout.coarse_vertex_count(), CoarseTransform{});
  sign_.assign(layout.coarse_vertex_count(), 1.0f);
  positions_.assign(layout.render_vertex_count(), Float3{});
  aligned_ = false;
  return Status::ok_status();
}

Status UpsampleFrame::set_positions(std::span<const Float3> positions) {
  if (layout_ == nullptr || positions.size() != positions_.size())
    return Status::error(ErrorCode::kInvalidArgument, "upsample frame: %zu positions for %zu render vertices",
                         positions.size(), positions_.size());
  std::copy(positions.begin(), positions.end(), positions_.begin());
  return Status::ok_status();
}

std::size_t UpsampleFrame::memory_bytes() const {
  return sizeof(*this) + sizeof(CoarseTransform) * transforms_.size() + sizeof(float) * sign_.size() +
         sizeof(Float3) * positions_.size();
}

Status LazyUpsampleLayout::get(const UpsampleData& data, const UpsampleLayout** out) const {
  if (out == nullptr) return Status::error(ErrorCode::kInvalidArgument, "upsample layout: no output");
  // Double-checked: once built, readers take the acquire load alone. The
  // layout is written (move-assigned) before the release store that publishes it.
  if (!ready_.load(std::memory_order_acquire)) {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (!ready_.load(std::memory_order_relaxed)) {
      // create() builds into a local and moves it in only on success: a
      // refusal or a bad_alloc (propagated, the lock released) leaves it unbuilt.
      if (Status s = UpsampleLayout::create(data, &layout_); !s.ok()) return s;
      ready_.store(true, std::memory_order_release);
    }
  }
  *out = &layout_;
  return Status::ok_status();
}

Status UpsampleFrameJob::validate() const {
  if (layout == nullptr || output == nullptr)
    return Status::error(ErrorCode::kInvalidArgument, "upsample frame job: no layout or no output");
  if (UpsampleLayoutAccess::layout_of(*output) != layout)
    return Status::error(ErrorCode::kInvalidArgument, "upsample frame job: the output was not created from this layout");
  if (frames.size() != layout->coarse_vertex_count())
    return Status::error(ErrorCode::kInvalidArgument, "upsample frame job: %zu frames for %u coarse vertices",
                         frames.size(), layout->coarse_vertex_count());
  for (std::size_t j = 0; j < frames.size(); ++j)
    for (int c = 0; c < 4; ++c)
      if (!std::isfinite(frames[j].rotation[c]) || !std::isfinite(frames[j].translation[c]))
        return Status::error(ErrorCode::kNonFiniteInput, "upsample frame job: frame %zu is not finite", j);
  return Status::ok_status();
}

Status UpsampleFrameJob::run() const {
  if (Status s = validate(); !s.ok()) return s;
  const UpsampleLayout& l = *layout;
  UpsampleFrame& f = *output;
  for (std::uint32_t j = 0; j < l.coarse_vertex_count(); ++j) {
    const float* q = frames[j].rotation;
    const double x = q[0], y = q[1], z = q[2], w = q[3];
    // The matrix of detail::rotate (the same polynomial, also for a q that is
    // not quite unit), then t = c − R C'.
    const double r[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - z * w),     2 * (x * z + y * w),
                         2 * (x * y + z * w),     1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
                         2 * (x * z - y * w),     2 * (y * z + x * w),     1 - 2 * (x * x + y * y)};
    const Float4& c = l.coarse_rest_[j];
    float* v = f.transforms_[j].v;
    for (int row = 0; row < 3; ++row) {
      v[4 * row + 0] = static_cast<float>(r[3 * row]);
      v[4 * row + 1] = static_cast<float>(r[3 * row + 1]);
      v[4 * row + 2] = static_cast<float>(r[3 * row + 2]);
      v[4 * row + 3] = static_cast<float>(frames[j].translation[row] -
                                          (r[3 * row] * c.x + r[3 * row + 1] * c.y + r[3 * row + 2] * c.z));
    }
    for (int k = 0; k < 4; ++k) v[12 + k] = q[k];
  }
  // One sign per coarse vertex: each takes its parent's hemisphere, with the
  // reference's own test (detail::dot4(q, q_first) < 0, in this non-AVX2
  // file, so it rounds as UpsampleJob does). If every pair agrees, phase 2's
  // plain sum equals the reference's signed sum up to an overall sign, which
  // names the same rotation.
  const auto negative = [&](std::uint32_t a, std::uint32_t b) {
    return detail::dot4(frames[b].rotation, frames[a].rotation) < 0.0f;
  };
  for (const std::uint32_t j : l.order_) {
    const std::uint32_t p = l.parent_[j];
    f.sign_[j] = p == detail::kNoParent ? 1.0f : (negative(p, j) ? -f.sign_[p] : f.sign_[p]);
  }
  f.aligned_ = true;
  for (std::size_t i = 0; i < l.pair_a_.size() && f.aligned_; ++i) {
    const std::uint32_t a = l.pair_a_[i], b = l.pair_b_[i];
    f.aligned_ = (f.sign_[a] == f.sign_[b]) != negative(a, b);
  }
  if (f.aligned_)
    for (std::uint32_t j = 0; j < l.coarse_vertex_count(); ++j)
      for (int k = 12; k < 16; ++k) f.transforms_[j].v[k] *= f.sign_[j];
  return Status::ok_status();
}

namespace {

Status check_range(const char* job, std::uint32_t begin, std::uint32_t end, std::uint32_t count) {
  if (begin > end || end > count)
    return Status::error(ErrorCode::kInvalidArgument, "%s: range [%u, %u) of %u render vertices", job, begin, end,
                         count);
  return Status::ok_status();
}

}  // namespace

Status UpsamplePositionsJob::validate() const {
  if (layout == nullptr || frame == nullptr)
    return Status::error(ErrorCode::kInvalidArgument, "upsample positions job: no layout or no frame");
  if (UpsampleLayoutAccess::layout_of(*frame) != layout)
    return Status::error(ErrorCode::kInvalidArgument,
                         "upsample positions job: the frame was not created from this layout");
  const std::uint32_t nr = layout->render_vertex_count();
  if (Status s = check_range("upsample positions job", begin, end, nr); !s.ok()) return s;
  if (positions.size() != nr)
    return Status::error(ErrorCode::kInvalidArgument, "upsample positions job: %zu positions for %u render vertices",
                         positions.size(), nr);
  if (alpha.size() != layout->example_count())
    return Status::error(ErrorCode::kInvalidArgument, "upsample positions job: %zu alpha for %u examples",
                         alpha.size(), layout->example_count());
  for (std::size_t i = 0; i < alpha.size(); ++i)
    if (!std::isfinite(alpha[i]))
      return Status::error(ErrorCode::kNonFiniteInput, "upsample positions job: alpha[%zu] is not finite", i);
  const std::size_t examples = layout->example_count();
  if (!coarse_alpha.empty() && coarse_alpha.size() != layout->coarse_vertex_count() * examples)
    return Status::error(ErrorCode::kInvalidArgument,
                         "upsample positions job: %zu coarse_alpha for %u coarse vertices × %u examples (or empty)",
                         coarse_alpha.size(), layout->coarse_vertex_count(), layout->example_count());
  if (coarse_alpha.size() > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
    return Status::error(ErrorCode::kInvalidArgument,
                         "upsample positions job: %zu coarse_alpha, more than the kernels' 32-bit offsets reach",
                         coarse_alpha.size());
  for (std::size_t e = 0; e < coarse_alpha.size(); ++e)
    if (!std::isfinite(coarse_alpha[e]))
      return Status::error(ErrorCode::kNonFiniteInput,
                           "upsample positions job: coarse_alpha[%zu] (coarse vertex %zu, example %zu) is not finite",
                           e, e / examples, e % examples);
  if (detail::find_upsample_kernel(kernel) == nullptr)
    return Status::error(ErrorCode::kInvalidArgument, "upsample positions job: no such kernel on this CPU");
  return Status::ok_status();
}

Status UpsamplePositionsJob::run() const {
  if (Status s = validate(); !s.ok()) return s;
  const detail::BlockKernel kernel_fn = detail::find_upsample_kernel(kernel);
  const detail::BlockInputs in{UpsampleLayoutAccess::index(*layout),
                               UpsampleLayoutAccess::weight(*layout),
                               UpsampleLayoutAccess::blocks(*layout),
                               layout->example_count(),
                               frame->transforms().data(),
                               frame->signs_aligned(),
                               alpha.data(),
                               coarse_alpha.empty() ? nullptr : coarse_alpha.data()};
  detail::BlockOutputs out;
  Float3* kept = frame->positions_.data();
  for (std::uint32_t block = begin / kBlock; block * kBlock < end; ++block) {
    const unsigned finite = kernel_fn(in, block, &out);
    const std::uint32_t first = std::max(begin, block * kBlock), last = std::min(end, (block + 1) * kBlock);
    for (std::uint32_t r = first; r < last; ++r) {
      const std::uint32_t lane = r - block * kBlock;
      float p[3] = {out.row[0][lane], out.row[1][lane], out.row[2][lane]};
      if ((finite >> lane & 1u) == 0 && !detail::careful_position(in, r, p))
        return Status::error(ErrorCode::kNumericalFailure,
                             "upsample positions job: render vertex %u is not finite (the pose overflows float range)",
                             r);
      // The output is written, never read back: phase 3 reads the copy.
      kept[r] = {p[0], p[1], p[2]};
      positions[r] = kept[r];
    }
  }
  return Status::ok_status();
}

Status UpsampleNormalsJob::validate() const {
  if (layout == nullptr || frame == nullptr)
    return Status::error(ErrorCode::kInvalidArgument, "upsample normals job: no layout or no frame");
  if (UpsampleLayoutAccess::layout_of(*frame) != layout)
    return Status::error(ErrorCode::kInvalidArgument,
                         "upsample normals job: the frame was not created from this layout");
  const std::uint32_t nr = layout->render_vertex_count();
  if (Status s = check_range("upsample normals job", begin, end, nr); !s.ok()) return s;
  if (normals.size() != nr)
    return Status::error(ErrorCode::kInvalidArgument, "upsample normals job: %zu normals for %u render vertices",
                         normals.size(), nr);
  return Status::ok_status();
}

// The reference's pass 2 (upsample.cpp), reading the render positions that
// phase 2 kept in the frame: the same face normals, summed in the same
// order, scaled and normalised alike.
Status UpsampleNormalsJob::run() const {
  if (Status s = validate(); !s.ok()) return s;
  const std::uint32_t* offsets = UpsampleLayoutAccess::fan_offsets(*layout);
  const std::uint32_t* corners = UpsampleLayoutAccess::fan_corners(*layout);
  const Float3* p = frame->positions().data();
  for (std::uint32_t r = begin; r < end; ++r) {
    float n[3] = {0, 0, 0};
    for (std::uint32_t t = offsets[r]; t < offsets[r + 1]; ++t) {
      const std::uint32_t* c = corners + 3 * static_cast<std::size_t>(t);
      detail::add_face_normal(p[c[0]], p[c[1]], p[c[2]], n);
    }
    if (!std::isfinite(n[0]) || !std::isfinite(n[1]) || !std::isfinite(n[2]))
      return Status::error(ErrorCode::kNumericalFailure,
                           "upsample normals job: the normal of render vertex %u overflows float range", r);
    if (!std::isfinite(n[0] * n[0] + n[1] * n[1] + n[2] * n[2])) {
      const float largest = std::max(std::fabs(n[0]), std::max(std::fabs(n[1]), std::fabs(n[2])));
      for (float& c : n) c /= largest;
    }
    detail::normalize3(n);
    normals[r] = {n[0], n[1], n[2]};
  }
  return Status::ok_status();
}

namespace detail {

void reference_signed_weights(const std::uint32_t* index, const float* weight, const CoarseTransform* transforms,
                              float* signed_weight) {
  const float* q_first = transforms[index[0]].v + 12;
  for (std::uint32_t k = 0; k < kMaxInfluences; ++k)
    signed_weight[k] = dot4(transforms[index[k]].v + 12, q_first) < 0.0f ? -weight[k] : weight[k];
}

bool careful_position(const BlockInputs& in, std::uint32_t vertex, float position[3]) {
  const std::uint32_t* idx = in.index + kBlock * static_cast<std::size_t>(vertex);
  const float* w = in.weight + kBlock * static_cast<std::size_t>(vertex);
  float signed_weight[kBlock];
  if (in.signs_aligned)
    std::copy(w, w + kBlock, signed_weight);
  else
    reference_signed_weights(idx, w, in.transforms, signed_weight);
  double m[16] = {};
  for (std::uint32_t k = 0; k < kBlock; ++k) {
    const float* t = in.transforms[idx[k]].v;
    for (int c = 0; c < 12; ++c) m[c] += static_cast<double>(w[k]) * t[c];
    for (int c = 12; c < 16; ++c) m[c] += static_cast<double>(signed_weight[k]) * t[c];
  }
  const std::uint32_t e = in.example_count, lane = vertex % kBlock;
  const float* rec = in.blocks + static_cast<std::size_t>(vertex / kBlock) * block_rows(e) * kBlock;
  const auto at = [&](std::uint32_t row) { return static_cast<double>(rec[row * kBlock + lane]); };
  double d[3] = {0, 0, 0};
  if (in.coarse_alpha == nullptr) {
    for (std::uint32_t i = 0; i < e; ++i)
      for (std::uint32_t c = 0; c < 3; ++c) d[c] += in.alpha[i] * at(3 + 3 * i + c);
  } else {
    for (std::uint32_t i = 0; i < e; ++i) {
      double a = 0;
      for (std::uint32_t k = 0; k < kBlock; ++k)
        a += static_cast<double>(w[k]) * in.coarse_alpha[static_cast<std::size_t>(idx[k]) * e + i];
      for (std::uint32_t c = 0; c < 3; ++c) d[c] += a * at(3 + 3 * i + c);
    }
  }
  double q[4] = {m[12], m[13], m[14], m[15]};
  const double len = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (len > 0.0 && std::isfinite(len)) {
    for (double& c : q) c /= len;
  } else {
    q[0] = q[1] = q[2] = 0.0;
    q[3] = 1.0;
  }
  const double x = q[0], y = q[1], z = q[2], s = q[3];
  const double r[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - z * s),     2 * (x * z + y * s),
                       2 * (x * y + z * s),     1 - 2 * (x * x + z * z), 2 * (y * z - x * s),
                       2 * (x * z - y * s),     2 * (y * z + x * s),     1 - 2 * (x * x + y * y)};
  for (int c = 0; c < 3; ++c) {
    const double p = m[4 * c] * at(0) + m[4 * c + 1] * at(1) + m[4 * c + 2] * at(2) + m[4 * c + 3] +
                     r[3 * c] * d[0] + r[3 * c + 1] * d[1] + r[3 * c + 2] * d[2];
    if (!(std::fabs(p) <= std::numeric_limits<float>::max())) return false;
    position[c] = static_cast<float>(p);
  }
  return true;
}

}  // namespace detail
}  // namespace shellik

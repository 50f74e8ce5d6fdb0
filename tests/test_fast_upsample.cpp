// The fast CPU upsampler (shellik/fast_upsample.h) against the CPU reference
// (UpsampleJob): positions within 1e-5 of the diagonal, the normals' error
// bound on real bakes (docs/DECISIONS.md, "Fast CPU upsampler"), the two
// kernels against each other, ranges and threads, refusals. Per-coarse-vertex
// α (coarse_alpha): the reference against the global path and a hand
// computation, the fast path against the reference.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "allocation_counter.h"
#include "shellik/content/shapes.h"
#include "shellik/fast_upsample.h"
#include "shellik/upsample.h"
#include "synthetic_binding.h"
#include "test_meshes.h"

namespace shellik {
namespace {

using testing::SyntheticBinding;
using testing::SyntheticBindingOptions;

struct Output {
  std::vector<Float3> positions, normals;
};

Output reference(const UpsampleData& data, std::span<const CoarseFrame> frames, std::span<const float> alpha,
                 std::span<const float> coarse_alpha = {}) {
  Output out;
  std::vector<Float3> scratch(data.shell_vertex_count);
  out.positions.resize(data.render_vertex_count);
  out.normals.resize(data.render_vertex_count);
  UpsampleJob job;
  job.data = &data;
  job.frames = frames;
  job.alpha = alpha;
  job.coarse_alpha = coarse_alpha;
  job.shell_scratch = scratch;
  job.positions = out.positions;
  job.normals = out.normals;
  const Status s = job.run();
  EXPECT_TRUE(s.ok()) << s.message();
  return out;
}

// One character's fast path: the layout, its frame state and output arrays.
struct Fast {
  UpsampleLayout layout;
  UpsampleFrame frame;
  Output out;
  std::span<const float> coarse_alpha;  // what positions() passes on (empty: the global α)

  explicit Fast(const UpsampleData& data) {
    const Status s = UpsampleLayout::create(data, &layout);
    EXPECT_TRUE(s.ok()) << s.message();
    EXPECT_TRUE(frame.create(layout).ok());
    out.positions.assign(data.render_vertex_count, Float3{});
    out.normals.assign(data.render_vertex_count, Float3{});
  }
  Status prepare(std::span<const CoarseFrame> frames) {
    UpsampleFrameJob job;
    job.layout = &layout;
    job.frames = frames;
    job.output = &frame;
    return job.run();
  }
  UpsamplePositionsJob positions(std::span<const float> alpha, std::uint32_t begin, std::uint32_t end,
                                 UpsampleKernel kernel = UpsampleKernel::kBest) {
    UpsamplePositionsJob job;
    job.layout = &layout;
    job.frame = &frame;
    job.alpha = alpha;
    job.coarse_alpha = coarse_alpha;
    job.begin = begin;
    job.end = end;
    job.positions = out.positions;
    job.kernel = kernel;
    return job;
  }
  UpsampleNormalsJob normals(std::uint32_t begin, std::uint32_t end) {
    UpsampleNormalsJob job;
    job.layout = &layout;
    job.frame = &frame;
    job.begin = begin;
    job.end = end;
    job.normals = out.normals;
    return job;
  }
  Status run(std::span<const CoarseFrame> frames, std::span<const float> alpha,
             UpsampleKernel kernel = UpsampleKernel::kBest) {
    if (Status s = prepare(frames); !s.ok()) return s;
    const std::uint32_t n = layout.render_vertex_count();
    if (Status s = positions(alpha, 0, n, kernel).run(); !s.ok()) return s;
    return normals(0, n).run();
  }
};

double distance(const Float3& a, const Float3& b) {
  return std::sqrt(std::pow(double(a.x) - b.x, 2) + std::pow(double(a.y) - b.y, 2) + std::pow(double(a.z) - b.z, 2));
}

double largest_position_difference(const Output& a, const Output& b) {
  double d = 0;
  for (std::size_t r = 0; r < a.positions.size(); ++r) d = std::max(d, distance(a.positions[r], b.positions[r]));
  return d;
}

double largest_normal_difference(const Output& a, const Output& b) {
  double d = 0;
  for (std::size_t r = 0; r < a.normals.size(); ++r) d = std::max(d, distance(a.normals[r], b.normals[r]));
  return d;
}

bool same_bits(const Output& a, const Output& b) {
  return std::memcmp(a.positions.data(), b.positions.data(), sizeof(Float3) * a.positions.size()) == 0 &&
         std::memcmp(a.normals.data(), b.normals.data(), sizeof(Float3) * a.normals.size()) == 0;
}

SyntheticBinding bar_binding(std::uint32_t coarse, std::uint32_t examples, std::uint32_t seed = 1,
                             double detail_scale = 0.01) {
  const PoseSet bar = content::make_bar();
  SyntheticBindingOptions o;
  o.coarse_count = coarse;
  o.example_count = examples;
  o.seed = seed;
  o.detail_scale = detail_scale;
  return testing::make_synthetic_binding(bar.rest, bar.triangles, o);
}

SyntheticBinding sphere_binding(std::uint32_t examples, double detail_scale, std::uint32_t seed = 3) {
  const PoseSet sphere = testing::icosphere(4);
  SyntheticBindingOptions o;
  o.coarse_count = 120;
  o.example_count = examples;
  o.detail_scale = detail_scale;
  o.duplicated_render_vertices = 37;
  o.seed = seed;
  return testing::make_synthetic_binding(sphere.rest, sphere.triangles, o);
}

// Positions: the reference formula, rounded differently. Normals: the
// reference's, from those positions.
constexpr double kPositionTolerance = 1e-5;  // of the diagonal
constexpr double kNormalTolerance = 1e-4;    // unit normals

void expect_positions_match(const SyntheticBinding& sb, std::uint32_t seed, double max_angle, bool expect_aligned) {
  const UpsampleData data = sb.data();
  const std::vector<CoarseFrame> frames = testing::random_frames(sb, seed, max_angle);
  const std::vector<float> alpha = testing::random_alpha(sb, seed);
  const Output ref = reference(data, frames, alpha);
  Fast fast(data);
  for (const UpsampleKernel kernel : {UpsampleKernel::kPortable, UpsampleKernel::kBest}) {
    const Status s = fast.run(frames, alpha, kernel);
    ASSERT_TRUE(s.ok()) << s.message();
    EXPECT_EQ(fast.frame.signs_aligned(), expect_aligned);
    EXPECT_LE(largest_position_difference(ref, fast.out) / sb.diagonal, kPositionTolerance)
        << "kernel " << static_cast<int>(kernel);
    EXPECT_LE(largest_normal_difference(ref, fast.out), kNormalTolerance) << "kernel " << static_cast<int>(kernel);
  }
}

TEST(FastUpsample, PositionsMatchReferenceOnBar) { expect_positions_match(bar_binding(40, 4), 11, 0.2, true); }

TEST(FastUpsample, PositionsMatchReferenceOnSphereWithEightExamples) {
  expect_positions_match(sphere_binding(8, 0.01), 12, 0.4, true);
}

TEST(FastUpsample, FewInfluencesAndNoExamples) { expect_positions_match(bar_binding(5, 0), 14, 0.3, true); }

// Half the frames come as −q (random_frames): phase 1 must align them, or
// the blend would cancel. Rotations up to π between neighbours leave no one
// sign per coarse vertex that suits every pair: the per-vertex test then
// takes over, and still equals the reference.
TEST(FastUpsample, SignsThatCannotBeAlignedStillMatchReference) {
  expect_positions_match(sphere_binding(4, 0.01), 15, 3.1, false);
  expect_positions_match(bar_binding(40, 4, 2), 16, 3.1, false);
}

// Phase 3 is the reference's pass 2: fed the reference's positions, it
// returns the reference's normals bit for bit (seams included).
TEST(FastUpsample, NormalsAreTheReferencesOnItsPositions) {
  for (const SyntheticBinding& sb : {sphere_binding(8, 0.01), bar_binding(40, 4)}) {
    const UpsampleData data = sb.data();
    const std::vector<CoarseFrame> frames = testing::random_frames(sb, 13, 0.5);
    const std::vector<float> alpha = testing::random_alpha(sb, 13);
    const Output ref = reference(data, frames, alpha);
    Fast fast(data);
    fast.out.positions = ref.positions;
    ASSERT_TRUE(fast.frame.set_positions(ref.positions).ok());
    ASSERT_TRUE(fast.normals(0, data.render_vertex_count).run().ok());
    EXPECT_TRUE(same_bits(ref, fast.out));
  }
}

TEST(FastUpsample, PortableAndAvx2KernelsAgree) {
  if (std::string(best_upsample_kernel_name()) != "avx2") GTEST_SKIP() << "this CPU has no AVX2 + FMA";
  for (const SyntheticBinding& sb : {sphere_binding(8, 0.01), bar_binding(40, 4)}) {
    const UpsampleData data = sb.data();
    const std::vector<CoarseFrame> frames = testing::random_frames(sb, 21, 0.5, 0.1);
    const std::vector<float> alpha = testing::random_alpha(sb, 21);
    Fast portable(data), avx2(data);
    ASSERT_TRUE(portable.run(frames, alpha, UpsampleKernel::kPortable).ok());
    ASSERT_TRUE(avx2.run(frames, alpha, UpsampleKernel::kAvx2).ok());
    double largest_translation = 0;
    for (const CoarseFrame& f : frames)
      largest_translation = std::max(largest_translation, distance({f.translation[0], f.translation[1], f.translation[2]}, {}));
    EXPECT_LE(largest_position_difference(portable.out, avx2.out) / (sb.diagonal + largest_translation),
              kFastUpsampleKernelTolerance);
    EXPECT_LE(largest_normal_difference(portable.out, avx2.out), kNormalTolerance);
    EXPECT_FALSE(same_bits(portable.out, avx2.out)) << "the two kernels should round differently (FMA)";
  }
}

// Every render vertex reads only its own record: any split, including
// ranges that cut a block of 8 and empty ones, gives one run's bits.
TEST(FastUpsample, RangesSplitAnyWayGiveTheSameBits) {
  const SyntheticBinding sb = sphere_binding(8, 0.01);
  const UpsampleData data = sb.data();
  const std::vector<CoarseFrame> frames = testing::random_frames(sb, 31);
  const std::vector<float> alpha = testing::random_alpha(sb, 31);
  for (const UpsampleKernel kernel : {UpsampleKernel::kPortable, UpsampleKernel::kBest}) {
    Fast whole(data);
    ASSERT_TRUE(whole.run(frames, alpha, kernel).ok());
    std::mt19937 rng(5);
    for (int trial = 0; trial < 20; ++trial) {
      Fast split(data);
      ASSERT_TRUE(split.prepare(frames).ok());
      const std::uint32_t n = data.render_vertex_count;
      std::vector<std::uint32_t> cuts = {0, n};
      for (int c = 0; c < trial % 7 + 1; ++c) cuts.push_back(std::uniform_int_distribution<std::uint32_t>(0, n)(rng));
      std::sort(cuts.begin(), cuts.end());
      std::vector<std::size_t> order(cuts.size() - 1);
      for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
      std::shuffle(order.begin(), order.end(), rng);  // any order, too
      for (const std::size_t i : order) ASSERT_TRUE(split.positions(alpha, cuts[i], cuts[i + 1], kernel).run().ok());
      // The normals split elsewhere: they need only every position.
      const std::uint32_t cut = std::uniform_int_distribution<std::uint32_t>(0, n)(rng);
      ASSERT_TRUE(split.normals(cut, n).run().ok());
      ASSERT_TRUE(split.normals(0, cut).run().ok());
      EXPECT_TRUE(same_bits(whole.out, split.out)) << "trial " << trial;
    }
  }
}

// One character over two threads, the split in the middle of a block, into
// the same output arrays, positions then (after the join: the barrier)
// normals; and two characters of one layout at once.
TEST(FastUpsample, TwoThreadsGiveOneRunsBits) {
  const SyntheticBinding sb = sphere_binding(8, 0.01);
  const UpsampleData data = sb.data();
  const std::vector<CoarseFrame> frames = testing::random_frames(sb, 41), other = testing::random_frames(sb, 42);
  const std::vector<float> alpha = testing::random_alpha(sb, 41);
  Fast whole(data), split(data), whole_other(data);
  ASSERT_TRUE(whole.run(frames, alpha).ok());
  ASSERT_TRUE(whole_other.run(other, alpha).ok());
  ASSERT_TRUE(split.prepare(frames).ok());
  const std::uint32_t n = data.render_vertex_count, middle = n / 2 + 3;
  Status s1, s2;
  std::thread t1([&] { s1 = split.positions(alpha, 0, middle).run(); });
  std::thread t2([&] { s2 = split.positions(alpha, middle, n).run(); });
  t1.join();
  t2.join();
  EXPECT_TRUE(s1.ok() && s2.ok());
  std::thread t3([&] { s1 = split.normals(0, middle - 5).run(); });
  std::thread t4([&] { s2 = split.normals(middle - 5, n).run(); });
  t3.join();
  t4.join();
  EXPECT_TRUE(s1.ok() && s2.ok());
  EXPECT_TRUE(same_bits(whole.out, split.out));

  // Two characters sharing split's layout, each with its own frame state.
  UpsampleFrame frame_a, frame_b;
  ASSERT_TRUE(frame_a.create(split.layout).ok() && frame_b.create(split.layout).ok());
  Output out_a{std::vector<Float3>(n), std::vector<Float3>(n)}, out_b = out_a;
  const auto character = [&](const std::vector<CoarseFrame>& f, UpsampleFrame* state, Output* out, Status* status) {
    UpsampleFrameJob prepare{&split.layout, f, state};
    *status = prepare.run();
    if (!status->ok()) return;
    UpsamplePositionsJob positions;
    positions.layout = &split.layout;
    positions.frame = state;
    positions.alpha = alpha;
    positions.end = n;
    positions.positions = out->positions;
    *status = positions.run();
    if (!status->ok()) return;
    const UpsampleNormalsJob normals{&split.layout, state, 0, n, out->normals};
    *status = normals.run();
  };
  std::thread ta(character, std::cref(frames), &frame_a, &out_a, &s1);
  std::thread tb(character, std::cref(other), &frame_b, &out_b, &s2);
  ta.join();
  tb.join();
  EXPECT_TRUE(s1.ok() && s2.ok());
  EXPECT_TRUE(same_bits(whole.out, out_a));
  EXPECT_TRUE(same_bits(whole_other.out, out_b));
}

TEST(FastUpsample, NoAllocationPerFrame) {
  const SyntheticBinding sb = sphere_binding(8, 0.01);
  const UpsampleData data = sb.data();
  const std::vector<CoarseFrame> frames = testing::random_frames(sb, 51);
  const std::vector<float> alpha = testing::random_alpha(sb, 51);
  Fast fast(data);
  ASSERT_TRUE(fast.run(frames, alpha).ok());
  testing::AllocationCounter counter;
  for (int frame = 0; frame < 3; ++frame) ASSERT_TRUE(fast.run(frames, alpha).ok());
  EXPECT_EQ(counter.count(), 0);
}

void expect_finite_or_refused(const Status& s, const Output& out) {
  if (!s.ok()) {
    EXPECT_EQ(s.code(), ErrorCode::kNumericalFailure) << s.message();
    return;
  }
  for (std::size_t r = 0; r < out.positions.size(); ++r) {
    const Float3& p = out.positions[r];
    const Float3& n = out.normals[r];
    ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) << r;
    ASSERT_TRUE(std::isfinite(n.x) && std::isfinite(n.y) && std::isfinite(n.z)) << r;
  }
}

// Never ok with a non-finite output, as the reference: detail near float's
// limit at α = 2 overflows the positions; frames 1e20 apart give finite
// positions whose normals overflow (refused, and accepted without normals);
// a huge α or translations at float's limit either fit or are refused.
TEST(FastUpsample, RefusesOutputsThatOverflow) {
  SyntheticBinding sb = sphere_binding(2, 0.01);
  const std::vector<CoarseFrame> frames = testing::random_frames(sb, 61);
  {
    UpsampleData data = sb.data();
    std::vector<Float4> detail(data.detail.size(), Float4{3e38f, 3e38f, 3e38f, 0.0f});
    data.detail = detail;
    Fast fast(data);
    const std::vector<float> alpha(data.example_count, 2.0f);
    const Status s = fast.run(frames, alpha);
    EXPECT_EQ(s.code(), ErrorCode::kNumericalFailure) << s.message();
    EXPECT_NE(std::string(s.message()).find("render vertex"), std::string::npos) << s.message();
  }
  const UpsampleData data = sb.data();
  Fast fast(data);
  const std::vector<float> alpha = testing::random_alpha(sb, 61);
  std::vector<CoarseFrame> apart = frames;
  for (std::size_t j = 0; j < apart.size(); ++j)
    for (int c = 0; c < 3; ++c) apart[j].translation[c] = 1e20f * (frames[j].translation[c] + static_cast<float>(j % 7));
  const Status s = fast.run(apart, alpha);
  EXPECT_EQ(s.code(), ErrorCode::kNumericalFailure) << s.message();
  EXPECT_NE(std::string(s.message()).find("normal of render vertex"), std::string::npos) << s.message();
  ASSERT_TRUE(fast.positions(alpha, 0, data.render_vertex_count).run().ok());
  for (const Float3& p : fast.out.positions) ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
  for (const float a : {1e20f, 1e30f, 3e38f}) {
    const std::vector<float> huge(data.example_count, a);
    expect_finite_or_refused(fast.run(frames, huge), fast.out);
  }
  std::vector<CoarseFrame> far = frames;
  for (std::size_t j = 0; j < far.size(); ++j) far[j].translation[0] = j % 2 == 0 ? 3.4e38f : -3.4e38f;
  expect_finite_or_refused(fast.run(far, alpha), fast.out);
}

TEST(FastUpsample, BadInputIsAnError) {
  const SyntheticBinding sb = bar_binding(20, 2);
  const UpsampleData data = sb.data();
  const std::vector<CoarseFrame> frames = testing::random_frames(sb, 71);
  const std::vector<float> alpha = testing::random_alpha(sb, 71);
  Fast fast(data);
  ASSERT_TRUE(fast.run(frames, alpha).ok());
  const std::uint32_t n = data.render_vertex_count;

  UpsampleLayout layout;
  EXPECT_EQ(UpsampleLayout::create(data, nullptr).code(), ErrorCode::kInvalidArgument);
  UpsampleData broken = data;
  std::vector<Influences> influences = sb.influences;
  influences[3].index[1] = data.coarse_vertex_count;
  broken.influences = influences;
  EXPECT_EQ(UpsampleLayout::create(broken, &layout).code(), ErrorCode::kCorruptAsset);
  broken = data;
  broken.detail = broken.detail.first(broken.detail.size() - 1);
  EXPECT_EQ(UpsampleLayout::create(broken, &layout).code(), ErrorCode::kCorruptAsset);

  UpsampleFrameJob prepare{&fast.layout, frames, &fast.frame};
  prepare.layout = nullptr;
  EXPECT_EQ(prepare.run().code(), ErrorCode::kInvalidArgument);
  prepare = {&fast.layout, std::span(frames).first(frames.size() - 1), &fast.frame};
  EXPECT_EQ(prepare.run().code(), ErrorCode::kInvalidArgument);
  std::vector<CoarseFrame> nan_frames = frames;
  nan_frames[2].rotation[1] = std::nanf("");
  prepare = {&fast.layout, nan_frames, &fast.frame};
  EXPECT_EQ(prepare.run().code(), ErrorCode::kNonFiniteInput);
  UpsampleFrame stranger;
  Fast other(data);
  ASSERT_TRUE(stranger.create(other.layout).ok());
  prepare = {&fast.layout, frames, &stranger};
  EXPECT_EQ(prepare.run().code(), ErrorCode::kInvalidArgument);

  UpsamplePositionsJob job = fast.positions(alpha, 0, n);
  EXPECT_TRUE(job.run().ok());
  UpsamplePositionsJob bad = job;
  bad.frame = nullptr;
  EXPECT_EQ(bad.run().code(), ErrorCode::kInvalidArgument);
  bad = job;
  bad.frame = &stranger;
  EXPECT_EQ(bad.run().code(), ErrorCode::kInvalidArgument);
  bad = job;
  bad.end = n + 1;
  EXPECT_EQ(bad.run().code(), ErrorCode::kInvalidArgument);
  bad = job;
  bad.begin = 5;
  bad.end = 4;
  EXPECT_EQ(bad.run().code(), ErrorCode::kInvalidArgument);
  bad = job;
  bad.positions = bad.positions.first(n - 1);
  EXPECT_EQ(bad.run().code(), ErrorCode::kInvalidArgument);
  bad = job;
  bad.alpha = {};
  EXPECT_EQ(bad.run().code(), ErrorCode::kInvalidArgument);
  std::vector<float> nan_alpha = alpha;
  nan_alpha[1] = INFINITY;
  bad = job;
  bad.alpha = nan_alpha;
  EXPECT_EQ(bad.run().code(), ErrorCode::kNonFiniteInput);
  bad = job;
  bad.kernel = static_cast<UpsampleKernel>(7);
  EXPECT_EQ(bad.run().code(), ErrorCode::kInvalidArgument);

  const UpsampleNormalsJob normals = fast.normals(0, n);
  EXPECT_TRUE(normals.run().ok());
  UpsampleNormalsJob bad_normals = normals;
  bad_normals.layout = nullptr;
  EXPECT_EQ(bad_normals.run().code(), ErrorCode::kInvalidArgument);
  bad_normals = normals;
  bad_normals.end = n + 1;
  EXPECT_EQ(bad_normals.run().code(), ErrorCode::kInvalidArgument);
  bad_normals = normals;
  bad_normals.frame = nullptr;
  EXPECT_EQ(bad_normals.run().code(), ErrorCode::kInvalidArgument);
  bad_normals = normals;
  bad_normals.normals = {};
  EXPECT_EQ(bad_normals.run().code(), ErrorCode::kInvalidArgument);

  // A shell vertex a triangle uses but no render vertex maps to.
  UpsampleData orphan = data;
  std::vector<std::uint32_t> render_to_shell(sb.render_to_shell);
  const std::uint32_t lost = render_to_shell[0];
  for (std::uint32_t& v : render_to_shell)
    if (v == lost) v = lost == 0 ? 1 : 0;
  orphan.render_to_shell = render_to_shell;
  EXPECT_EQ(UpsampleLayout::create(orphan, &layout).code(), ErrorCode::kCorruptAsset);
}


// ---- Per-coarse-vertex α (UpsampleJob::coarse_alpha, UpsamplePositionsJob::coarse_alpha)

// The same α at every coarse vertex, vertex-major.
std::vector<float> everywhere(const SyntheticBinding& sb, std::span<const float> alpha) {
  std::vector<float> out;
  for (std::size_t j = 0; j < sb.coarse_rest.size(); ++j) out.insert(out.end(), alpha.begin(), alpha.end());
  return out;
}

// The reference's rotation map v + 2w (u × v) + 2 u × (u × v), in double.
void rotate_by_hand(const double q[4], const double v[3], double out[3]) {
  const double a[3] = {q[1] * v[2] - q[2] * v[1], q[2] * v[0] - q[0] * v[2], q[0] * v[1] - q[1] * v[0]};
  const double b[3] = {q[1] * a[2] - q[2] * a[1], q[2] * a[0] - q[0] * a[2], q[0] * a[1] - q[1] * a[0]};
  for (int c = 0; c < 3; ++c) out[c] = v[c] + 2.0 * (q[3] * a[c] + b[c]);
}

// Shell vertex v by upsample.h's formula in double, its α blended by hand
// from the per-coarse-vertex weights: α_v,i = Σ_k w_k coarse_alpha[j_k, i].
Float3 shell_position_by_hand(const UpsampleData& d, std::span<const CoarseFrame> frames,
                              std::span<const float> coarse_alpha, std::uint32_t v) {
  const Influences& inf = d.influences[v];
  const Float4& P = d.shell_rest[v];
  const float* first = frames[inf.index[0]].rotation;
  double p[3] = {0, 0, 0}, qb[4] = {0, 0, 0, 0};
  for (std::uint32_t k = 0; k < kMaxInfluences; ++k) {
    const double w = inf.weight[k];
    if (w == 0.0) continue;
    const CoarseFrame& f = frames[inf.index[k]];
    const Float4& C = d.coarse_rest[inf.index[k]];
    const double q[4] = {f.rotation[0], f.rotation[1], f.rotation[2], f.rotation[3]};
    const double rel[3] = {double(P.x) - C.x, double(P.y) - C.y, double(P.z) - C.z};
    double r[3];
    rotate_by_hand(q, rel, r);
    for (int c = 0; c < 3; ++c) p[c] += w * (r[c] + f.translation[c]);
    const double dot = q[0] * first[0] + q[1] * first[1] + q[2] * first[2] + q[3] * first[3];
    for (int c = 0; c < 4; ++c) qb[c] += (dot < 0 ? -w : w) * q[c];
  }
  const double len = std::sqrt(qb[0] * qb[0] + qb[1] * qb[1] + qb[2] * qb[2] + qb[3] * qb[3]);
  for (double& c : qb) c /= len;
  double o[3] = {0, 0, 0};
  for (std::uint32_t i = 0; i < d.example_count; ++i) {
    double a = 0;
    for (std::uint32_t k = 0; k < kMaxInfluences; ++k)
      a += double(inf.weight[k]) * coarse_alpha[std::size_t{inf.index[k]} * d.example_count + i];
    const Float4& dv = d.detail[std::size_t{i} * d.shell_vertex_count + v];
    o[0] += a * dv.x;
    o[1] += a * dv.y;
    o[2] += a * dv.z;
  }
  double r[3];
  rotate_by_hand(qb, o, r);
  return {static_cast<float>(p[0] + r[0]), static_cast<float>(p[1] + r[1]), static_cast<float>(p[2] + r[2])};
}

// One α at every coarse vertex is the global α: the weights sum to 1, so the
// blend changes α by float rounding only.
TEST(UpsampleReference, TheSameCoarseAlphaEverywhereIsTheGlobalPath) {
  for (const SyntheticBinding& sb : {sphere_binding(8, 0.01), bar_binding(40, 4)}) {
    const UpsampleData data = sb.data();
    const std::vector<CoarseFrame> frames = testing::random_frames(sb, 81, 0.5);
    const std::vector<float> alpha = testing::random_alpha(sb, 81);
    const std::vector<float> coarse_alpha = everywhere(sb, alpha);
    const Output global = reference(data, frames, alpha), per_vertex = reference(data, frames, alpha, coarse_alpha);
    EXPECT_LE(largest_position_difference(global, per_vertex) / sb.diagonal, 1e-5);
    EXPECT_LE(largest_normal_difference(global, per_vertex), kNormalTolerance);
  }
}

// Varying per-vertex α: the reference's shell positions are the formula's,
// computed by hand for a few vertices, and differ from every global α's.
TEST(UpsampleReference, PerVertexAlphaIsTheInfluencesBlendOfTheCoarseAlpha) {
  const SyntheticBinding sb = bar_binding(40, 4, 1, 0.05);
  const UpsampleData data = sb.data();
  const std::vector<CoarseFrame> frames = testing::random_frames(sb, 82, 0.5);
  const std::vector<float> alpha = testing::random_alpha(sb, 82);
  const std::vector<float> coarse_alpha = testing::random_coarse_alpha(sb, 82);
  std::vector<Float3> scratch(data.shell_vertex_count);
  UpsampleJob job;
  job.data = &data;
  job.frames = frames;
  job.alpha = alpha;
  job.coarse_alpha = coarse_alpha;
  job.shell_scratch = scratch;
  const Status s = job.run_shell_pass();
  ASSERT_TRUE(s.ok()) << s.message();
  for (const std::uint32_t v : {0u, 7u, 123u, data.shell_vertex_count / 2, data.shell_vertex_count - 1}) {
    const Float3 by_hand = shell_position_by_hand(data, frames, coarse_alpha, v);
    EXPECT_LE(distance(scratch[v], by_hand) / sb.diagonal, 1e-6) << "shell vertex " << v;
  }
  const Output global = reference(data, frames, alpha), per_vertex = reference(data, frames, alpha, coarse_alpha);
  EXPECT_GT(largest_position_difference(global, per_vertex) / sb.diagonal, 1e-3) << "coarse_alpha was not used";
  for (std::uint32_t r = 0; r < data.render_vertex_count; ++r)
    ASSERT_EQ(std::memcmp(&per_vertex.positions[r], &scratch[data.render_to_shell[r]], sizeof(Float3)), 0) << r;
}

// A wrong size or a non-finite entry is refused, naming it, before anything
// is written; alpha is still required.
TEST(UpsampleReference, RefusesBadCoarseAlphaAndWritesNothing) {
  const SyntheticBinding sb = bar_binding(20, 3);
  const UpsampleData data = sb.data();
  const std::vector<CoarseFrame> frames = testing::random_frames(sb, 83);
  const std::vector<float> alpha = testing::random_alpha(sb, 83);
  std::vector<float> coarse_alpha = testing::random_coarse_alpha(sb, 83);
  const Float3 untouched{-7.0f, -7.0f, -7.0f};
  std::vector<Float3> scratch(data.shell_vertex_count, untouched), positions(data.render_vertex_count, untouched),
      normals(data.render_vertex_count, untouched);
  UpsampleJob job;
  job.data = &data;
  job.frames = frames;
  job.alpha = alpha;
  job.shell_scratch = scratch;
  job.positions = positions;
  job.normals = normals;
  const auto nothing_written = [&] {
    for (const std::vector<Float3>* v : {&scratch, &positions, &normals})
      for (const Float3& p : *v)
        if (std::memcmp(&p, &untouched, sizeof(Float3)) != 0) return false;
    return true;
  };
  const auto refuses = [&](std::span<const float> bad, ErrorCode code, const char* names) {
    UpsampleJob b = job;
    b.coarse_alpha = bad;
    for (const Status& s : {b.validate(), b.run(), b.run_shell_pass()}) {
      EXPECT_EQ(s.code(), code) << s.message();
      EXPECT_NE(std::string(s.message()).find(names), std::string::npos) << s.message();
    }
    EXPECT_TRUE(nothing_written());
  };
  refuses(std::span(coarse_alpha).first(coarse_alpha.size() - 1), ErrorCode::kInvalidArgument, "coarse_alpha");
  refuses(alpha, ErrorCode::kInvalidArgument, "coarse_alpha");  // the global α where per-vertex is expected
  const std::vector<float> longer(coarse_alpha.size() + 3, 0.5f);
  refuses(longer, ErrorCode::kInvalidArgument, "coarse_alpha");
  const std::size_t nan_at = 5 * 3 + 2;  // coarse vertex 5, example 2
  coarse_alpha[nan_at] = std::nanf("");
  refuses(coarse_alpha, ErrorCode::kNonFiniteInput, "coarse_alpha[17] (coarse vertex 5, example 2)");
  coarse_alpha[nan_at] = -INFINITY;
  refuses(coarse_alpha, ErrorCode::kNonFiniteInput, "coarse_alpha[17]");
  coarse_alpha[nan_at] = 0.25f;
  UpsampleJob no_alpha = job;
  no_alpha.alpha = {};
  no_alpha.coarse_alpha = coarse_alpha;
  EXPECT_EQ(no_alpha.run().code(), ErrorCode::kInvalidArgument);
  EXPECT_TRUE(nothing_written());
  job.coarse_alpha = coarse_alpha;
  EXPECT_TRUE(job.run().ok());
}

// The fast path with per-vertex α, both kernels, against the reference
// (aligned and unaligned signs), and the two kernels against each other.
TEST(FastUpsample, PerVertexAlphaMatchesReference) {
  struct Case {
    SyntheticBinding sb;
    std::uint32_t seed;
    double max_angle;
    bool aligned;
  };
  const Case cases[] = {{sphere_binding(8, 0.01), 91, 0.4, true},
                        {bar_binding(40, 4), 92, 0.2, true},
                        {bar_binding(40, 4, 2), 93, 3.1, false},
                        {bar_binding(5, 3), 94, 0.3, true}};
  for (const Case& c : cases) {
    const UpsampleData data = c.sb.data();
    const std::vector<CoarseFrame> frames = testing::random_frames(c.sb, c.seed, c.max_angle);
    const std::vector<float> alpha = testing::random_alpha(c.sb, c.seed);
    const std::vector<float> coarse_alpha = testing::random_coarse_alpha(c.sb, c.seed);
    const Output ref = reference(data, frames, alpha, coarse_alpha);
    const Output global = reference(data, frames, alpha);
    EXPECT_GT(largest_position_difference(ref, global) / c.sb.diagonal, 1e-4) << "seed " << c.seed;
    Fast portable(data), best(data);
    portable.coarse_alpha = best.coarse_alpha = coarse_alpha;
    ASSERT_TRUE(portable.run(frames, alpha, UpsampleKernel::kPortable).ok());
    ASSERT_TRUE(best.run(frames, alpha, UpsampleKernel::kBest).ok());
    for (const Fast* fast : {&portable, &best}) {
      EXPECT_EQ(fast->frame.signs_aligned(), c.aligned);
      EXPECT_LE(largest_position_difference(ref, fast->out) / c.sb.diagonal, kPositionTolerance) << "seed " << c.seed;
      EXPECT_LE(largest_normal_difference(ref, fast->out), kNormalTolerance) << "seed " << c.seed;
    }
    double largest_translation = 0;
    for (const CoarseFrame& f : frames)
      largest_translation = std::max(largest_translation, distance({f.translation[0], f.translation[1], f.translation[2]}, {}));
    EXPECT_LE(largest_position_difference(portable.out, best.out) / (c.sb.diagonal + largest_translation),
              kFastUpsampleKernelTolerance);
  }
}

// Ranges split anywhere give one run's bits with per-vertex α too, and the
// per-frame path allocates nothing.
TEST(FastUpsample, PerVertexAlphaRangesAndAllocations) {
  const SyntheticBinding sb = sphere_binding(8, 0.01);
  const UpsampleData data = sb.data();
  const std::vector<CoarseFrame> frames = testing::random_frames(sb, 95);
  const std::vector<float> alpha = testing::random_alpha(sb, 95);
  const std::vector<float> coarse_alpha = testing::random_coarse_alpha(sb, 95);
  const std::uint32_t n = data.render_vertex_count;
  for (const UpsampleKernel kernel : {UpsampleKernel::kPortable, UpsampleKernel::kBest}) {
    Fast whole(data), split(data), global(data);
    whole.coarse_alpha = split.coarse_alpha = coarse_alpha;
    ASSERT_TRUE(whole.run(frames, alpha, kernel).ok());
    ASSERT_TRUE(split.prepare(frames).ok());
    for (const auto& [begin, end] : {std::pair{13u, n}, std::pair{0u, 5u}, std::pair{5u, 13u}})
      ASSERT_TRUE(split.positions(alpha, begin, end, kernel).run().ok());
    ASSERT_TRUE(split.normals(0, n).run().ok());
    EXPECT_TRUE(same_bits(whole.out, split.out));

    testing::AllocationCounter counter;
    for (int frame = 0; frame < 3; ++frame) ASSERT_TRUE(whole.run(frames, alpha, kernel).ok());
    EXPECT_EQ(counter.count(), 0);

    ASSERT_TRUE(global.run(frames, alpha, kernel).ok());
    EXPECT_FALSE(same_bits(global.out, whole.out)) << "coarse_alpha was not used";
  }
}

TEST(FastUpsample, RefusesBadCoarseAlpha) {
  const SyntheticBinding sb = bar_binding(20, 3);
  const UpsampleData data = sb.data();
  const std::vector<CoarseFrame> frames = testing::random_frames(sb, 96);
  const std::vector<float> alpha = testing::random_alpha(sb, 96);
  std::vector<float> coarse_alpha = testing::random_coarse_alpha(sb, 96);
  Fast fast(data);
  ASSERT_TRUE(fast.prepare(frames).ok());
  const Output before = fast.out;
  const std::uint32_t n = data.render_vertex_count;
  UpsamplePositionsJob job = fast.positions(alpha, 0, n);
  const auto refuses = [&](std::span<const float> bad, ErrorCode code, const char* names) {
    UpsamplePositionsJob b = job;
    b.coarse_alpha = bad;
    const Status s = b.run();
    EXPECT_EQ(s.code(), code) << s.message();
    EXPECT_NE(std::string(s.message()).find(names), std::string::npos) << s.message();
    EXPECT_TRUE(same_bits(before, fast.out));
  };
  refuses(std::span(coarse_alpha).first(coarse_alpha.size() - 1), ErrorCode::kInvalidArgument, "coarse_alpha");
  refuses(alpha, ErrorCode::kInvalidArgument, "coarse_alpha");
  coarse_alpha[4 * 3 + 1] = std::nanf("");
  refuses(coarse_alpha, ErrorCode::kNonFiniteInput, "coarse_alpha[13] (coarse vertex 4, example 1)");
  coarse_alpha[4 * 3 + 1] = 0.5f;
  job.coarse_alpha = coarse_alpha;
  EXPECT_TRUE(job.run().ok());

  // Detail near float's limit at α = 2 per vertex overflows, refused as on the global path.
  const SyntheticBinding big = sphere_binding(2, 0.01);
  UpsampleData big_data = big.data();
  const std::vector<Float4> detail(big_data.detail.size(), Float4{3e38f, 3e38f, 3e38f, 0.0f});
  big_data.detail = detail;
  Fast overflowing(big_data);
  const std::vector<float> twos(big.coarse_rest.size() * big.example_count, 2.0f);
  overflowing.coarse_alpha = twos;
  const std::vector<float> zeros(big.example_count, 0.0f);
  for (const UpsampleKernel kernel : {UpsampleKernel::kPortable, UpsampleKernel::kBest}) {
    const Status s = overflowing.run(testing::random_frames(big, 97), zeros, kernel);
    EXPECT_EQ(s.code(), ErrorCode::kNumericalFailure) << s.message();
    EXPECT_NE(std::string(s.message()).find("render vertex"), std::string::npos) << s.message();
  }
}

}  // namespace
}  // namespace shellik

// The Vulkan upsampler against the CPU reference (shellik::UpsampleJob), on
// lavapipe in CI, with the Khronos validation layer (and its synchronisation
// validation) enabled: every test also checks that the layer reported nothing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "shellik/content/shapes.h"
#include "shellik/gpu/upsample_pass.h"
#include "nonmanifold_meshes.h"
#include "shellik/upsample.h"
#include "synthetic_binding.h"
#include "test_files.h"
#include "test_meshes.h"
#include "vk_test_device.h"

#if SHELLIK_GPU_TESTS_HAVE_BAKER
#include "shellik/asset.h"
#include "shellik/baker/bake.h"
#include "shellik/content/creature.h"
#include "shellik/baker/import.h"
#include "shellik/content/selection.h"
#include "shellik/instance.h"
#endif

namespace shellik {
namespace {

using gpu::GpuBinding;
using gpu::GpuInstance;
using gpu::UpsamplePass;
using testing::SyntheticBinding;
using testing::SyntheticBindingOptions;

struct CpuResult {
  std::vector<Float3> positions, normals;
};

CpuResult cpu_upsample(const UpsampleData& data, std::span<const CoarseFrame> frames, std::span<const float> alpha,
                       std::span<const float> coarse_alpha = {}) {
  CpuResult out;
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

struct Difference {
  double position = 0;  // largest |Δp| over the render vertices, in units of the bbox diagonal
  double normal = 0;    // largest |Δn| (unit normals)
  bool bad_w = false;   // some position.w != 1 or normal.w != 0
};

Difference compare(const CpuResult& cpu, const std::vector<RenderVertex>& gpu, double diagonal) {
  Difference d;
  for (std::size_t r = 0; r < gpu.size(); ++r) {
    const Float3& p = cpu.positions[r];
    const Float3& n = cpu.normals[r];
    const RenderVertex& g = gpu[r];
    const double dp = std::sqrt(std::pow(p.x - g.position[0], 2) + std::pow(p.y - g.position[1], 2) +
                                std::pow(p.z - g.position[2], 2));
    const double dn = std::sqrt(std::pow(n.x - g.normal[0], 2) + std::pow(n.y - g.normal[1], 2) +
                                std::pow(n.z - g.normal[2], 2));
    d.position = std::max(d.position, dp / diagonal);
    d.normal = std::max(d.normal, dn);
    if (g.position[3] != 1.0f || g.normal[3] != 0.0f) d.bad_w = true;
  }
  return d;
}

// Largest |Δp| between two CPU results, in units of the diagonal.
double largest_position_difference(const CpuResult& a, const CpuResult& b, double diagonal) {
  double d = 0;
  for (std::size_t r = 0; r < a.positions.size(); ++r)
    d = std::max(d, std::sqrt(std::pow(a.positions[r].x - b.positions[r].x, 2) +
                              std::pow(a.positions[r].y - b.positions[r].y, 2) +
                              std::pow(a.positions[r].z - b.positions[r].z, 2)));
  return d / diagonal;
}

// The GPU pass rounds differently from the CPU reference (3x4 matrices
// blended, fused multiply-adds, the fan's corner as origin of each face
// normal: docs/DECISIONS.md, "Fast GPU upsampling pass"). Positions within
// 1e-5 of the diagonal (the bound; measured up to 2e-7). Unit normals
// within 1e-3 (0.06°; measured up to 1.2e-4 on the elephant and the baked
// lion): recomputed from positions that differ by ~1e-7 of the diagonal,
// they differ by about that over the local edge length.
constexpr double kTolerance = 1e-5;
constexpr double kNormalTolerance = 1e-3;

class UpsamplePassTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    device_ = new testing::VulkanTestDevice();
    why_not_ = device_->create(/*validation=*/true, &validation_missing_);
    if (why_not_.empty()) {
      gpu::VulkanDeviceInfo info;
      info.physical_device = device_->physical_device();
      info.device = device_->device();
      info.queue_family_index = device_->queue_family();
      const Status s = UpsamplePass::create(info, &pass_);
      if (!s.ok()) why_not_ = std::string("UpsamplePass::create failed: ") + s.message();
    }
  }
  static void TearDownTestSuite() {
    pass_.reset();
    delete device_;
    device_ = nullptr;
  }

  void SetUp() override {
    if (!why_not_.empty() && pass_ == nullptr && device_->device() == VK_NULL_HANDLE)
      GTEST_SKIP() << "no Vulkan device to test the GPU pass on: " << why_not_
                   << " (on Debian: mesa-vulkan-drivers, and VK_DRIVER_FILES pointing at lavapipe)";
    ASSERT_TRUE(why_not_.empty()) << why_not_;
    ASSERT_FALSE(validation_missing_) << "VK_LAYER_KHRONOS_validation is not installed (Debian vulkan-validationlayers)";
    device_->clear_reports();
  }
  void TearDown() override {
    if (device_ != nullptr && device_->device() != VK_NULL_HANDLE) {
      EXPECT_EQ(device_->reported(), 0) << "the validation layer reported:\n" << device_->reports();
    }
  }

  std::unique_ptr<GpuBinding> upload(const UpsampleData& data, bool force_staging = false) {
    gpu::BindingOptions options;
    options.force_staging = force_staging;
    std::unique_ptr<GpuBinding> binding;
    const Status s = pass_->create_binding(data, options, &binding);
    EXPECT_TRUE(s.ok()) << s.message();
    if (binding && binding->upload_pending()) {
      EXPECT_EQ(device_->submit_and_wait([&](VkCommandBuffer cmd) { binding->record_upload(cmd); }), "");
      binding->release_staging();
    }
    return binding;
  }

  std::unique_ptr<GpuInstance> instance(const GpuBinding& binding, std::uint32_t slots = 1,
                                        bool force_transform_copy = false) {
    gpu::InstanceOptions options;
    options.slot_count = slots;
    options.force_transform_copy = force_transform_copy;
    std::unique_ptr<GpuInstance> inst;
    const Status s = pass_->create_instance(binding, options, &inst);
    EXPECT_TRUE(s.ok()) << s.message();
    return inst;
  }

  std::vector<RenderVertex> read(const GpuInstance& inst, std::uint32_t slot) {
    std::vector<RenderVertex> out(inst.binding().render_vertex_count());
    EXPECT_EQ(device_->read_buffer(inst.vertex_buffer(slot), out.size() * sizeof(RenderVertex), out.data()), "");
    return out;
  }

  // Uploads, runs one instance on the GPU and on the CPU, and compares;
  // `per_vertex_alpha`: with random per-coarse-vertex α.
  void expect_matches_cpu(const SyntheticBinding& sb, std::uint32_t seed, bool force_staging = false,
                          bool force_transform_copy = false, bool per_vertex_alpha = false) {
    const UpsampleData data = sb.data();
    std::unique_ptr<GpuBinding> binding = upload(data, force_staging);
    ASSERT_TRUE(binding);
    std::unique_ptr<GpuInstance> inst = instance(*binding, 1, force_transform_copy);
    ASSERT_TRUE(inst);
    const std::vector<CoarseFrame> frames = testing::random_frames(sb, seed);
    const std::vector<float> alpha = testing::random_alpha(sb, seed);
    const std::vector<float> coarse_alpha =
        per_vertex_alpha ? testing::random_coarse_alpha(sb, seed) : std::vector<float>();
    ASSERT_TRUE(inst->update(0, frames, alpha, coarse_alpha).ok());
    GpuInstance* const list[] = {inst.get()};
    Status recorded;
    ASSERT_EQ(device_->submit_and_wait([&](VkCommandBuffer cmd) { recorded = pass_->record(cmd, 0, list); }), "");
    ASSERT_TRUE(recorded.ok()) << recorded.message();
    const CpuResult cpu = cpu_upsample(data, frames, alpha, coarse_alpha);
    if (per_vertex_alpha) {
      EXPECT_GT(largest_position_difference(cpu, cpu_upsample(data, frames, alpha), sb.diagonal), 100 * kTolerance)
          << "the per-vertex α should move the mesh well beyond the tolerance";
    }
    const Difference d = compare(cpu, read(*inst, 0), sb.diagonal);
    EXPECT_LE(d.position, kTolerance) << "largest position difference / bbox diagonal";
    EXPECT_LE(d.normal, kNormalTolerance) << "largest normal difference";
    EXPECT_FALSE(d.bad_w) << "position.w must be 1 and normal.w 0";
    RecordProperty("max_position_error_over_diagonal", std::to_string(d.position));
    RecordProperty("max_normal_error", std::to_string(d.normal));
    std::printf("  %u shell / %u render / %u coarse vertices, %u examples: |dp|/diag %.3g, |dn| %.3g\n",
                data.shell_vertex_count, data.render_vertex_count, data.coarse_vertex_count, data.example_count,
                d.position, d.normal);
  }

  // A real mesh from the shared data ("poses/..."; skips where the file is
  // absent) or the project's creature as the build writes it
  // (testing::kCreaturePoseSet), with a synthetic binding (the baker's real
  // bindings will replace it).
  void expect_real_mesh_matches(const char* file, std::uint32_t coarse) {
#if SHELLIK_GPU_TESTS_HAVE_BAKER
    const bool own = std::string(file) == testing::kCreaturePoseSet;
    const std::string path = own ? testing::pose_set_file(file) : testing::shared_data_file(file);
    if (path.empty()) GTEST_SKIP() << "shared test data not found: " << file << " under " << testing::test_data_dir().string();
    PoseSet poses;
    const Status s = baker::import_pose_set_gltf(path, &poses);
    ASSERT_TRUE(s.ok()) << s.message();
    SyntheticBindingOptions o;
    o.coarse_count = coarse;
    o.example_count = static_cast<std::uint32_t>(std::min<std::size_t>(poses.examples.size(), 8));
    o.duplicated_render_vertices = 100;
    expect_matches_cpu(testing::make_synthetic_binding(poses.rest, poses.triangles, o), 21);
#else
    GTEST_SKIP() << "built without the baker, whose glTF importer loads " << file << " (coarse " << coarse << ")";
#endif
  }

#if SHELLIK_GPU_TESTS_HAVE_BAKER
  // A real bake: the asset's level-0 binding on the GPU, driven by a fixed-α
  // Instance's own frames and α, against Instance::upsample (the CPU path).
  void expect_baked_matches_cpu(const PoseSet& render, const baker::BakeDescription& description,
                                const std::vector<HandleTarget>& targets, const std::vector<double>& alpha) {
    std::vector<std::byte> bytes;
    const Status b = baker::bake(render, {}, description, &bytes);
    ASSERT_TRUE(b.ok()) << b.message();
    Asset asset;
    const Status o = Asset::open(bytes, &asset);
    ASSERT_TRUE(o.ok()) << o.message();
    InstanceConfig config;
    config.solve_alpha = false;
    config.upsampler = CpuUpsampler::kReference;  // the pass's contract is with UpsampleJob
    std::unique_ptr<Instance> character;
    ASSERT_TRUE(Instance::create(asset, config, &character).ok());
    ASSERT_TRUE(character->set_targets(targets).ok());
    SolveSettings settings;
    settings.max_iterations = 10;
    const SolveResult r = character->solve(settings, alpha);
    ASSERT_TRUE(r.status.ok()) << r.status.message();
    CpuResult cpu;
    cpu.positions.resize(asset.render_vertex_count());
    cpu.normals.resize(asset.render_vertex_count());
    ASSERT_TRUE(character->upsample(cpu.positions, cpu.normals).ok());

    std::unique_ptr<GpuBinding> binding = upload(asset.level(0).upsample);
    ASSERT_TRUE(binding);
    std::unique_ptr<GpuInstance> inst = instance(*binding);
    ASSERT_TRUE(inst);
    ASSERT_TRUE(inst->update(0, character->frames(), character->alpha_float()).ok());
    GpuInstance* const list[] = {inst.get()};
    Status recorded;
    ASSERT_EQ(device_->submit_and_wait([&](VkCommandBuffer cmd) { recorded = pass_->record(cmd, 0, list); }), "");
    ASSERT_TRUE(recorded.ok()) << recorded.message();
    const Difference d = compare(cpu, read(*inst, 0), asset.bbox_diagonal());
    EXPECT_LE(d.position, kTolerance);
    EXPECT_LE(d.normal, kNormalTolerance);
    EXPECT_FALSE(d.bad_w);
    std::printf("  baked: %u render / %u shell / %u coarse vertices, %u examples: |dp|/diag %.3g, |dn| %.3g\n",
                asset.render_vertex_count(), asset.shell_vertex_count(), asset.level(0).upsample.coarse_vertex_count,
                asset.example_count(), d.position, d.normal);
  }
#endif

  static testing::VulkanTestDevice* device_;
  static std::unique_ptr<UpsamplePass> pass_;
  static std::string why_not_;
  static bool validation_missing_;
};

testing::VulkanTestDevice* UpsamplePassTest::device_ = nullptr;
std::unique_ptr<UpsamplePass> UpsamplePassTest::pass_;
std::string UpsamplePassTest::why_not_;
bool UpsamplePassTest::validation_missing_ = false;

SyntheticBinding bar_binding(std::uint32_t coarse, std::uint32_t examples, std::uint32_t seed = 1) {
  const PoseSet bar = content::make_bar();
  SyntheticBindingOptions o;
  o.coarse_count = coarse;
  o.example_count = examples;
  o.seed = seed;
  return testing::make_synthetic_binding(bar.rest, bar.triangles, o);
}

SyntheticBinding helix_binding(std::uint32_t seed = 2) {
  const PoseSet helix = content::make_helix();
  SyntheticBindingOptions o;
  o.coarse_count = 60;
  o.example_count = 3;
  o.seed = seed;
  return testing::make_synthetic_binding(helix.rest, helix.triangles, o);
}

TEST_F(UpsamplePassTest, BarMatchesCpuReference) { expect_matches_cpu(bar_binding(40, 4), 11); }

TEST_F(UpsamplePassTest, HelixMatchesCpuReference) { expect_matches_cpu(helix_binding(), 12); }

TEST_F(UpsamplePassTest, StagingUploadMatchesCpuReference) {
  expect_matches_cpu(bar_binding(40, 4), 13, /*force_staging=*/true);
}

// The path of a device without host-visible device-local memory: update()
// writes host memory, record() copies it to the device before the dispatches.
TEST_F(UpsamplePassTest, TransformCopyMatchesCpuReference) {
  expect_matches_cpu(bar_binding(40, 4), 15, /*force_staging=*/true, /*force_transform_copy=*/true);
}

TEST_F(UpsamplePassTest, FewInfluencesAndNoExamples) { expect_matches_cpu(bar_binding(5, 0), 14); }

// A render mesh that leaves out some shell vertices (every copy of every 7th
// one): the layout appends the ones that remaining triangles use, and their
// neighbours' normals still see them.
TEST_F(UpsamplePassTest, ShellVerticesWithoutRenderVertex) {
  SyntheticBinding sb = bar_binding(40, 4, 7);
  std::erase_if(sb.render_to_shell, [](std::uint32_t v) { return v % 7 == 0; });
  expect_matches_cpu(sb, 15);
}

// The table may list, around a vertex, a triangle without that vertex (the
// reference sums whatever it lists): such a triangle becomes three fan pairs.
TEST_F(UpsamplePassTest, TriangleListedAroundAVertexItDoesNotTouch) {
  SyntheticBinding sb = bar_binding(40, 4, 8);
  const std::uint32_t triangle_count = static_cast<std::uint32_t>(sb.shell_triangles.size() / 3);
  for (std::uint32_t v = 0; v + 1 < sb.vertex_triangle_offsets.size(); v += 10) {
    const std::uint32_t first = sb.vertex_triangle_offsets[v];
    if (first == sb.vertex_triangle_offsets[v + 1]) continue;
    for (std::uint32_t t = 0; t < triangle_count; t += 17) {
      const std::uint32_t* tri = &sb.shell_triangles[3 * std::size_t{t}];
      if (tri[0] != v && tri[1] != v && tri[2] != v) {
        sb.vertex_triangles[first] = t;
        break;
      }
    }
  }
  expect_matches_cpu(sb, 16);
}

// A character-sized mesh of the project's own (about 4,400 vertices), so that
// it runs without the shared data; the elephant is the large one.
TEST_F(UpsamplePassTest, CreatureMatchesCpuReference) { expect_real_mesh_matches(testing::kCreaturePoseSet, 200); }

// A mesh as large as the elephant (42,321 vertices) of the project's own, so
// that the GPU pass is checked at that size without the shared data: the
// icosphere of six subdivisions, 40,962 vertices.
TEST_F(UpsamplePassTest, LargeGeneratedMeshMatchesCpuReference) {
  const PoseSet sphere = testing::icosphere(6);
  ASSERT_EQ(sphere.rest.size(), 40962u);
  SyntheticBindingOptions o;
  o.coarse_count = 500;
  o.example_count = 8;
  o.duplicated_render_vertices = 100;
  expect_matches_cpu(testing::make_synthetic_binding(sphere.rest, sphere.triangles, o), 22);
}

TEST_F(UpsamplePassTest, ElephantMatchesCpuReference) {
  expect_real_mesh_matches("poses/sumner_elephant_poses.glb", 500);
}

// The baker's own binding of the project's bar (always available) and of the
// lion (shared data): the GPU pass on a real asset equals the CPU path.
TEST_F(UpsamplePassTest, BakedBarMatchesCpuReference) {
#if SHELLIK_GPU_TESTS_HAVE_BAKER
  const content::BarParams params;
  const PoseSet bar = content::make_bar_pose_set(params);
  baker::BakeDescription description;
  description.levels = {150};
  baker::HandleSpec top, bottom;
  top.name = "top";
  bottom.name = "bottom";
  bottom.frozen = true;
  const std::int32_t last = (params.rings - 1) * params.segments;
  for (std::int32_t j = 0; j < params.segments; ++j) {
    bottom.vertices.push_back(j);
    top.vertices.push_back(last + j);
  }
  description.handles = {top, bottom};
  // Halfway through the 90° bend, a little of the twist, and the top pulled aside.
  const HandleTarget target{0, HandleTarget::Kind::kPoint, Vec3(0.6, 0.1, 3.6)};
  expect_baked_matches_cpu(bar, description, {target}, {0.5, 0.0, 0.3, 0.1});
#else
  GTEST_SKIP() << "built without the baker";
#endif
}

// Meshes the baker repaired (issue 16): split copies, glued pieces, normals
// over the faces of both sides of a cut. The pass matches the CPU on each.
TEST_F(UpsamplePassTest, RepairedMeshesMatchCpuReference) {
#if SHELLIK_GPU_TESTS_HAVE_BAKER
  for (const testing::BadMeshCase& c : testing::bad_mesh_cases()) {
    SCOPED_TRACE(c.name);
    baker::BakeDescription description;
    description.levels = {static_cast<std::int32_t>(c.poses.rest.size() / 2)};
    for (std::size_t h = 0; h < c.handles.size(); ++h) {
      baker::HandleSpec spec;
      spec.name = "h" + std::to_string(h);
      spec.vertices = {c.handles[h]};
      description.handles.push_back(spec);
    }
    const Vec3 pulled = c.poses.rest[static_cast<std::size_t>(c.handles[1])] + Vec3(0.05, 0.1, -0.05);
    expect_baked_matches_cpu(c.poses, description, {HandleTarget{1, HandleTarget::Kind::kPoint, pulled}}, {0.3, 0.4, 0.2});
  }
#else
  GTEST_SKIP() << "built without the baker";
#endif
}

TEST_F(UpsamplePassTest, BakedLionMatchesCpuReference) {
#if SHELLIK_GPU_TESTS_HAVE_BAKER
  const std::string path = testing::shared_data_file("poses/sumner_lion_poses.glb");
  if (path.empty()) GTEST_SKIP() << "shared test data not found: poses/sumner_lion_poses.glb under " << testing::test_data_dir().string();
  PoseSet lion;
  ASSERT_TRUE(baker::import_pose_set_gltf(path, &lion).ok());
  baker::BakeDescription description;
  description.levels = {500};
  const auto feet = content::lowest_vertex_per_quadrant(lion.rest, Vec3::UnitY(), Vec3::UnitZ());
  std::vector<HandleTarget> targets;
  for (int f = 0; f < 4; ++f) {
    baker::HandleSpec h;
    h.name = "foot" + std::to_string(f);
    h.vertices = {feet[static_cast<std::size_t>(f)]};
    description.handles.push_back(h);
    // Each foot where example 1 puts it.
    targets.push_back({f, HandleTarget::Kind::kPoint, lion.examples[1][static_cast<std::size_t>(feet[static_cast<std::size_t>(f)])]});
  }
  std::vector<double> alpha(lion.examples.size(), 0.0);
  alpha[1] = 0.7;
  alpha[2] = 0.3;
  expect_baked_matches_cpu(lion, description, targets, alpha);
#else
  GTEST_SKIP() << "built without the baker";
#endif
}

// The project's own creature (generated, so always available): the baker's
// binding with the feet where the gallop_extend example puts them.
TEST_F(UpsamplePassTest, BakedCreatureMatchesCpuReference) {
#if SHELLIK_GPU_TESTS_HAVE_BAKER
  const content::Creature creature = content::make_creature();
  ASSERT_FALSE(creature.poses.rest.empty());
  baker::BakeDescription description;
  description.levels = {500};
  std::vector<HandleTarget> targets;
  for (int f = 0; f < 4; ++f) {
    baker::HandleSpec h;
    h.name = content::kFootHandleNames[static_cast<std::size_t>(f)];
    h.vertices = {creature.feet[static_cast<std::size_t>(f)]};
    description.handles.push_back(h);
    targets.push_back({f, HandleTarget::Kind::kPoint,
                       creature.poses.examples[0][static_cast<std::size_t>(creature.feet[static_cast<std::size_t>(f)])]});
  }
  std::vector<double> alpha(creature.poses.examples.size(), 0.0);
  alpha[0] = 0.8;
  alpha[2] = 0.4;
  expect_baked_matches_cpu(creature.poses, description, targets, alpha);
#else
  GTEST_SKIP() << "built without the baker";
#endif
}

// 16 instances of two bindings, interleaved, each with its own frames and α,
// recorded in one command buffer into slot 1 of 2: each equals its CPU result,
// and slot 0 (updated with other values, not recorded) does not disturb it.
TEST_F(UpsamplePassTest, BatchOfSixteenInstances) {
  const SyntheticBinding sbs[2] = {bar_binding(40, 4, 5), helix_binding(6)};
  const UpsampleData datas[2] = {sbs[0].data(), sbs[1].data()};
  std::unique_ptr<GpuBinding> bindings[2] = {upload(datas[0]), upload(datas[1])};
  ASSERT_TRUE(bindings[0] && bindings[1]);
  constexpr int kCount = 16;
  std::vector<std::unique_ptr<GpuInstance>> owned;
  std::vector<GpuInstance*> list;
  std::vector<std::vector<CoarseFrame>> frames;
  std::vector<std::vector<float>> alphas;
  for (int i = 0; i < kCount; ++i) {
    const int which = i % 2;
    // Every fourth one on the transform-copy path, mixed in one record().
    owned.push_back(instance(*bindings[which], 2, /*force_transform_copy=*/i % 4 == 1));
    ASSERT_TRUE(owned.back());
    list.push_back(owned.back().get());
    const auto seed = static_cast<std::uint32_t>(100 + i);
    frames.push_back(testing::random_frames(sbs[which], seed, 0.1 + 0.02 * i));
    alphas.push_back(testing::random_alpha(sbs[which], seed));
    ASSERT_TRUE(owned.back()->update(1, frames.back(), alphas.back()).ok());
    const std::vector<CoarseFrame> other = testing::random_frames(sbs[which], seed + 1000);
    ASSERT_TRUE(owned.back()->update(0, other, testing::random_alpha(sbs[which], seed + 1000)).ok());
  }
  Status recorded;
  ASSERT_EQ(device_->submit_and_wait([&](VkCommandBuffer cmd) { recorded = pass_->record(cmd, 1, list); }), "");
  ASSERT_TRUE(recorded.ok()) << recorded.message();
  for (int i = 0; i < kCount; ++i) {
    const int which = i % 2;
    const Difference d = compare(cpu_upsample(datas[which], frames[i], alphas[i]), read(*owned[i], 1),
                                 sbs[which].diagonal);
    EXPECT_LE(d.position, kTolerance) << "instance " << i;
    EXPECT_LE(d.normal, kNormalTolerance) << "instance " << i;
  }
}

TEST_F(UpsamplePassTest, RejectsBadData) {
  const SyntheticBinding sb = bar_binding(40, 4);
  std::unique_ptr<GpuBinding> binding;

  UpsampleData short_detail = sb.data();
  short_detail.detail = short_detail.detail.first(short_detail.detail.size() - 1);
  Status s = pass_->create_binding(short_detail, {}, &binding);
  EXPECT_EQ(s.code(), ErrorCode::kCorruptAsset) << s.message();
  EXPECT_FALSE(binding);

  UpsampleData bad_count = sb.data();
  bad_count.render_vertex_count += 1;
  s = pass_->create_binding(bad_count, {}, &binding);
  EXPECT_EQ(s.code(), ErrorCode::kCorruptAsset) << s.message();

  UpsampleData bad_index = sb.data();
  std::vector<std::uint32_t> map(sb.render_to_shell);
  map[3] = bad_index.shell_vertex_count;
  bad_index.render_to_shell = map;
  s = pass_->create_binding(bad_index, {}, &binding);
  EXPECT_EQ(s.code(), ErrorCode::kCorruptAsset) << s.message();
  EXPECT_FALSE(binding);
}

TEST_F(UpsamplePassTest, RejectsBadUpdatesAndRecords) {
  const SyntheticBinding sb = bar_binding(40, 4);
  std::unique_ptr<GpuBinding> binding = upload(sb.data());
  ASSERT_TRUE(binding);
  std::unique_ptr<GpuInstance> inst = instance(*binding, 2);
  ASSERT_TRUE(inst);
  std::vector<CoarseFrame> frames = testing::random_frames(sb, 3);
  std::vector<float> alpha = testing::random_alpha(sb, 3);

  EXPECT_EQ(inst->update(0, std::span(frames).first(frames.size() - 1), alpha).code(), ErrorCode::kInvalidArgument);
  EXPECT_EQ(inst->update(2, frames, alpha).code(), ErrorCode::kInvalidArgument);
  alpha[1] = std::nanf("");
  EXPECT_EQ(inst->update(0, frames, alpha).code(), ErrorCode::kNonFiniteInput);
  alpha[1] = 0.5f;
  frames[7].rotation[2] = INFINITY;
  EXPECT_EQ(inst->update(0, frames, alpha).code(), ErrorCode::kNonFiniteInput);
  frames[7].rotation[2] = 0.0f;

  GpuInstance* const list[] = {inst.get()};
  GpuInstance* const null_list[] = {nullptr};
  Status s;
  ASSERT_EQ(device_->submit_and_wait([&](VkCommandBuffer cmd) {
    s = pass_->record(cmd, 0, list);  // slot 0 never updated successfully
    EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument) << s.message();
    s = pass_->record(cmd, 5, list);
    EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument) << s.message();
    s = pass_->record(cmd, 0, null_list);
    EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument) << s.message();
  }), "");

  // A binding on the staging path refuses to be used before its upload is recorded.
  gpu::BindingOptions staging;
  staging.force_staging = true;
  std::unique_ptr<GpuBinding> pending;
  ASSERT_TRUE(pass_->create_binding(sb.data(), staging, &pending).ok());
  ASSERT_TRUE(pending->upload_pending());
  std::unique_ptr<GpuInstance> early = instance(*pending);
  ASSERT_TRUE(early);
  ASSERT_TRUE(early->update(0, frames, alpha).ok());
  GpuInstance* const early_list[] = {early.get()};
  ASSERT_EQ(device_->submit_and_wait([&](VkCommandBuffer cmd) {
    s = pass_->record(cmd, 0, early_list);
    EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument) << s.message();
  }), "");

  gpu::InstanceOptions no_slots;
  no_slots.slot_count = 0;
  std::unique_ptr<GpuInstance> none;
  EXPECT_EQ(pass_->create_instance(*binding, no_slots, &none).code(), ErrorCode::kInvalidArgument);
}

TEST_F(UpsamplePassTest, ReportsItsMemory) {
  const SyntheticBinding sb = bar_binding(40, 4);
  const UpsampleData data = sb.data();
  std::unique_ptr<GpuBinding> binding = upload(data);
  ASSERT_TRUE(binding);
  // The header's formula: every shell vertex of the bar has a render vertex,
  // so the layout is the render vertices, and every listed triangle touches
  // its vertex: a fan entry each, plus one per strip (at most one more each).
  const std::size_t layout = data.render_vertex_count;
  std::size_t triangles = 0;
  for (std::uint32_t s : data.render_to_shell)
    triangles += data.vertex_triangle_offsets[s + 1] - data.vertex_triangle_offsets[s];
  const std::size_t arrays = 80 * layout + 16 * std::size_t{data.example_count} * layout +
                             4 * (std::size_t{data.render_vertex_count} + 1);
  EXPECT_GE(binding->memory_bytes(), arrays + 4 * triangles);
  EXPECT_LE(binding->memory_bytes(), arrays + 8 * triangles + 7 * 4096);
  std::unique_ptr<GpuInstance> inst = instance(*binding, 3);
  ASSERT_TRUE(inst);
  // lavapipe's memory is device local and host visible: no transform copies.
  const std::size_t coarse_alpha = 4 * std::size_t{data.coarse_vertex_count} * data.example_count;
  const std::size_t per_slot = 32 * data.coarse_vertex_count + 4 * data.example_count + 4 + coarse_alpha + 32 * layout;
  EXPECT_GE(inst->memory_bytes(), 3 * per_slot);
  EXPECT_LE(inst->memory_bytes(), 3 * per_slot + 9 * 4096);
  std::unique_ptr<GpuInstance> copying = instance(*binding, 3, /*force_transform_copy=*/true);
  ASSERT_TRUE(copying);
  const std::size_t copies = 32 * data.coarse_vertex_count + coarse_alpha;
  EXPECT_GE(copying->memory_bytes(), 3 * (per_slot + copies));
  EXPECT_LE(copying->memory_bytes(), 3 * (per_slot + copies) + 12 * 4096);
  EXPECT_EQ(inst->vertex_buffer_bytes(), 32u * data.render_vertex_count);
  EXPECT_EQ(inst->vertex_buffer(3), VK_NULL_HANDLE);
}


// Per-coarse-vertex α (GpuInstance::update's coarse_alpha) against the CPU
// reference given the same, on the direct path, the staging upload and the
// transform-copy path (which copies the per-vertex α too).
TEST_F(UpsamplePassTest, PerVertexAlphaMatchesCpuReference) {
  expect_matches_cpu(bar_binding(40, 4), 31, false, false, /*per_vertex_alpha=*/true);
  expect_matches_cpu(helix_binding(), 32, false, false, /*per_vertex_alpha=*/true);
  expect_matches_cpu(bar_binding(40, 4), 33, /*force_staging=*/true, /*force_transform_copy=*/true,
                     /*per_vertex_alpha=*/true);
  expect_matches_cpu(bar_binding(5, 3), 34, false, false, /*per_vertex_alpha=*/true);
}

// At the elephant's size, with 8 examples and 500 coarse vertices.
TEST_F(UpsamplePassTest, PerVertexAlphaOnALargeGeneratedMesh) {
  const PoseSet sphere = testing::icosphere(6);
  SyntheticBindingOptions o;
  o.coarse_count = 500;
  o.example_count = 8;
  o.duplicated_render_vertices = 100;
  expect_matches_cpu(testing::make_synthetic_binding(sphere.rest, sphere.triangles, o), 35, false, false,
                     /*per_vertex_alpha=*/true);
}

// The flag is per slot and per update: one slot with per-vertex α beside
// one without, then the first back to the global α; a refused update (wrong
// size, NaN: named) writes nothing, so the slot keeps its last frame.
TEST_F(UpsamplePassTest, PerVertexAlphaIsPerSlotAndPerUpdate) {
  const SyntheticBinding sb = bar_binding(40, 4, 9);
  const UpsampleData data = sb.data();
  std::unique_ptr<GpuBinding> binding = upload(data);
  ASSERT_TRUE(binding);
  for (const bool copy : {false, true}) {
    SCOPED_TRACE(copy ? "transform copy" : "direct");
    std::unique_ptr<GpuInstance> inst = instance(*binding, 2, copy);
    ASSERT_TRUE(inst);
    const std::vector<CoarseFrame> frames = testing::random_frames(sb, 41);
    const std::vector<float> alpha = testing::random_alpha(sb, 41);
    std::vector<float> coarse_alpha = testing::random_coarse_alpha(sb, 41);
    const CpuResult global = cpu_upsample(data, frames, alpha);
    const CpuResult per_vertex = cpu_upsample(data, frames, alpha, coarse_alpha);
    ASSERT_GT(largest_position_difference(global, per_vertex, sb.diagonal), 100 * kTolerance)
        << "the per-vertex α should move the mesh well beyond the tolerance";
    GpuInstance* const list[] = {inst.get()};
    const auto run_and_compare = [&](std::uint32_t slot, const CpuResult& expected, const char* what) {
      Status recorded;
      ASSERT_EQ(device_->submit_and_wait([&](VkCommandBuffer cmd) { recorded = pass_->record(cmd, slot, list); }),
                "");
      ASSERT_TRUE(recorded.ok()) << recorded.message();
      const Difference d = compare(expected, read(*inst, slot), sb.diagonal);
      EXPECT_LE(d.position, kTolerance) << what;
      EXPECT_LE(d.normal, kNormalTolerance) << what;
    };
    ASSERT_TRUE(inst->update(0, frames, alpha, coarse_alpha).ok());
    ASSERT_TRUE(inst->update(1, frames, alpha).ok());
    run_and_compare(0, per_vertex, "slot 0, per-vertex α");
    run_and_compare(1, global, "slot 1, global α");
    ASSERT_TRUE(inst->update(0, frames, alpha).ok());
    run_and_compare(0, global, "slot 0, back to the global α");

    Status s = inst->update(0, frames, alpha, std::span(coarse_alpha).first(coarse_alpha.size() - 1));
    EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument) << s.message();
    EXPECT_NE(std::string(s.message()).find("coarse_alpha"), std::string::npos) << s.message();
    s = inst->update(0, frames, alpha, alpha);
    EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument) << s.message();
    coarse_alpha[6 * 4 + 3] = std::nanf("");
    s = inst->update(0, frames, alpha, coarse_alpha);
    EXPECT_EQ(s.code(), ErrorCode::kNonFiniteInput) << s.message();
    EXPECT_NE(std::string(s.message()).find("coarse_alpha[27] (coarse vertex 6, example 3)"), std::string::npos)
        << s.message();
    run_and_compare(0, global, "slot 0 after refused updates");
  }
}

}  // namespace
}  // namespace shellik

// The bake's contract beyond reproduction: determinism, round trips on the
// project's own content, untrusted asset bytes, and bad descriptions.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <unistd.h>
#include <random>

#include "asset_patch.h"
#include "shellik/asset.h"
#include "shellik/asset_schema.h"
#include "shellik/baker/bake.h"
#include "shellik/baker/import_extras.h"
#include "shellik/baker/import.h"
#include "shellik/content/selection.h"
#include "shellik/content/shapes.h"
#include "shellik/frame_job.h"
#include "shellik/instance.h"
#include "shellik/rigid_fit.h"
#include "allocation_counter.h"
#include "baked_bar.h"
#include "test_meshes.h"

namespace shellik {
namespace {

using testing::bar_description;

std::vector<std::byte> bake_or_die(const PoseSet& poses, const baker::BakeDescription& d) {
  std::vector<std::byte> bytes;
  const Status s = baker::bake(poses, {}, d, &bytes);
  EXPECT_TRUE(s.ok()) << s.message();
  return bytes;
}

TEST(Bake, SameInputGivesIdenticalBytesWhateverTheThreadCount) {
  const PoseSet bar = content::make_bar_pose_set();
  baker::BakeDescription d = bar_description(bar);
  const auto a = bake_or_die(bar, d);
  const auto b = bake_or_die(bar, d);
  d.threads = 1;
  const auto c = bake_or_die(bar, d);
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a, b);
  EXPECT_EQ(a, c);
}

// A character-sized mesh (the project's creature as the build writes it,
// about 4,400 vertices and six examples) through the default decimation.
TEST(Bake, CreatureBakesIdenticallyTwice) {
  const std::string path = testing::pose_set_file(testing::kCreaturePoseSet);
  PoseSet creature;
  ASSERT_TRUE(baker::import_pose_set_gltf(path, &creature).ok()) << path;
  baker::BakeDescription d;  // defaults: levels 500 and 150, no handles
  const auto a = bake_or_die(creature, d);
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a, bake_or_die(creature, d));
}

TEST(Bake, BarRoundTripBendsTheBarWithTheTopHandle) {
  const PoseSet bar = content::make_bar_pose_set();
  const auto bytes = bake_or_die(bar, bar_description(bar));
  Asset asset;
  ASSERT_TRUE(Asset::open(bytes, &asset).ok());
  EXPECT_EQ(asset.render_vertex_count(), bar.rest.size());
  EXPECT_EQ(asset.example_count(), 4u);
  EXPECT_EQ(asset.example_name(1), "bend_180");
  const std::int32_t top = asset.find_handle("top");
  ASSERT_GE(top, 0);
  EXPECT_EQ(asset.find_handle("nope"), -1);

  std::unique_ptr<Instance> instance;
  ASSERT_TRUE(Instance::create(asset, {}, &instance).ok());
  std::vector<Float3> positions(asset.render_vertex_count()), normals(asset.render_vertex_count());
  // Frame after frame the top cap moves rigidly to where bend_90 puts it
  // (rotation slerped, translation interpolated), warm started frame to frame.
  std::vector<Vec3> top_rest, top_bent;
  for (std::uint32_t v : asset.handle_shell_vertices(static_cast<std::uint32_t>(top))) {
    top_rest.push_back(bar.rest[v]);
    top_bent.push_back(bar.examples[0][v]);
  }
  const Eigen::Isometry3d goal = best_rigid_motion(top_rest, top_bent);
  const Eigen::Quaterniond goal_rotation(goal.rotation());
  double last_error = 0;
  for (int frame = 1; frame <= 20; ++frame) {
    const double t = frame / 20.0;
    HandleTarget target;
    target.handle = top;
    target.kind = HandleTarget::Kind::kTransform;
    target.transform.leftCols<3>() = Eigen::Quaterniond::Identity().slerp(t, goal_rotation).toRotationMatrix();
    target.transform.col(3) = t * goal.translation();
    FrameJob job;
    job.instance = instance.get();
    job.targets = std::span(&target, 1);
    job.settings = SolveSettings{};  // each frame solved to convergence
    job.positions = positions;
    job.normals = normals;
    ASSERT_TRUE(job.run().ok()) << job.result.status.message();
    last_error = job.result.max_handle_error;
    for (std::size_t v = 0; v < positions.size(); ++v) {
      ASSERT_TRUE(std::isfinite(positions[v].x) && std::isfinite(positions[v].y) && std::isfinite(positions[v].z));
      const double n = std::sqrt(normals[v].x * normals[v].x + normals[v].y * normals[v].y + normals[v].z * normals[v].z);
      ASSERT_NEAR(n, 1.0, 1e-4);
    }
  }
  EXPECT_LT(last_error, 1e-3);
  // The frozen bottom stays at rest on the render mesh, through the binding.
  const std::int32_t bottom = asset.find_handle("bottom");
  for (std::uint32_t v : asset.handle_shell_vertices(static_cast<std::uint32_t>(bottom))) {
    const Vec3 p(positions[v].x, positions[v].y, positions[v].z);
    EXPECT_LT((p - bar.rest[v]).norm(), 1e-4) << v;
  }
  // The cap where bend_90 puts it makes α pick bend_90, and the render mesh
  // follows that example closely.
  EXPECT_GT(instance->alpha()[0], 0.5);
  double mean = 0;
  for (std::size_t v = 0; v < positions.size(); ++v)
    mean += (Vec3(positions[v].x, positions[v].y, positions[v].z) - bar.examples[0][v]).norm();
  mean /= static_cast<double>(positions.size());
  std::printf("[ bar ] alpha %.3f %.3f %.3f %.3f, mean distance to bend_90 %.4f (bar length 4)\n", instance->alpha()[0],
              instance->alpha()[1], instance->alpha()[2], instance->alpha()[3], mean);
  EXPECT_LT(mean, 0.04);
}

TEST(Bake, ObviousMistakesInTheDescriptionAreNamed) {
  const PoseSet bar = content::make_bar_pose_set();
  std::vector<std::byte> bytes;
  auto fails_with = [&](const baker::BakeDescription& d, ErrorCode code, const char* needle) {
    const Status s = baker::bake(bar, {}, d, &bytes);
    EXPECT_EQ(s.code(), code) << s.message();
    EXPECT_NE(std::strstr(s.message(), needle), nullptr) << s.message();
  };
  baker::BakeDescription d;
  d.handles = {{"foot", {100000}, "", 1, "", false}};
  fails_with(d, ErrorCode::kIndexOutOfRange, "foot");
  d.handles = {{"foot", {}, "Hip", 1, "", false}};
  fails_with(d, ErrorCode::kInvalidArgument, "Hip");
  d.handles = {{"foot", {}, "", 1, "_PAINT", false}};
  fails_with(d, ErrorCode::kInvalidArgument, "_PAINT");
  d.handles = {{"a", {1}, "", 1, "", false}, {"a", {2}, "", 1, "", false}};
  fails_with(d, ErrorCode::kInvalidArgument, "two handles");
  d.handles.clear();
  d.exclude_examples = {"bend_45"};
  fails_with(d, ErrorCode::kInvalidArgument, "bend_45");
  d.exclude_examples.clear();
  d.levels = {3};
  fails_with(d, ErrorCode::kInvalidArgument, "level");
  d.levels.clear();
  d.stiffness_attribute = "_STIFF";
  fails_with(d, ErrorCode::kInvalidArgument, "_STIFF");
  EXPECT_TRUE(bytes.empty());

  baker::BakeDescription parsed;
  EXPECT_FALSE(baker::parse_bake_description("{\"levles\": [100]}", "bake.json", &parsed).ok());
  EXPECT_FALSE(baker::parse_bake_description("{\"handles\": [{\"name\": \"x\"}]}", "bake.json", &parsed).ok());
  EXPECT_FALSE(baker::parse_bake_description("{ nope", "bake.json", &parsed).ok());
  const Status ok = baker::parse_bake_description(
      R"({"levels": [200, 80], "handles": [{"name": "top", "vertices": [1, 2]}, {"name": "hips", "node": "Hip",
          "node_vertex_count": 5, "frozen": true}], "bend_drop_margin": 0.5})",
      "bake.json", &parsed);
  ASSERT_TRUE(ok.ok()) << ok.message();
  EXPECT_EQ(parsed.levels, (std::vector<std::int32_t>{200, 80}));
  ASSERT_EQ(parsed.handles.size(), 2u);
  EXPECT_EQ(parsed.handles[1].node, "Hip");
  EXPECT_TRUE(parsed.handles[1].frozen);
  EXPECT_EQ(parsed.bend_drop_margin, 0.5);
}

TEST(Bake, HandlesFromAPaintedAttribute) {
  const PoseSet bar = content::make_bar_pose_set();
  baker::BakeExtras extras;
  std::vector<float> paint(bar.rest.size(), 0.0f);
  std::size_t painted = 0;
  for (std::size_t v = 0; v < bar.rest.size(); ++v)
    if (bar.rest[v].z() > 3.99) {
      paint[v] = 1.0f;
      ++painted;
    }
  extras.vertex_attributes.emplace_back("_TOP", paint);
  baker::BakeDescription d;
  d.levels = {150};
  d.handles = {{"top", {}, "", 1, "_TOP", false}};
  std::vector<std::byte> bytes;
  ASSERT_TRUE(baker::bake(bar, extras, d, &bytes).ok());
  Asset asset;
  ASSERT_TRUE(Asset::open(bytes, &asset).ok());
  ASSERT_EQ(asset.handle_count(), 1u);
  EXPECT_EQ(asset.handle_shell_vertices(0).size(), painted);
  for (std::uint32_t v : asset.handle_shell_vertices(0)) EXPECT_GT(bar.rest[v].z(), 3.99);
}

TEST(Bake, StiffnessAttributeStiffensTheShellLocally) {
  const PoseSet bar = content::make_bar_pose_set();
  baker::BakeDescription d = bar_description(bar);
  baker::BakeExtras extras;
  std::vector<float> stiffness(bar.rest.size(), 1.0f);
  for (std::size_t v = 0; v < bar.rest.size(); ++v)
    if (bar.rest[v].z() > 2.0) stiffness[v] = 10.0f;
  extras.vertex_attributes.emplace_back("_STIFFNESS", stiffness);
  d.stiffness_attribute = "_STIFFNESS";
  std::vector<std::byte> soft_bytes, stiff_bytes;
  ASSERT_TRUE(baker::bake(bar, {}, bar_description(bar), &soft_bytes).ok());
  ASSERT_TRUE(baker::bake(bar, extras, d, &stiff_bytes).ok());
  Asset soft, stiff;
  ASSERT_TRUE(Asset::open(soft_bytes, &soft).ok());
  ASSERT_TRUE(Asset::open(stiff_bytes, &stiff).ok());
  const ShellModel& a = soft.level(0).model;
  const ShellModel& b = stiff.level(0).model;
  ASSERT_EQ(a.edge_count(), b.edge_count());
  int stiffer = 0;
  for (std::int32_t e = 0; e < a.edge_count(); ++e) {
    const double ratio = b.stretch_weight()[static_cast<std::size_t>(e)] / a.stretch_weight()[static_cast<std::size_t>(e)];
    EXPECT_TRUE(std::abs(ratio - 1.0) < 1e-9 || std::abs(ratio - 5.5) < 1e-9 || std::abs(ratio - 10.0) < 1e-9) << ratio;
    stiffer += ratio > 1.0 ? 1 : 0;
  }
  EXPECT_GT(stiffer, a.edge_count() / 3);
}

// Untrusted bytes: every truncation, and random byte flips both with the
// checksum left stale (rejected by the CRC) and recomputed (so the schema's
// own checks must catch the damage). Never a crash; run under ASan in CI.
TEST(Bake, CorruptAssetsAreRejectedOrValid) {
  const PoseSet bar = content::make_bar_pose_set();
  baker::BakeDescription d = bar_description(bar);
  d.levels = {60};
  const auto bytes = bake_or_die(bar, d);
  // Every truncation, as a shorter view of the same bytes (and, for the
  // first few KB, as its own exact-size copy, so ASan sees the end).
  for (std::size_t size = 0; size < bytes.size(); ++size) {
    Asset asset;
    if (size < 4096) {
      std::vector<std::byte> cut(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(size));
      ASSERT_FALSE(Asset::open(cut, &asset).ok()) << size;
    } else {
      ASSERT_FALSE(Asset::open(std::span(bytes).first(size), &asset).ok()) << size;
    }
  }
  std::mt19937 rng(7);
  int rejected = 0, accepted = 0;
  for (int trial = 0; trial < 1500; ++trial) {
    std::vector<std::byte> damaged = bytes;
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int f = 0; f < flips; ++f)
      damaged[rng() % damaged.size()] ^= static_cast<std::byte>(1u << (rng() % 8));
    if (trial % 2 == 1) testing::reseal(&damaged);  // so that the damage reaches the section checks
    Asset asset;
    const Status s = Asset::open(damaged, &asset);
    if (!s.ok()) {
      ++rejected;
      EXPECT_NE(s.message()[0], '\0');
      continue;
    }
    ++accepted;
    // Whatever loads must be usable: an instance solves and upsamples.
    std::unique_ptr<Instance> instance;
    if (!Instance::create(asset, {}, &instance).ok()) continue;
    std::vector<Float3> positions(asset.render_vertex_count());
    FrameJob job;
    job.instance = instance.get();
    job.positions = positions;
    job.settings.max_iterations = 3;
    (void)job.run();
  }
  std::printf("[ corrupt ] %d rejected, %d loaded (flips in padding or values that stay valid)\n", rejected, accepted);
  EXPECT_GT(rejected, 700);
}


// After the cold start a frame allocates nothing: solve, frames and upsampling.
TEST(Bake, WarmFramesAllocateNothing) {
  const PoseSet bar = content::make_bar_pose_set();
  const auto bytes = bake_or_die(bar, bar_description(bar, /*frozen_bottom=*/false));
  Asset asset;
  ASSERT_TRUE(Asset::open(bytes, &asset).ok());
  std::unique_ptr<Instance> instance;
  ASSERT_TRUE(Instance::create(asset, {}, &instance).ok());
  std::vector<Float3> positions(asset.render_vertex_count()), normals(asset.render_vertex_count());
  HandleTarget target{0, HandleTarget::Kind::kPoint, Vec3(0, 0, 4)};
  FrameJob job;
  job.instance = instance.get();
  job.settings.max_iterations = 3;  // several iterations per frame, not just the one of the default budget
  job.targets = std::span(&target, 1);
  job.positions = positions;
  job.normals = normals;
  ASSERT_TRUE(job.run().ok());  // the cold start may allocate
  long allocations = 0;
  for (int frame = 1; frame <= 10; ++frame) {
    target.point = Vec3(0.05 * frame, 0, 4 - 0.01 * frame);
    testing::AllocationCounter counter;
    ASSERT_TRUE(job.run().ok());
    allocations += counter.count();
  }
  EXPECT_EQ(allocations, 0);
}


// Bad per-frame input through the frame job: a clear error, the state kept;
// an unreachable target: a finite pose, the handle as close as the shell allows.
TEST(Bake, FrameJobRejectsBadTargetsAndSurvivesUnreachableOnes) {
  const PoseSet bar = content::make_bar_pose_set();
  const auto bytes = bake_or_die(bar, bar_description(bar));
  Asset asset;
  ASSERT_TRUE(Asset::open(bytes, &asset).ok());
  std::unique_ptr<Instance> instance;
  ASSERT_TRUE(Instance::create(asset, {}, &instance).ok());
  std::vector<Float3> positions(asset.render_vertex_count());
  HandleTarget target{0, HandleTarget::Kind::kPoint, Vec3(0.5, 0, 3.9)};
  FrameJob job;
  job.instance = instance.get();
  job.targets = std::span(&target, 1);
  job.positions = positions;
  ASSERT_TRUE(job.run().ok());
  const std::vector<Vec3> before(instance->coarse_positions().begin(), instance->coarse_positions().end());

  target.point.x() = std::nan("");
  EXPECT_EQ(job.run().code(), ErrorCode::kNonFiniteInput);
  target.point = Vec3(0.5, 0, 3.9);
  target.handle = 7;
  EXPECT_EQ(job.run().code(), ErrorCode::kInvalidArgument);
  target.handle = 1;  // frozen
  EXPECT_EQ(job.run().code(), ErrorCode::kInvalidArgument);
  std::vector<Float3> short_positions(10);
  job.positions = short_positions;
  target.handle = 0;
  EXPECT_EQ(job.run().code(), ErrorCode::kInvalidArgument);
  for (std::size_t v = 0; v < before.size(); ++v) EXPECT_EQ(instance->coarse_positions()[v], before[v]);

  job.positions = positions;
  target.point = Vec3(0, 0, 400);  // a hundred bar lengths away
  job.settings.max_iterations = 20;
  const Status s = job.run();
  EXPECT_TRUE(s.ok()) << s.message();
  for (const Float3& p : positions) ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
  for (const double a : instance->alpha()) EXPECT_TRUE(std::isfinite(a));
}


// Review findings, each pinned by a test.
TEST(Bake, ReviewFindingsStayFixed) {
  const PoseSet bar = content::make_bar_pose_set();
  const auto top_ring = content::vertices_with_axis_coord_above(bar.rest, Vec3::UnitZ(), 3.99);
  std::vector<std::byte> bytes;

  // A vertex in a frozen and a target handle is refused at bake time.
  baker::BakeDescription overlap;
  overlap.levels = {150};
  overlap.handles = {{"top", top_ring, "", 1, "", false}, {"top_frozen", top_ring, "", 1, "", true}};
  const Status o = baker::bake(bar, {}, overlap, &bytes);
  EXPECT_EQ(o.code(), ErrorCode::kInvalidArgument);
  EXPECT_NE(std::strstr(o.message(), "frozen"), nullptr) << o.message();

  bytes = bake_or_die(bar, bar_description(bar, /*frozen_bottom=*/false));

  // A rejected frame job changes nothing (the α count is checked up front).
  {
    Asset asset;
    ASSERT_TRUE(Asset::open(bytes, &asset).ok());
    InstanceConfig config;
    config.solve_alpha = false;
    std::unique_ptr<Instance> instance;
    ASSERT_TRUE(Instance::create(asset, config, &instance).ok());
    std::vector<double> alpha(asset.example_count() + 1, 0.0);
    HandleTarget target{0, HandleTarget::Kind::kPoint, Vec3(1.5, 0, 3.5)};
    FrameJob job;
    job.instance = instance.get();
    job.targets = std::span(&target, 1);
    job.alpha = alpha;
    EXPECT_FALSE(job.validate().ok());
    EXPECT_EQ(job.run().code(), ErrorCode::kInvalidArgument);
    alpha.pop_back();
    job.alpha = alpha;
    job.targets = {};
    ASSERT_TRUE(job.run().ok());
    EXPECT_LT(job.result.max_handle_error, 1e-6);
    const Vec3 top = instance->coarse_positions()[asset.level(0).handle_vertices[0]];
    EXPECT_NEAR(top.z(), 4.0, 1e-6);  // still at rest, not at the rejected 3.5
  }

  // Finite but absurd values that would overflow the float upsampler.
  auto patched = [&](std::uint32_t type, std::size_t float_index, float value) {
    return testing::patched_section(bytes, type, 4 * float_index, value);
  };
  Asset asset;
  EXPECT_EQ(Asset::open(patched(asset::kShellRestSection, 0, 3e38f), &asset).code(), ErrorCode::kCorruptAsset);
  EXPECT_EQ(Asset::open(patched(asset::level_section(0, asset::kLevelDetail), 0, 3e38f), &asset).code(),
            ErrorCode::kCorruptAsset);
  EXPECT_EQ(Asset::open(patched(asset::kRenderRestSection, 5, 50.0f), &asset).code(), ErrorCode::kCorruptAsset);
  // A blob that does not start on a 16-byte boundary says so.
  std::vector<std::byte> shifted(bytes.size() + 4);
  std::memcpy(shifted.data() + 4, bytes.data(), bytes.size());
  const Status m = Asset::open(std::span(shifted).subspan(4), &asset);
  EXPECT_FALSE(m.ok());
  EXPECT_NE(std::strstr(m.message(), "aligned"), nullptr) << m.message();
}

TEST(Bake, ReportSurvivesNamesThatAreNotUtf8) {
  baker::BakeReport report;
  report.example_names = {"pose_\xe9"};
  EXPECT_NE(baker::report_to_json(report).find("pose_"), std::string::npos);
}


std::string base64(const std::vector<unsigned char>& bytes) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t n = (std::uint32_t{bytes[i]} << 16) | (i + 1 < bytes.size() ? bytes[i + 1] << 8 : 0u) |
                            (i + 2 < bytes.size() ? bytes[i + 2] : 0u);
    out += table[(n >> 18) & 63];
    out += table[(n >> 12) & 63];
    out += i + 1 < bytes.size() ? table[(n >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? table[n & 63] : '=';
  }
  return out;
}

// The extras follow the mesh the poses came from: for a skinned file, the
// skinned node's mesh with all its primitives merged (as the skinned importer
// merges them) and positions in that node's frame; for morph targets,
// meshes[0].primitives[0].
TEST(Bake, ExtrasComeFromTheMeshThePosesCameFrom) {
  // Two meshes: mesh 0 (one triangle, unskinned) and mesh 1 (two primitives
  // of one triangle each, skinned, under a node translated by (0, 0, 5)).
  std::vector<unsigned char> buffer;
  auto floats = [&](std::initializer_list<float> values) {
    const std::size_t offset = buffer.size();
    for (float f : values) {
      unsigned char b[4];
      std::memcpy(b, &f, 4);
      buffer.insert(buffer.end(), b, b + 4);
    }
    return offset;
  };
  const std::size_t p0 = floats({0, 0, 0, 1, 0, 0, 0, 1, 0}), a0 = floats({0.1f, 0.2f, 0.3f});
  const std::size_t p1 = floats({0, 0, 0, 1, 0, 0, 0, 1, 0}), a1 = floats({1, 0, 1});
  const std::size_t p2 = floats({0, 0, 1, 1, 0, 1, 0, 1, 1}), a2 = floats({0, 1, 0});
  std::string views, accessors;
  int index = 0;
  for (auto [offset, vec3] : std::vector<std::pair<std::size_t, bool>>{{p0, true}, {a0, false}, {p1, true}, {a1, false},
                                                                       {p2, true}, {a2, false}}) {
    views += std::string(index ? "," : "") + "{\"buffer\":0,\"byteOffset\":" + std::to_string(offset) +
             ",\"byteLength\":" + std::to_string(vec3 ? 36 : 12) + "}";
    accessors += std::string(index ? "," : "") + "{\"bufferView\":" + std::to_string(index) +
                 ",\"componentType\":5126,\"count\":3,\"type\":\"" + (vec3 ? "VEC3" : "SCALAR") + "\"" +
                 (vec3 ? ",\"min\":[0,0,0],\"max\":[1,1,1]" : "") + "}";
    ++index;
  }
  const std::string json =
      "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[0,1,2]}],"
      "\"nodes\":[{\"mesh\":0},{\"mesh\":1,\"skin\":0,\"translation\":[0,0,5]},{\"name\":\"Joint\",\"translation\":[0,0,6]}],"
      "\"skins\":[{\"joints\":[2]}],"
      "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0,\"_PAINT\":1}}]},"
      "{\"primitives\":[{\"attributes\":{\"POSITION\":2,\"_PAINT\":3}},{\"attributes\":{\"POSITION\":4,\"_PAINT\":5}}]}],"
      "\"buffers\":[{\"byteLength\":" + std::to_string(buffer.size()) +
      ",\"uri\":\"data:application/octet-stream;base64," + base64(buffer) + "\"}],"
      "\"bufferViews\":[" + views + "],\"accessors\":[" + accessors + "]}";
  const std::string path = ::testing::TempDir() + "/shellik_extras_" + std::to_string(::getpid()) + ".gltf";
  {
    std::ofstream out(path);
    out << json;
  }
  baker::BakeExtras first, skinned;
  const Status f = baker::import_gltf_extras(path, baker::ExtrasMesh::kFirstMesh, &first);
  const Status s = baker::import_gltf_extras(path, baker::ExtrasMesh::kSkinnedMesh, &skinned);
  std::remove(path.c_str());
  ASSERT_TRUE(f.ok()) << f.message();
  ASSERT_TRUE(s.ok()) << s.message();
  ASSERT_EQ(first.vertex_attributes.size(), 1u);
  EXPECT_EQ(first.vertex_attributes[0].second, (std::vector<float>{0.1f, 0.2f, 0.3f}));
  ASSERT_EQ(skinned.vertex_attributes.size(), 1u);
  EXPECT_EQ(skinned.vertex_attributes[0].second, (std::vector<float>{1, 0, 1, 0, 1, 0}));
  ASSERT_EQ(first.node_positions.size(), 1u);
  EXPECT_LT((first.node_positions[0].second - Vec3(0, 0, 6)).norm(), 1e-12);    // mesh 0's node is at the origin
  ASSERT_EQ(skinned.node_positions.size(), 1u);
  EXPECT_LT((skinned.node_positions[0].second - Vec3(0, 0, 1)).norm(), 1e-12);  // in the skinned node's frame
}

}  // namespace
}  // namespace shellik

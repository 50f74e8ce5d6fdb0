// Skinned glTF import: SimpleSkin (the project's own copy of the glTF
// tutorial's skin, tests/support/simple_skin.h, checked against the tutorial's
// file where the shared data has it) evaluated by hand from the glTF formula
// (LINEAR slerp, STEP, CUBICSPLINE); the Fox, CesiumMan and the project's
// skinned bar (tests/support/skinned_bar.h) against the keyframes read
// independently from the files, rigid single-joint parts, continuity in time;
// three.js reference positions; and malformed files that must fail cleanly
// with the right code and a message naming the file.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fixtures/skinned_reference.h"
#include "shellik/baker/import_skinned.h"
#include "shellik/topology.h"
#include "simple_skin.h"
#include "skinned_bar.h"
#include "test_files.h"

namespace shellik::baker {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Mat4 = Eigen::Matrix4d;

const fs::path kData = shellik::testing::test_data_dir();
const fs::path kSkinned = kData / "skinned";
const fs::path kFox = kSkinned / "Fox.glb";
const fs::path kCesiumMan = kSkinned / "CesiumMan.glb";
const fs::path kSimpleSkin = kSkinned / "SimpleSkin.gltf";
const fs::path kRiggedSimple = kSkinned / "RiggedSimple.glb";

using testing::describe;
using testing::read_bytes;
using testing::write_bytes;

double bbox_diagonal(const std::vector<Vec3>& p) {
  Vec3 lo = p[0];
  Vec3 hi = p[0];
  for (const Vec3& v : p) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  return (hi - lo).norm();
}

double max_distance(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double d = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, (a[i] - b[i]).norm());
  return d;
}

// ------------------------------------------------- an independent GLB reader

// Reads a .glb's JSON and BIN chunk and its accessors (float and unsigned
// integer components, byteStride honoured, no sparse), without shellik's
// importer code, so that the tests compare against the file itself.
class GlbFile {
 public:
  explicit GlbFile(const fs::path& path) {
    const std::vector<unsigned char> bytes = read_bytes(path);
    std::uint32_t json_length = 0;
    std::memcpy(&json_length, bytes.data() + 12, 4);
    doc_ = json::parse(bytes.begin() + 20, bytes.begin() + 20 + json_length);
    const std::size_t bin_at = 20 + json_length;
    std::uint32_t bin_length = 0;
    std::memcpy(&bin_length, bytes.data() + bin_at, 4);
    bin_.assign(bytes.begin() + static_cast<std::ptrdiff_t>(bin_at + 8),
                bytes.begin() + static_cast<std::ptrdiff_t>(bin_at + 8 + bin_length));
  }
  const json& doc() const { return doc_; }

  // accessor values, components per element in *width.
  std::vector<double> accessor(int index, int* width = nullptr) const {
    const json& a = doc_["accessors"][static_cast<std::size_t>(index)];
    const std::map<std::string, int> widths = {
        {"SCALAR", 1}, {"VEC2", 2}, {"VEC3", 3}, {"VEC4", 4}, {"MAT4", 16}};
    const int w = widths.at(a["type"].get<std::string>());
    if (width != nullptr) *width = w;
    const int ctype = a["componentType"].get<int>();
    const std::size_t csize = ctype == 5126 || ctype == 5125 ? 4 : ctype == 5123 ? 2 : 1;
    const json& view = doc_["bufferViews"][a["bufferView"].get<std::size_t>()];
    const std::size_t stride = view.value("byteStride", static_cast<std::size_t>(w) * csize);
    const std::size_t base =
        view.value("byteOffset", std::size_t{0}) + a.value("byteOffset", std::size_t{0});
    const std::size_t count = a["count"].get<std::size_t>();
    std::vector<double> out;
    for (std::size_t i = 0; i < count; ++i) {
      for (int c = 0; c < w; ++c) {
        const unsigned char* p =
            bin_.data() + base + i * stride + static_cast<std::size_t>(c) * csize;
        if (ctype == 5126) {
          float f;
          std::memcpy(&f, p, 4);
          out.push_back(f);
        } else if (ctype == 5123) {
          std::uint16_t u;
          std::memcpy(&u, p, 2);
          out.push_back(u);
        } else if (ctype == 5121) {
          out.push_back(*p);
        } else {
          std::uint32_t u;
          std::memcpy(&u, p, 4);
          out.push_back(u);
        }
      }
    }
    return out;
  }

 private:
  json doc_;
  std::vector<unsigned char> bin_;
};

// A scratch directory, removed after each test.
class SkinnedTest : public testing::ScratchDirTest {
 protected:
  SkinnedTest() : ScratchDirTest("shellik_test_skinned_") {}
};

// ------------------------------------------------- SimpleSkin, by hand

// The project's own SimpleSkin (tests/support/simple_skin.h), written once per
// run to a scratch folder that is removed at exit. It imports exactly as the
// tutorial's file does (GeneratedSimpleSkinImportsAsTheTutorialFile, where
// ../shared/data has that file), so the tests below hold for both.
const fs::path& simple_skin() {
  struct File {
    fs::path dir;
    fs::path path;
    File() {
      std::random_device rd;
      dir = fs::temp_directory_path() /
            ("shellik_simple_skin_" + std::to_string(rd()) + "_" + std::to_string(rd()));
      fs::create_directories(dir);
      path = testing::write_simple_skin_gltf(dir / "SimpleSkin.gltf");
    }
    ~File() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  };
  static const File file;
  return file.path;
}

// SimpleSkin (the glTF tutorial's skin): a 1 × 2 strip of 10 vertices at
// x ∈ {0, 1}, y ∈ {0, 0.5, 1, 1.5, 2}; joint 0 = node 1 (translation (0,1,0)),
// joint 1 = node 2 (its child, animated rotation about z); both inverse bind
// matrices translate by (-0.5, -1, 0); a row at height y has weights
// (1 − y/2, y/2). The mesh node 0 is the root with no transform.
const double kSimpleY[10] = {0, 0, 0.5, 0.5, 1, 1, 1.5, 1.5, 2, 2};
const double kSimpleX[10] = {0, 1, 0, 1, 0, 1, 0, 1, 0, 1};

// The spec's formula for SimpleSkin with joint 1 rotated by `q`.
Vec3 simple_skin_by_hand(int v, const Eigen::Quaterniond& q) {
  const Vec3 p(kSimpleX[v], kSimpleY[v], 0.0);
  const double w1 = kSimpleY[v] / 2.0;
  const Vec3 ibm = p + Vec3(-0.5, -1.0, 0.0);
  const Vec3 j0 = Vec3(0, 1, 0) + ibm;                                      // T(0,1,0) · IBM · p
  const Vec3 j1 = Vec3(0, 1, 0) + q.normalized().toRotationMatrix() * ibm;  // T · R · IBM · p
  return (1.0 - w1) * j0 + w1 * j1;
}

Eigen::Quaterniond about_z(double angle) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, Vec3::UnitZ()));
}

// The file's own keys (float, not quite unit): z components at t = 0, 0.5, 1.
const Eigen::Quaterniond kKey0(1.0, 0.0, 0.0, 0.0);
const Eigen::Quaterniond kKey1(0.924f, 0.0, 0.0, 0.383f);
const Eigen::Quaterniond kKey2(0.707f, 0.0, 0.0, 0.707f);

TEST(ImportSkinned, SimpleSkinMatchesTheSpecFormulaByHand) {
  SkinnedGltf gltf;
  const Status s = SkinnedGltf::load(simple_skin().string(), -1, &gltf);
  ASSERT_TRUE(s.ok()) << describe(s);
  EXPECT_EQ(gltf.mesh_node(), 0);
  ASSERT_EQ(gltf.bind_positions().size(), 10u);
  EXPECT_EQ(gltf.triangles().size(), 8u);
  ASSERT_EQ(gltf.clips().size(), 1u);
  EXPECT_EQ(gltf.clips()[0].name, "animation_0");
  EXPECT_DOUBLE_EQ(gltf.clips()[0].start, 0.0);
  EXPECT_DOUBLE_EQ(gltf.clips()[0].end, 5.5);

  // Key angles: slerp moves at constant angular speed between keys.
  const double a1 = 2.0 * std::atan2(double{0.383f}, double{0.924f});
  struct Case {
    double time;
    Eigen::Quaterniond expected;
  };
  const std::vector<Case> cases = {
      {0.0, kKey0},
      {0.5, kKey1},
      {1.0, kKey2},
      {1.25, kKey2},                // keys 2 and 3 are equal
      {0.125, about_z(0.25 * a1)},  // a quarter of the way: slerp, not nlerp
      {0.25, about_z(0.5 * a1)},
      {0.375, about_z(0.75 * a1)},
      {-1.0, kKey0},               // held before the first key
      {9.0, kKey0},                // and after the last (key 11 is identity)
      {3.25, about_z(-0.5 * a1)},  // halfway from key 6 (0°) to key 7 (−45°)
  };
  for (const Case& c : cases) {
    NodeTrs trs;
    Status st = gltf.node_trs(0, c.time, 2, &trs);
    ASSERT_TRUE(st.ok()) << describe(st);
    EXPECT_NEAR(std::abs(trs.rotation.dot(c.expected.normalized())), 1.0, 1e-12) << "t=" << c.time;
    std::vector<Vec3> pose;
    st = gltf.skin(0, c.time, &pose);
    ASSERT_TRUE(st.ok()) << describe(st);
    for (int v = 0; v < 10; ++v) {
      const Vec3 expected = simple_skin_by_hand(v, c.expected);
      EXPECT_LT((pose[static_cast<std::size_t>(v)] - expected).norm(), 1e-9)
          << "t=" << c.time << " vertex " << v << ": "
          << pose[static_cast<std::size_t>(v)].transpose() << " expected " << expected.transpose();
    }
  }
  // A vertex fully on joint 1 at 90°, by hand: (1,2) → (0.5,1) → (−1,0.5) → (−1,1.5).
  std::vector<Vec3> pose;
  ASSERT_TRUE(gltf.skin(0, 1.0, &pose).ok());
  EXPECT_LT((pose[9] - Vec3(-1.0, 1.5, 0.0)).norm(), 1e-6);
  EXPECT_LT((pose[4] - Vec3(-0.25, 0.75, 0.0)).norm(), 1e-6);
}

TEST(ImportSkinned, SimpleSkinPoseSetRestAndNames) {
  SkinnedImportOptions options;
  options.samples = {{"animation_0", {0.0, 0.5, 1.0}, 0, 30.0}, {"#0", {}, 2, 4.0}};
  PoseSet set;
  const Status s = import_pose_set_skinned(simple_skin().string(), options, &set);
  ASSERT_TRUE(s.ok()) << describe(s);
  // Every 2 frames at 4 fps over [0, 5.5]: 0, 0.5, ..., 5.5.
  ASSERT_EQ(set.examples.size(), 3u + 12u);
  ASSERT_EQ(set.names.size(), set.examples.size());
  EXPECT_EQ(set.names[0], "animation_0@0.000");
  EXPECT_EQ(set.names[1], "animation_0@0.500");
  EXPECT_EQ(set.names[3], "animation_0@0.000");
  EXPECT_EQ(set.names[14], "animation_0@5.500");
  EXPECT_EQ(set.triangles.size(), 8u);
  // The scene pose: the inverse bind matrices put the strip 0.5 left of its
  // POSITION (joint matrices T(0,1,0) · T(−0.5,−1,0)).
  for (int v = 0; v < 10; ++v) {
    EXPECT_LT(
        (set.rest[static_cast<std::size_t>(v)] - Vec3(kSimpleX[v] - 0.5, kSimpleY[v], 0)).norm(),
        1e-12);
    EXPECT_LT((set.examples[2][static_cast<std::size_t>(v)] - simple_skin_by_hand(v, kKey2)).norm(),
              1e-9);
  }
  options.rest = SkinnedRest::kBindPose;
  ASSERT_TRUE(import_pose_set_skinned(simple_skin().string(), options, &set).ok());
  for (int v = 0; v < 10; ++v) {
    EXPECT_EQ(set.rest[static_cast<std::size_t>(v)], Vec3(kSimpleX[v], kSimpleY[v], 0));
  }
}

// The generated SimpleSkin against the tutorial's file (real data): the same
// document structure at the indices the variants below edit, and the same
// import, bit for bit, at every evaluator.
TEST(ImportSkinned, GeneratedSimpleSkinImportsAsTheTutorialFile) {
  SHELLIK_SKIP_WITHOUT(kSimpleSkin);
  std::ifstream in(kSimpleSkin);
  const json tutorial = json::parse(in);
  const json generated = json::parse(testing::simple_skin_gltf());
  for (const char* key : {"scenes", "nodes", "meshes", "skins", "animations"}) {
    EXPECT_EQ(generated[key], tutorial[key]) << key;
  }
  ASSERT_EQ(generated["accessors"].size(), tutorial["accessors"].size());
  for (std::size_t i = 0; i < tutorial["accessors"].size(); ++i) {
    const json& a = generated["accessors"][i];
    const json& b = tutorial["accessors"][i];
    for (const char* key : {"bufferView", "componentType", "count", "type"}) {
      EXPECT_EQ(a[key], b[key]) << "accessor " << i << " " << key;
    }
    EXPECT_EQ(a.value("byteOffset", 0), b.value("byteOffset", 0)) << "accessor " << i;
    const json& va = generated["bufferViews"][a["bufferView"].get<std::size_t>()];
    const json& vb = tutorial["bufferViews"][b["bufferView"].get<std::size_t>()];
    EXPECT_EQ(va["byteLength"], vb["byteLength"]) << "accessor " << i;
    EXPECT_EQ(va.value("byteStride", 0), vb.value("byteStride", 0)) << "accessor " << i;
  }

  SkinnedGltf ours;
  SkinnedGltf theirs;
  Status s = SkinnedGltf::load(simple_skin().string(), -1, &ours);
  ASSERT_TRUE(s.ok()) << describe(s);
  s = SkinnedGltf::load(kSimpleSkin.string(), -1, &theirs);
  ASSERT_TRUE(s.ok()) << describe(s);
  EXPECT_EQ(ours.mesh_node(), theirs.mesh_node());
  EXPECT_EQ(ours.joints(), theirs.joints());
  EXPECT_EQ(ours.bind_positions(), theirs.bind_positions());
  EXPECT_EQ(ours.triangles(), theirs.triangles());
  for (std::size_t v = 0; v < theirs.bind_positions().size(); ++v) {
    const auto a = ours.influences(v);
    const auto b = theirs.influences(v);
    ASSERT_EQ(a.size(), b.size()) << "vertex " << v;
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].joint, b[i].joint) << "vertex " << v;
      EXPECT_EQ(a[i].weight, b[i].weight) << "vertex " << v;
    }
  }
  ASSERT_EQ(ours.clips().size(), theirs.clips().size());
  EXPECT_EQ(ours.clips()[0].name, theirs.clips()[0].name);
  EXPECT_EQ(ours.clips()[0].start, theirs.clips()[0].start);
  EXPECT_EQ(ours.clips()[0].end, theirs.clips()[0].end);
  for (int k = -4; k <= 48; ++k) {
    const double t = 0.125 * k;
    std::vector<Mat4> a;
    std::vector<Mat4> b;
    ASSERT_TRUE(ours.joint_matrices(0, t, &a).ok());
    ASSERT_TRUE(theirs.joint_matrices(0, t, &b).ok());
    EXPECT_EQ(a, b) << "t=" << t;
    std::vector<Vec3> pa;
    std::vector<Vec3> pb;
    ASSERT_TRUE(ours.skin(0, t, &pa).ok());
    ASSERT_TRUE(theirs.skin(0, t, &pb).ok());
    EXPECT_EQ(pa, pb) << "t=" << t;
  }
}

// ------------------------------------------------- SimpleSkin variants

std::string base64(const std::vector<unsigned char>& bytes) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t n = (std::uint32_t{bytes[i]} << 16) |
                            (i + 1 < bytes.size() ? std::uint32_t{bytes[i + 1]} << 8 : 0u) |
                            (i + 2 < bytes.size() ? std::uint32_t{bytes[i + 2]} : 0u);
    out.push_back(kAlphabet[(n >> 18) & 63]);
    out.push_back(kAlphabet[(n >> 12) & 63]);
    out.push_back(i + 1 < bytes.size() ? kAlphabet[(n >> 6) & 63] : '=');
    out.push_back(i + 2 < bytes.size() ? kAlphabet[n & 63] : '=');
  }
  return out;
}

// Appends float data as a new buffer + view + accessor; returns the accessor.
int add_floats(json& doc, const std::vector<float>& values, const char* type, std::size_t count) {
  std::vector<unsigned char> bytes(values.size() * 4);
  std::memcpy(bytes.data(), values.data(), bytes.size());
  doc["buffers"].push_back({{"byteLength", bytes.size()},
                            {"uri", "data:application/octet-stream;base64," + base64(bytes)}});
  doc["bufferViews"].push_back(
      {{"buffer", doc["buffers"].size() - 1}, {"byteOffset", 0}, {"byteLength", bytes.size()}});
  doc["accessors"].push_back({{"bufferView", doc["bufferViews"].size() - 1},
                              {"componentType", 5126},
                              {"count", count},
                              {"type", type}});
  return static_cast<int>(doc["accessors"].size()) - 1;
}

class SimpleSkinVariant : public SkinnedTest {
 protected:
  // The generated SimpleSkin edited by `edit`, written to the scratch directory.
  fs::path variant(const std::string& name, const std::function<void(json&)>& edit) {
    json doc = json::parse(testing::simple_skin_gltf());
    edit(doc);
    const fs::path file = path(name + ".gltf");
    const std::string text = doc.dump();
    write_bytes(file, text.data(), text.size());
    return file;
  }

  void expect_failure(const fs::path& file, ErrorCode code, const char* must_mention,
                      const SkinnedImportOptions& options = {}) {
    PoseSet set;
    const Status s = import_pose_set_skinned(file.string(), options, &set);
    EXPECT_EQ(s.code(), code) << describe(s);
    const std::string message = s.message();
    EXPECT_NE(message.find(file.filename().string()), std::string::npos) << message;
    EXPECT_NE(message.find(must_mention), std::string::npos) << message;
    EXPECT_TRUE(set.rest.empty() && set.examples.empty()) << "output left unchanged on failure";
  }
};

TEST_F(SimpleSkinVariant, StepHoldsTheEarlierKey) {
  const fs::path file =
      variant("step", [](json& d) { d["animations"][0]["samplers"][0]["interpolation"] = "STEP"; });
  SkinnedGltf gltf;
  ASSERT_TRUE(SkinnedGltf::load(file.string(), -1, &gltf).ok());
  for (const auto& [t, q] : std::vector<std::pair<double, Eigen::Quaterniond>>{
           {0.25, kKey0}, {0.4999, kKey0}, {0.5, kKey1}, {0.75, kKey1}, {1.2, kKey2}}) {
    std::vector<Vec3> pose;
    ASSERT_TRUE(gltf.skin(0, t, &pose).ok());
    EXPECT_LT((pose[9] - simple_skin_by_hand(9, q)).norm(), 1e-9) << "t=" << t;
  }
}

TEST_F(SimpleSkinVariant, CubicSplineIsHermiteWithScaledTangents) {
  // Two keys, 0.5 s apart: identity and 60° about z; tangents (per second)
  // chosen non-zero so that a missing dt factor or swapped tangents show.
  const double s30 = std::sin(std::numbers::pi / 6.0);
  const double c30 = std::cos(std::numbers::pi / 6.0);
  // Per key: in-tangent, value, out-tangent (x, y, z, w).
  // clang-format off
  const std::vector<float> output = {
      0, 0, 0, 0,       0, 0, 0, 1,                                                 0, 0, 0.8f, 0,
      0, 0, 0.4f, -0.2f, 0, 0, static_cast<float>(s30), static_cast<float>(c30), 0, 0, 0, 0};
  // clang-format on
  const fs::path file = variant("cubic", [&](json& d) {
    const int input = add_floats(d, {1.0f, 1.5f}, "SCALAR", 2);
    const int out = add_floats(d, output, "VEC4", 6);
    d["animations"][0]["samplers"][0] = {
        {"input", input}, {"output", out}, {"interpolation", "CUBICSPLINE"}};
  });
  SkinnedGltf gltf;
  const Status s = SkinnedGltf::load(file.string(), -1, &gltf);
  ASSERT_TRUE(s.ok()) << describe(s);
  EXPECT_DOUBLE_EQ(gltf.clips()[0].start, 1.0);
  EXPECT_DOUBLE_EQ(gltf.clips()[0].end, 1.5);
  const auto v = [&](int key) {
    return Eigen::Vector4d(output[static_cast<std::size_t>(12 * key + 4)],
                           output[static_cast<std::size_t>(12 * key + 5)],
                           output[static_cast<std::size_t>(12 * key + 6)],
                           output[static_cast<std::size_t>(12 * key + 7)]);
  };
  const auto tangent = [&](int key, int part) {  // part 0 in, 2 out
    const std::size_t at = static_cast<std::size_t>(12 * key + 4 * part);
    return Eigen::Vector4d(output[at], output[at + 1], output[at + 2], output[at + 3]);
  };
  for (const double u : {0.0, 0.3, 0.5, 0.9, 1.0}) {
    const double dt = 0.5;
    const Eigen::Vector4d p =
        (2 * u * u * u - 3 * u * u + 1) * v(0) + (u * u * u - 2 * u * u + u) * dt * tangent(0, 2) +
        (-2 * u * u * u + 3 * u * u) * v(1) + (u * u * u - u * u) * dt * tangent(1, 0);
    const Eigen::Quaterniond expected(p[3], p[0], p[1], p[2]);
    NodeTrs trs;
    ASSERT_TRUE(gltf.node_trs(0, 1.0 + u * dt, 2, &trs).ok());
    EXPECT_NEAR(std::abs(trs.rotation.dot(expected.normalized())), 1.0, 1e-12) << "u=" << u;
    EXPECT_NEAR(trs.rotation.norm(), 1.0, 1e-12);
    std::vector<Vec3> pose;
    ASSERT_TRUE(gltf.skin(0, 1.0 + u * dt, &pose).ok());
    EXPECT_LT((pose[9] - simple_skin_by_hand(9, expected)).norm(), 1e-9) << "u=" << u;
  }
}

TEST_F(SimpleSkinVariant, BindPoseSceneReproducesPosition) {
  // Inverse bind matrices that invert the joints' scene globals (T(0,1,0)):
  // the scene pose is then the bind pose, and the rest must be POSITION.
  const fs::path file = variant("bound", [](json& d) {
    const std::vector<float> ibm = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -1, 0, 1};
    std::vector<float> two = ibm;
    two.insert(two.end(), ibm.begin(), ibm.end());
    d["skins"][0]["inverseBindMatrices"] = add_floats(d, two, "MAT4", 2);
  });
  SkinnedGltf gltf;
  ASSERT_TRUE(SkinnedGltf::load(file.string(), -1, &gltf).ok());
  std::vector<Mat4> joints;
  ASSERT_TRUE(gltf.joint_matrices(-1, 0.0, &joints).ok());
  for (const Mat4& m : joints) EXPECT_LT((m - Mat4::Identity()).norm(), 1e-12);
  PoseSet set;
  ASSERT_TRUE(import_pose_set_skinned(file.string(), {}, &set).ok());
  for (int v = 0; v < 10; ++v) {
    EXPECT_LT((set.rest[static_cast<std::size_t>(v)] - Vec3(kSimpleX[v], kSimpleY[v], 0)).norm(),
              1e-12);
  }
  EXPECT_EQ(set.examples.size(), static_cast<std::size_t>(kDefaultSamplesPerClip));
}

TEST_F(SimpleSkinVariant, MeshNodeTransformIsTakenOut) {
  // Moving and turning the mesh node (the joints' parent) moves the joints in
  // the world, but the skinned mesh ignores its node's transform: in the mesh
  // node's frame nothing changes.
  const fs::path file = variant("moved", [](json& d) {
    d["nodes"][0]["translation"] = {3.0, -2.0, 1.0};
    d["nodes"][0]["rotation"] = {0.0, 0.6, 0.0, 0.8};
    d["nodes"][0]["scale"] = {2.0, 2.0, 2.0};
  });
  SkinnedGltf moved;
  SkinnedGltf plain;
  ASSERT_TRUE(SkinnedGltf::load(file.string(), -1, &moved).ok());
  ASSERT_TRUE(SkinnedGltf::load(simple_skin().string(), -1, &plain).ok());
  for (const double t : {0.0, 0.3, 1.0, 4.1}) {
    std::vector<Vec3> a;
    std::vector<Vec3> b;
    ASSERT_TRUE(moved.skin(0, t, &a).ok());
    ASSERT_TRUE(plain.skin(0, t, &b).ok());
    EXPECT_LT(max_distance(a, b), 1e-12) << "t=" << t;
  }
}

TEST_F(SimpleSkinVariant, NoSkin) {
  expect_failure(variant("no_skin", [](json& d) { d["nodes"][0].erase("skin"); }),
                 ErrorCode::kInvalidArgument, "no skin");
}

TEST_F(SimpleSkinVariant, JointIndexOutOfRange) {
  // One joint left: the weights on joint 1 name a joint that does not exist.
  expect_failure(variant("one_joint", [](json& d) { d["skins"][0]["joints"] = {1}; }),
                 ErrorCode::kIndexOutOfRange, "JOINTS_0 accessor 2");
}

TEST_F(SimpleSkinVariant, SkinJointNodeDoesNotExist) {
  expect_failure(variant("joint_node",
                         [](json& d) {
                           d["skins"][0]["joints"] = {1, 7};
                         }),
                 ErrorCode::kIndexOutOfRange, "skin 0: joint 1 is node 7");
}

TEST_F(SimpleSkinVariant, NonFiniteInverseBindMatrix) {
  expect_failure(variant("nan_ibm",
                         [](json& d) {
                           std::vector<float> m(32, 0.0f);
                           m[0] = m[5] = m[10] = m[15] = 1.0f;
                           m[16 + 12] = std::nanf("");
                           d["skins"][0]["inverseBindMatrices"] = add_floats(d, m, "MAT4", 2);
                         }),
                 ErrorCode::kNonFiniteInput, "inverseBindMatrices");
}

TEST_F(SimpleSkinVariant, NonFiniteKeyframe) {
  expect_failure(variant("nan_key",
                         [](json& d) {
                           std::vector<float> q(48, 0.0f);
                           for (int k = 0; k < 12; ++k) q[static_cast<std::size_t>(4 * k + 3)] = 1;
                           q[21] = std::numeric_limits<float>::infinity();
                           d["animations"][0]["samplers"][0]["output"] =
                               add_floats(d, q, "VEC4", 12);
                         }),
                 ErrorCode::kNonFiniteInput, "output accessor");
}

TEST_F(SimpleSkinVariant, KeyframeCountMismatch) {
  expect_failure(variant("short_output",
                         [](json& d) {
                           std::vector<float> q(44, 0.0f);
                           d["animations"][0]["samplers"][0]["output"] =
                               add_floats(d, q, "VEC4", 11);
                         }),
                 ErrorCode::kInvalidArgument, "11 elements");
}

TEST_F(SimpleSkinVariant, KeyframeTimesMustIncrease) {
  expect_failure(
      variant("times",
              [](json& d) {
                std::vector<float> t = {0, 0.5f, 1, 1, 2, 2.5f, 3, 3.5f, 4, 4.5f, 5, 5.5f};
                d["animations"][0]["samplers"][0]["input"] = add_floats(d, t, "SCALAR", 12);
              }),
      ErrorCode::kInvalidArgument, "keyframe time 3");
}

TEST_F(SimpleSkinVariant, WeightsAccessorOverrunsItsView) {
  expect_failure(variant("overrun", [](json& d) { d["accessors"][3]["count"] = 100; }),
                 ErrorCode::kInvalidArgument, "WEIGHTS_0 accessor 3");
}

TEST_F(SimpleSkinVariant, WrongWeightType) {
  expect_failure(variant("weights_vec3", [](json& d) { d["accessors"][3]["type"] = "VEC3"; }),
                 ErrorCode::kInvalidArgument, "WEIGHTS_0 accessor 3");
}

TEST_F(SimpleSkinVariant, NodeHierarchyCycle) {
  expect_failure(variant("cycle", [](json& d) { d["nodes"][2]["children"] = {1}; }),
                 ErrorCode::kInvalidArgument, "forest");
}

TEST_F(SimpleSkinVariant, ChannelOnAMatrixNode) {
  expect_failure(variant("matrix",
                         [](json& d) {
                           d["nodes"][2].erase("rotation");
                           d["nodes"][2]["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0,
                                                      0, 0, 1, 0, 0, 0, 0, 1};
                         }),
                 ErrorCode::kInvalidArgument, "matrix");
}

TEST_F(SimpleSkinVariant, WeightsRenormalised) {
  // Every weight doubled: renormalised, the poses are unchanged.
  const fs::path file = variant("heavy", [](json& d) {
    std::vector<float> w;
    for (int v = 0; v < 10; ++v) {
      const auto y = static_cast<float>(kSimpleY[v]);
      w.insert(w.end(), {2.0f * (1 - y / 2), 2.0f * (y / 2), 0.0f, 0.0f});
    }
    d["meshes"][0]["primitives"][0]["attributes"]["WEIGHTS_0"] = add_floats(d, w, "VEC4", 10);
  });
  SkinnedGltf heavy;
  SkinnedGltf plain;
  ASSERT_TRUE(SkinnedGltf::load(file.string(), -1, &heavy).ok());
  ASSERT_TRUE(SkinnedGltf::load(simple_skin().string(), -1, &plain).ok());
  std::vector<Vec3> a;
  std::vector<Vec3> b;
  ASSERT_TRUE(heavy.skin(0, 0.8, &a).ok());
  ASSERT_TRUE(plain.skin(0, 0.8, &b).ok());
  EXPECT_LT(max_distance(a, b), 1e-12);
  double sum = 0.0;
  for (const JointInfluence& i : heavy.influences(4)) sum += i.weight;
  EXPECT_NEAR(sum, 1.0, 1e-15);
}

TEST_F(SimpleSkinVariant, NormalisedByteWeights) {
  // WEIGHTS_0 as normalised UNSIGNED_BYTE: 255 · (1 − y/2, y/2), rounded.
  const fs::path file = variant("byte_weights", [](json& d) {
    std::vector<unsigned char> w;
    for (int v = 0; v < 10; ++v) {
      const double y = kSimpleY[v];
      w.insert(w.end(), {static_cast<unsigned char>(std::lround(255 * (1 - y / 2))),
                         static_cast<unsigned char>(std::lround(255 * (y / 2))), 0, 0});
    }
    d["buffers"].push_back(
        {{"byteLength", w.size()}, {"uri", "data:application/octet-stream;base64," + base64(w)}});
    d["bufferViews"].push_back(
        {{"buffer", d["buffers"].size() - 1}, {"byteOffset", 0}, {"byteLength", w.size()}});
    d["accessors"].push_back({{"bufferView", d["bufferViews"].size() - 1},
                              {"componentType", 5121},
                              {"normalized", true},
                              {"count", 10},
                              {"type", "VEC4"}});
    d["meshes"][0]["primitives"][0]["attributes"]["WEIGHTS_0"] = d["accessors"].size() - 1;
  });
  SkinnedGltf gltf;
  const Status s = SkinnedGltf::load(file.string(), -1, &gltf);
  ASSERT_TRUE(s.ok()) << describe(s);
  const auto influences = gltf.influences(2);  // y = 0.5: 191/255 and 64/255
  ASSERT_EQ(influences.size(), 2u);
  EXPECT_NEAR(influences[0].weight, 191.0 / 255.0, 1e-12);
  EXPECT_NEAR(influences[1].weight, 64.0 / 255.0, 1e-12);
  std::vector<Vec3> pose;
  ASSERT_TRUE(gltf.skin(0, 1.0, &pose).ok());
  for (int v = 0; v < 10; ++v) {
    EXPECT_LT((pose[static_cast<std::size_t>(v)] - simple_skin_by_hand(v, kKey2)).norm(), 5e-3);
  }
}

TEST_F(SimpleSkinVariant, FramesAreCountedFromTheClipsFirstKey) {
  // Every key 0.25 s later: the clip runs from 0.25 to 5.75, frames are
  // counted from its start (not from t = 0), the last one at or before its end.
  const fs::path file = variant("late", [](json& d) {
    std::vector<float> t;
    for (int k = 0; k < 12; ++k) t.push_back(0.25f + 0.5f * static_cast<float>(k));
    d["animations"][0]["samplers"][0]["input"] = add_floats(d, t, "SCALAR", 12);
  });
  SkinnedImportOptions options;
  options.samples = {{"animation_0", {}, 3, 4.0}};  // every 0.75 s from 0.25
  PoseSet set;
  const Status s = import_pose_set_skinned(file.string(), options, &set);
  ASSERT_TRUE(s.ok()) << describe(s);
  ASSERT_EQ(set.examples.size(), 8u);  // 0.25, 1.0, ..., 5.5
  EXPECT_EQ(set.names[0], "animation_0@0.250");
  EXPECT_EQ(set.names[1], "animation_0@1.000");
  EXPECT_EQ(set.names[7], "animation_0@5.500");
  // At 1.25 s (key 2, 90°): the pose of the file's own key 2.
  SkinnedGltf gltf;
  ASSERT_TRUE(SkinnedGltf::load(file.string(), -1, &gltf).ok());
  EXPECT_DOUBLE_EQ(gltf.clips()[0].start, 0.25);
  EXPECT_DOUBLE_EQ(gltf.clips()[0].end, 5.75);
  std::vector<Vec3> pose;
  ASSERT_TRUE(gltf.skin(0, 1.25, &pose).ok());
  EXPECT_LT((pose[9] - simple_skin_by_hand(9, kKey2)).norm(), 1e-9);
  // Times in [0, start) hold the first key (glTF); beyond the end is refused.
  options.samples = {{"animation_0", {0.1}, 0, 30.0}};
  ASSERT_TRUE(import_pose_set_skinned(file.string(), options, &set).ok());
  EXPECT_LT((set.examples[0][9] - set.examples[0][8] - Vec3(1, 0, 0)).norm(), 1e-12) << "key 0: joint 1 unturned";
  options.samples = {{"animation_0", {5.9}, 0, 30.0}};
  EXPECT_EQ(import_pose_set_skinned(file.string(), options, &set).code(), ErrorCode::kInvalidArgument);
}

TEST_F(SimpleSkinVariant, BadSampleRequests) {
  const fs::path file = variant("copy", [](json&) {});
  SkinnedImportOptions options;
  options.samples = {{"animation_0", {6.0}, 0, 30.0}};
  expect_failure(file, ErrorCode::kInvalidArgument, "outside the clip's range", options);
  options.samples = {{"animation_0", {-0.5}, 0, 30.0}};
  expect_failure(file, ErrorCode::kInvalidArgument, "outside the clip's range", options);
  options.samples = {{"animation_0", {std::nan("")}, 0, 30.0}};
  expect_failure(file, ErrorCode::kInvalidArgument, "outside the clip's range", options);
  options.samples = {{"animation_0", {}, 2, 0.0}};
  expect_failure(file, ErrorCode::kInvalidArgument, "fps", options);
  options.samples = {{"animation_0", {}, -1, 30.0}};
  expect_failure(file, ErrorCode::kInvalidArgument, "every_n_frames", options);
  options.samples = {{"#1", {}, 0, 30.0}};
  expect_failure(file, ErrorCode::kInvalidArgument, "\"animation_0\"", options);
  options = {};
  options.mesh_node = 1;
  expect_failure(file, ErrorCode::kInvalidArgument, "node 1: has no mesh", options);
  options.mesh_node = 9;
  expect_failure(file, ErrorCode::kInvalidArgument, "node 9 does not exist", options);
}

// ------------------------------------------------- Fox and CesiumMan

struct Loaded {
  SkinnedGltf gltf;
  double seconds = 0;
};

Loaded load_timed(const fs::path& file) {
  Loaded out;
  const auto start = std::chrono::steady_clock::now();
  const Status s = SkinnedGltf::load(file.string(), -1, &out.gltf);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_TRUE(s.ok()) << describe(s);
  return out;
}

TEST(ImportSkinnedFox, ClipsCountsAndDefaultSampling) {
  SHELLIK_SKIP_WITHOUT(kFox);
  SkinnedGltf gltf;
  Status s = SkinnedGltf::load(kFox.string(), -1, &gltf);
  ASSERT_TRUE(s.ok()) << describe(s);
  EXPECT_EQ(gltf.bind_positions().size(), 1728u);
  EXPECT_EQ(gltf.triangles().size(), 576u);
  EXPECT_EQ(gltf.joints().size(), 24u);
  ASSERT_EQ(gltf.clips().size(), 3u);
  EXPECT_EQ(gltf.find_clip("Survey"), 0);
  EXPECT_EQ(gltf.find_clip("Walk"), 1);
  EXPECT_EQ(gltf.find_clip("Run"), 2);
  EXPECT_EQ(gltf.find_clip("Jump"), -1);
  EXPECT_NEAR(gltf.clips()[1].end, 0.7083333, 1e-6);

  const auto start = std::chrono::steady_clock::now();
  PoseSet set;
  s = import_pose_set_skinned(kFox.string(), {}, &set);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(s.ok()) << describe(s);
  std::printf("[ timing ] Fox.glb: import_pose_set_skinned, 3 clips x %d poses, in %.1f ms\n",
              kDefaultSamplesPerClip, 1e3 * seconds);
  ASSERT_EQ(set.examples.size(), 3u * kDefaultSamplesPerClip);
  EXPECT_EQ(set.names[0], "Survey@0.000");
  EXPECT_EQ(set.names[kDefaultSamplesPerClip], "Walk@0.000");
  EXPECT_EQ(set.names[2 * kDefaultSamplesPerClip + 4], "Run@0.579");
  for (const auto& pose : set.examples) EXPECT_EQ(pose.size(), set.rest.size());
  // The examples differ from the rest and from each other.
  EXPECT_GT(max_distance(set.examples[kDefaultSamplesPerClip + 2], set.rest), 1.0);

  // The importer's triangles index the rest in range (connectivity is shared
  // by construction); the glTF splits vertices at seams, so the shell
  // topology itself is the welder's business, not checked here.
  for (const Triangle& t : set.triangles) {
    for (const int v : t) EXPECT_LT(static_cast<std::size_t>(v), set.rest.size());
  }

  SkinnedImportOptions options;
  options.samples = {{"Walk", {0.5}, 0, 30.0}, {"Run", {}, 5, 24.0}};
  s = import_pose_set_skinned(kFox.string(), options, &set);
  ASSERT_TRUE(s.ok()) << describe(s);
  EXPECT_EQ(set.names.front(), "Walk@0.500");
  // Run ends at 1.1583 s: frames 0, 5, ..., 25 at 24 fps.
  EXPECT_EQ(set.examples.size(), 1u + 6u);
  EXPECT_EQ(set.names.back(), "Run@1.042");
}

// An unknown clip's error lists the clips there are: SkinnedBar.ClipsCountsAndSampling.

// At each keyframe time of a clip, every animated node's TRS equals the key
// values read straight from the file.
void expect_keyframes_reproduced(const fs::path& file, const SkinnedGltf& gltf, int clip) {
  const GlbFile glb(file);
  const json& animation = glb.doc()["animations"][static_cast<std::size_t>(clip)];
  int checked = 0;
  for (const json& channel : animation["channels"]) {
    const std::string path = channel["target"]["path"];
    const int node = channel["target"]["node"];
    const json& sampler = animation["samplers"][channel["sampler"].get<std::size_t>()];
    ASSERT_EQ(sampler.value("interpolation", std::string("LINEAR")), "LINEAR");
    const std::vector<double> times = glb.accessor(sampler["input"]);
    int width = 0;
    const std::vector<double> values = glb.accessor(sampler["output"], &width);
    for (std::size_t k = 0; k < times.size(); k += 3) {
      NodeTrs trs;
      const Status s = gltf.node_trs(clip, times[k], node, &trs);
      ASSERT_TRUE(s.ok()) << describe(s);
      const double* key = values.data() + k * static_cast<std::size_t>(width);
      if (path == "rotation") {
        const Eigen::Quaterniond q(key[3], key[0], key[1], key[2]);
        EXPECT_NEAR(std::abs(trs.rotation.dot(q.normalized())), 1.0, 1e-12)
            << "node " << node << " key " << k;
      } else {
        const Vec3 expected(key[0], key[1], key[2]);
        const Vec3 got = path == "translation" ? trs.translation : trs.scale;
        EXPECT_LT((got - expected).norm(), 1e-12 * (1.0 + expected.norm()))
            << path << " node " << node << " key " << k;
      }
      ++checked;
    }
  }
  EXPECT_GT(checked, 20);
}

TEST(ImportSkinnedFox, KeyframesReproducedForEveryClip) {
  SHELLIK_SKIP_WITHOUT(kFox);
  SkinnedGltf gltf;
  ASSERT_TRUE(SkinnedGltf::load(kFox.string(), -1, &gltf).ok());
  for (int clip = 0; clip < 3; ++clip) expect_keyframes_reproduced(kFox, gltf, clip);
}

TEST(ImportSkinnedCesiumMan, KeyframesReproduced) {
  SHELLIK_SKIP_WITHOUT(kCesiumMan);
  SkinnedGltf gltf;
  ASSERT_TRUE(SkinnedGltf::load(kCesiumMan.string(), -1, &gltf).ok());
  expect_keyframes_reproduced(kCesiumMan, gltf, 0);
}

// Vertices bound 100% to one joint (read from the file's JOINTS_0/WEIGHTS_0)
// move rigidly: their pairwise distances are those of the bind pose.
void expect_rigid_parts(const fs::path& file, const SkinnedGltf& gltf) {
  const GlbFile glb(file);
  const json& attributes = glb.doc()["meshes"][0]["primitives"][0]["attributes"];
  const std::vector<double> joints = glb.accessor(attributes["JOINTS_0"]);
  const std::vector<double> weights = glb.accessor(attributes["WEIGHTS_0"]);
  std::map<int, std::vector<std::size_t>> parts;
  for (std::size_t v = 0; v < joints.size() / 4; ++v) {
    for (int c = 0; c < 4; ++c) {
      if (weights[4 * v + static_cast<std::size_t>(c)] == 1.0) {
        parts[static_cast<int>(joints[4 * v + static_cast<std::size_t>(c)])].push_back(v);
      }
    }
  }
  const std::vector<Vec3>& bind = gltf.bind_positions();
  const double scale = bbox_diagonal(bind);
  std::size_t pairs = 0;
  for (int clip = 0; clip < static_cast<int>(gltf.clips().size()); ++clip) {
    const ClipInfo& info = gltf.clips()[static_cast<std::size_t>(clip)];
    for (const double u : {0.13, 0.5, 0.77}) {
      std::vector<Vec3> pose;
      ASSERT_TRUE(gltf.skin(clip, info.start + u * (info.end - info.start), &pose).ok());
      for (const auto& [joint, vertices] : parts) {
        for (std::size_t a = 0; a < vertices.size(); a += 7) {
          for (std::size_t b = a + 1; b < vertices.size(); b += 5) {
            const double rest = (bind[vertices[a]] - bind[vertices[b]]).norm();
            const double now = (pose[vertices[a]] - pose[vertices[b]]).norm();
            EXPECT_NEAR(now, rest, 1e-5 * scale) << "joint " << joint << " clip " << info.name;
            ++pairs;
          }
        }
      }
    }
  }
  EXPECT_GT(parts.size(), 2u);
  EXPECT_GT(pairs, 100u);
}

TEST(ImportSkinnedFox, SingleJointVerticesMoveRigidly) {
  SHELLIK_SKIP_WITHOUT(kFox);
  SkinnedGltf gltf;
  ASSERT_TRUE(SkinnedGltf::load(kFox.string(), -1, &gltf).ok());
  expect_rigid_parts(kFox, gltf);
}

TEST(ImportSkinnedCesiumMan, SingleJointVerticesMoveRigidly) {
  SHELLIK_SKIP_WITHOUT(kCesiumMan);
  SkinnedGltf gltf;
  ASSERT_TRUE(SkinnedGltf::load(kCesiumMan.string(), -1, &gltf).ok());
  expect_rigid_parts(kCesiumMan, gltf);
}

// Sampling is continuous in time, across keyframes included.
void expect_continuous(const SkinnedGltf& gltf) {
  const double scale = bbox_diagonal(gltf.bind_positions());
  for (int clip = 0; clip < static_cast<int>(gltf.clips().size()); ++clip) {
    const ClipInfo& info = gltf.clips()[static_cast<std::size_t>(clip)];
    for (int k = 0; k <= 20; ++k) {
      const double t = info.start + (info.end - info.start) * k / 20.0;
      std::vector<Vec3> a;
      std::vector<Vec3> b;
      ASSERT_TRUE(gltf.skin(clip, t, &a).ok());
      ASSERT_TRUE(gltf.skin(clip, t + 1e-7, &b).ok());
      EXPECT_LT(max_distance(a, b), 1e-4 * scale) << info.name << " t=" << t;
    }
  }
}

TEST(ImportSkinnedFox, ContinuousInTime) {
  SHELLIK_SKIP_WITHOUT(kFox);
  SkinnedGltf gltf;
  ASSERT_TRUE(SkinnedGltf::load(kFox.string(), -1, &gltf).ok());
  expect_continuous(gltf);
}

TEST(ImportSkinnedCesiumMan, ContinuousInTime) {
  SHELLIK_SKIP_WITHOUT(kCesiumMan);
  SkinnedGltf gltf;
  ASSERT_TRUE(SkinnedGltf::load(kCesiumMan.string(), -1, &gltf).ok());
  expect_continuous(gltf);
}

// The scene pose of these files is their bind pose: each joint's global
// matrix times its inverse bind matrix is the mesh node's global, so the
// joint matrices are the identity and the default rest is POSITION.
void expect_scene_pose_is_bind_pose(const SkinnedGltf& gltf) {
  std::vector<Mat4> joints;
  ASSERT_TRUE(gltf.joint_matrices(-1, 0.0, &joints).ok());
  for (std::size_t j = 0; j < joints.size(); ++j) {
    EXPECT_LT((joints[j] - Mat4::Identity()).cwiseAbs().maxCoeff(), 1e-4) << "joint " << j;
  }
  std::vector<Vec3> rest;
  ASSERT_TRUE(gltf.skin(-1, 0.0, &rest).ok());
  EXPECT_LT(max_distance(rest, gltf.bind_positions()), 1e-4 * bbox_diagonal(rest));
}

TEST(ImportSkinnedFox, ScenePoseIsBindPose) {
  SHELLIK_SKIP_WITHOUT(kFox);
  SkinnedGltf gltf;
  ASSERT_TRUE(SkinnedGltf::load(kFox.string(), -1, &gltf).ok());
  expect_scene_pose_is_bind_pose(gltf);
}

TEST(ImportSkinnedCesiumMan, ScenePoseIsBindPose) {
  SHELLIK_SKIP_WITHOUT(kCesiumMan);
  SkinnedGltf gltf;
  ASSERT_TRUE(SkinnedGltf::load(kCesiumMan.string(), -1, &gltf).ok());
  expect_scene_pose_is_bind_pose(gltf);
}

// ------------------------------------------------- the project's skinned bar

// The same properties as the Fox's and CesiumMan's on the project's own
// skinned glb (tests/support/skinned_bar.h), which needs no shared data, and
// its chain evaluated by hand.
class SkinnedBar : public SkinnedTest {
 protected:
  void SetUp() override {
    SkinnedTest::SetUp();
    file_ = testing::write_skinned_bar_glb(path("skinned_bar.glb"));
    const Status s = SkinnedGltf::load(file_.string(), -1, &gltf_);
    ASSERT_TRUE(s.ok()) << describe(s);
  }
  fs::path file_;
  SkinnedGltf gltf_;
};

TEST_F(SkinnedBar, ClipsCountsAndSampling) {
  EXPECT_EQ(gltf_.mesh_node(), 0);
  EXPECT_EQ(gltf_.bind_positions().size(), static_cast<std::size_t>(testing::kSkinnedBarVertices));
  EXPECT_EQ(gltf_.joints(), (std::vector<int>{1, 2, 3, 4, 5}));
  EXPECT_EQ(gltf_.node_names()[4], "j3");
  ASSERT_EQ(gltf_.clips().size(), 2u);
  EXPECT_EQ(gltf_.find_clip("Bend"), 0);
  EXPECT_EQ(gltf_.find_clip("Twist"), 1);
  EXPECT_EQ(gltf_.find_clip("#1"), 1);
  EXPECT_EQ(gltf_.find_clip("Walk"), -1);
  EXPECT_DOUBLE_EQ(gltf_.clips()[0].end, 1.0);
  EXPECT_DOUBLE_EQ(gltf_.clips()[1].end, 1.5);
  // Byte joints and float weights: a vertex at z = 0.875 is a quarter on j1.
  const auto influences = gltf_.influences(7 * 12);
  ASSERT_EQ(influences.size(), 2u);
  EXPECT_EQ(influences[0].joint, 0);
  EXPECT_NEAR(influences[0].weight, 0.75, 1e-7);
  EXPECT_EQ(influences[1].joint, 1);
  EXPECT_NEAR(influences[1].weight, 0.25, 1e-7);

  PoseSet set;
  Status s = import_pose_set_skinned(file_.string(), {}, &set);
  ASSERT_TRUE(s.ok()) << describe(s);
  ASSERT_EQ(set.examples.size(), 2u * kDefaultSamplesPerClip);
  EXPECT_EQ(set.names[0], "Bend@0.000");
  EXPECT_EQ(set.names[kDefaultSamplesPerClip], "Twist@0.000");
  EXPECT_EQ(set.triangles, gltf_.triangles());
  EXPECT_GT(max_distance(set.examples[2], set.rest), 0.1);
  SkinnedImportOptions options;
  options.samples = {{"Twist", {0.5}, 0, 30.0}, {"Bend", {}, 6, 24.0}};
  s = import_pose_set_skinned(file_.string(), options, &set);
  ASSERT_TRUE(s.ok()) << describe(s);
  // Bend ends at 1 s: frames 0, 6, ..., 24 at 24 fps.
  EXPECT_EQ(set.examples.size(), 1u + 5u);
  EXPECT_EQ(set.names.front(), "Twist@0.500");
  EXPECT_EQ(set.names.back(), "Bend@1.000");
  options.samples = {{"Walk", {0.1}, 0, 30.0}};
  s = import_pose_set_skinned(file_.string(), options, &set);
  EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument);
  for (const char* clip : {"\"Walk\"", "Bend", "Twist"}) {
    EXPECT_NE(std::string(s.message()).find(clip), std::string::npos) << s.message();
  }
}

// At a key time every node's TRS is its key, so the skin is the chain's
// product by hand: v' = Σ w_j · G_j · IBM_j · v with G_j = G_(j-1) · T_j · R_j
// (j0's translation animated in Bend, its rotation in Twist).
TEST_F(SkinnedBar, MatchesTheChainFormulaByHand) {
  const auto rotation = [](double degrees, const Vec3& axis) {
    return Eigen::Quaterniond(Eigen::AngleAxisd(degrees * std::numbers::pi / 180.0, axis));
  };
  for (const int clip : {0, 1}) {
    const int keys = clip == 0 ? 25 : 37;
    for (const int k : {0, 5, 11, 19, 24}) {
      const double t = k / 24.0;
      const double s = std::sin(2.0 * std::numbers::pi * k / (keys - 1));
      std::vector<Eigen::Affine3d> global(4);
      for (int j = 0; j < 4; ++j) {
        Eigen::Affine3d local = Eigen::Affine3d::Identity();
        if (j == 0) {
          if (clip == 0) local.translate(Vec3(0, 0.2 * s, 0));
          if (clip == 1) local.rotate(rotation(15 * s, Vec3::UnitY()));
        } else {
          local.translate(Vec3(0, 0, 1));
          local.rotate(clip == 0 ? rotation((10 + 10 * j) * s, Vec3::UnitX()) : rotation(45 * s, Vec3::UnitZ()));
        }
        global[static_cast<std::size_t>(j)] = j == 0 ? local : global[static_cast<std::size_t>(j - 1)] * local;
      }
      std::vector<Vec3> pose;
      ASSERT_TRUE(gltf_.skin(clip, t, &pose).ok());
      double worst = 0;
      for (std::size_t v = 0; v < pose.size(); ++v) {
        const Vec3& p = gltf_.bind_positions()[v];
        Vec3 expected = Vec3::Zero();
        for (const JointInfluence& i : gltf_.influences(v)) {
          expected += i.weight * (global[static_cast<std::size_t>(i.joint)] * (p - Vec3(0, 0, i.joint)));
        }
        worst = std::max(worst, (pose[v] - expected).norm());
      }
      EXPECT_LT(worst, 1e-5) << gltf_.clips()[static_cast<std::size_t>(clip)].name << " t=" << t;
    }
  }
}

TEST_F(SkinnedBar, KeyframesReproducedForEveryClip) {
  for (int clip = 0; clip < 2; ++clip) expect_keyframes_reproduced(file_, gltf_, clip);
}

TEST_F(SkinnedBar, SingleJointVerticesMoveRigidly) { expect_rigid_parts(file_, gltf_); }

TEST_F(SkinnedBar, ContinuousInTime) { expect_continuous(gltf_); }

TEST_F(SkinnedBar, ScenePoseIsBindPose) { expect_scene_pose_is_bind_pose(gltf_); }

// Against three.js (tests/fixtures/skinned_reference.h), in the mesh node's
// frame. CesiumMan's mesh node sits under two rotated nodes, so a missing or
// misplaced inverse(global(mesh node)) shows there.
TEST(ImportSkinned, MatchesThreeJsReference) {
  SHELLIK_SKIP_WITHOUT(kFox);
  SHELLIK_SKIP_WITHOUT(kCesiumMan);
  std::map<std::string, Loaded> files;
  for (const char* name : {"Fox.glb", "CesiumMan.glb"})
    files.emplace(name, load_timed(kSkinned / name));
  for (const auto& [name, loaded] : files) {
    std::printf("[ timing ] %s: SkinnedGltf::load in %.1f ms\n", name.c_str(),
                1e3 * loaded.seconds);
  }
  double worst = 0.0;
  for (const test::ReferenceVertex& r : test::kThreeJsReference) {
    const SkinnedGltf& gltf = files.at(r.file).gltf;
    std::vector<Vec3> pose;
    ASSERT_TRUE(gltf.skin(r.clip, r.time, &pose).ok());
    const Vec3& p = pose[static_cast<std::size_t>(r.vertex)];
    const double error = (p - Vec3(r.x, r.y, r.z)).norm() / bbox_diagonal(pose);
    worst = std::max(worst, error);
    EXPECT_LT(error, 1e-6) << r.file << " clip " << r.clip << " t=" << r.time << " vertex "
                           << r.vertex << ": " << p.transpose();
  }
  std::printf("[ result ] worst distance to three.js: %.2g of the bounding-box diagonal\n", worst);
}

TEST(ImportSkinnedCesiumMan, PoseSetTimed) {
  SHELLIK_SKIP_WITHOUT(kCesiumMan);
  const auto start = std::chrono::steady_clock::now();
  PoseSet set;
  SkinnedImportOptions options;
  options.samples = {{"#0", {}, 4, 24.0}};
  const Status s = import_pose_set_skinned(kCesiumMan.string(), options, &set);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(s.ok()) << describe(s);
  std::printf("[ timing ] CesiumMan.glb: import_pose_set_skinned, %zu poses, in %.1f ms\n",
              set.examples.size(), 1e3 * seconds);
  EXPECT_EQ(set.rest.size(), 3273u);
  EXPECT_EQ(set.triangles.size(), 4672u);
  // Keys from 0.0417 to 2 s: frames start + 4k/24 up to 2 s.
  EXPECT_EQ(set.examples.size(), 12u);
  EXPECT_EQ(set.names[0].substr(0, 12), "animation_0@");
}

TEST(ImportSkinned, RiggedSimpleImports) {
  SHELLIK_SKIP_WITHOUT(kRiggedSimple);
  PoseSet set;
  const Status s = import_pose_set_skinned(kRiggedSimple.string(), {}, &set);
  ASSERT_TRUE(s.ok()) << describe(s);
  EXPECT_EQ(set.rest.size(), 160u);
  EXPECT_EQ(set.examples.size(), static_cast<std::size_t>(kDefaultSamplesPerClip));
}

TEST(ImportSkinned, GreenmanByteJointsAndNamedClips) {
  const fs::path file = kSkinned / "greenman.glb";
  SHELLIK_SKIP_WITHOUT(file);
  SkinnedImportOptions options;
  options.samples = {{"1_idle", {0.5, 1.0}, 0, 30.0}, {"3_attack", {}, 0, 30.0}};
  PoseSet set;
  const Status s = import_pose_set_skinned(file.string(), options, &set);
  ASSERT_TRUE(s.ok()) << describe(s);
  EXPECT_EQ(set.examples.size(), 2u + static_cast<std::size_t>(kDefaultSamplesPerClip));
  EXPECT_EQ(set.names[1], "1_idle@1.000");
}

// Every truncation of `bytes` fails with a message naming the file; bit flips
// fail cleanly or import finite poses.
void expect_truncated_and_corrupt_never_crash(const std::vector<unsigned char>& bytes, const fs::path& file,
                                              const char* what) {
  for (std::size_t length = 0; length < bytes.size(); length += bytes.size() / 37 + 1) {
    write_bytes(file, bytes.data(), length);
    PoseSet set;
    const Status s = import_pose_set_skinned(file.string(), {}, &set);
    EXPECT_FALSE(s.ok()) << "truncated to " << length;
    EXPECT_NE(std::string(s.message()).find(file.filename().string()), std::string::npos) << s.message();
  }
  std::mt19937 rng(7);
  int accepted = 0;
  for (int trial = 0; trial < 60; ++trial) {
    std::vector<unsigned char> copy = bytes;
    for (int k = 0; k < 8; ++k) {
      copy[std::uniform_int_distribution<std::size_t>(0, copy.size() - 1)(rng)] ^=
          static_cast<unsigned char>(1u << std::uniform_int_distribution<int>(0, 7)(rng));
    }
    write_bytes(file, copy.data(), copy.size());
    PoseSet set;
    const Status s = import_pose_set_skinned(file.string(), {}, &set);
    if (s.ok()) {
      ++accepted;
      for (const auto& pose : set.examples) {
        for (const Vec3& p : pose) ASSERT_TRUE(p.allFinite());
      }
    } else {
      EXPECT_GT(std::strlen(s.message()), 0u);
    }
  }
  std::printf("[ result ] %d of 60 corrupted %s files still imported\n", accepted, what);
}

// On the project's skinned bar (a .glb with byte joints, two clips and every
// channel path), so that it runs without the shared data.
TEST_F(SkinnedTest, TruncatedAndCorruptSkinnedBarNeverCrashes) {
  expect_truncated_and_corrupt_never_crash(testing::skinned_bar_glb(), path("skinned_bar.glb"), "skinned bar");
}

// A character in two mesh nodes with one skin (issue 16 item 1): both meshes
// are merged into one render mesh, a part each, and move as one, through the
// first node's joint matrices (the second node's own translation is ignored,
// as glTF says for skinned meshes).
TEST_F(SkinnedTest, MeshNodesSharingTheSkinAreMergedAsPartsAndMoveAsOne) {
  const fs::path one = testing::write_skinned_bar_glb(path("one.glb"));
  const fs::path two = testing::write_skinned_bar_glb(path("two.glb"), /*second_mesh_node=*/true);
  SkinnedImportOptions options;
  options.samples = {ClipSample{"Bend", {0.0, 0.3, 0.7}}, ClipSample{"Twist", {0.4}}};
  PoseSet single, merged;
  ASSERT_TRUE(import_pose_set_skinned(one.string(), options, &single).ok());
  const Status s = import_pose_set_skinned(two.string(), options, &merged);
  ASSERT_TRUE(s.ok()) << s.message();
  const std::size_t n = single.rest.size();
  ASSERT_EQ(merged.rest.size(), 2 * n);
  ASSERT_EQ(merged.triangles.size(), 2 * single.triangles.size());
  ASSERT_EQ(merged.parts.size(), 2u);
  EXPECT_EQ(merged.parts[0].name, "bar/primitive 0");
  EXPECT_EQ(merged.parts[1].name, "copy/primitive 0");
  EXPECT_EQ(merged.parts[1].first_vertex, n);
  EXPECT_EQ(merged.parts[1].vertex_count, n);
  EXPECT_EQ(merged.parts[1].first_triangle, single.triangles.size());
  ASSERT_EQ(single.parts.size(), 1u);
  EXPECT_EQ(single.parts[0].name, "primitive 0");
  for (std::size_t t = 0; t < single.triangles.size(); ++t)
    for (int c = 0; c < 3; ++c)
      ASSERT_EQ(merged.triangles[single.triangles.size() + t][static_cast<std::size_t>(c)],
                single.triangles[t][static_cast<std::size_t>(c)] + static_cast<std::int32_t>(n));
  ASSERT_EQ(merged.examples.size(), single.examples.size());
  for (std::size_t i = 0; i <= merged.examples.size(); ++i) {
    const std::vector<Vec3>& a = i == 0 ? single.rest : single.examples[i - 1];
    const std::vector<Vec3>& b = i == 0 ? merged.rest : merged.examples[i - 1];
    for (std::size_t v = 0; v < n; ++v) {
      ASSERT_LT((b[v] - a[v]).norm(), 1e-12) << "pose " << i << " vertex " << v;
      ASSERT_LT((b[n + v] - a[v]).norm(), 1e-12) << "pose " << i << " copy of vertex " << v;
    }
  }
  SkinnedGltf gltf;
  ASSERT_TRUE(SkinnedGltf::load(two.string(), -1, &gltf).ok());
  EXPECT_EQ(gltf.mesh_nodes(), (std::vector<int>{0, 6}));
}

}  // namespace
}  // namespace shellik::baker

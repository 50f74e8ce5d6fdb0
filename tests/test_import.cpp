// Baker importers: glTF (binary and JSON) and OBJ pose sets, on the shared
// lion data, on the build's creature (content/creature.glb) and on small
// files written by the tests themselves, including
// malformed ones that must fail cleanly with the right code and a message
// that names the file.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "shellik/asset.h"
#include "shellik/baker/import.h"
#include "shellik/baker/import_extras.h"
#include "shellik/topology.h"
#include "bar_and_helix.h"
#include "selection_checks.h"
#include "test_files.h"
#include "test_meshes.h"

namespace shellik::baker {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kData = shellik::testing::test_data_dir();
const fs::path kLionGlb = kData / "poses" / "sumner_lion_poses.glb";
const fs::path kCatGlb = kData / "poses" / "sumner_cat_poses.glb";
const fs::path kLionObjDir = kData / "poses" / "lion_obj";

using testing::describe;
using testing::read_bytes;
using testing::write_bytes;

void write_text(const fs::path& path, const std::string& text) {
  write_bytes(path, text.data(), text.size());
}

double max_difference(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double d = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, (a[i] - b[i]).cwiseAbs().maxCoeff());
  return d;
}

// A scratch directory, removed after each test.
class ImportTest : public testing::ScratchDirTest {
 protected:
  ImportTest() : ScratchDirTest("shellik_test_import_") {}
};

// ------------------------------------------------------------ a tiny GLB writer

// Builds a glTF document with one buffer; glb() or gltf_data_uri() serialise it.
class GltfBuilder {
 public:
  GltfBuilder() {
    doc_["asset"] = {{"version", "2.0"}};
    doc_["bufferViews"] = json::array();
    doc_["accessors"] = json::array();
  }

  // Appends raw bytes as a new buffer view (4-byte aligned); returns its index.
  int view(const void* data, std::size_t size, std::size_t stride = 0) {
    while (bin_.size() % 4 != 0) bin_.push_back(0);
    const std::size_t offset = bin_.size();
    const auto* p = static_cast<const unsigned char*>(data);
    bin_.insert(bin_.end(), p, p + size);
    json v = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", size}};
    if (stride != 0) v["byteStride"] = stride;
    doc_["bufferViews"].push_back(v);
    return static_cast<int>(doc_["bufferViews"].size()) - 1;
  }
  template <typename T>
  int view(const std::vector<T>& values, std::size_t stride = 0) {
    return view(values.data(), values.size() * sizeof(T), stride);
  }

  int accessor(int view_index, std::size_t offset, int component_type, std::size_t count,
               const char* type) {
    json a = {{"byteOffset", offset}, {"componentType", component_type}, {"count", count},
              {"type", type}};
    if (view_index >= 0) a["bufferView"] = view_index;
    doc_["accessors"].push_back(a);
    return static_cast<int>(doc_["accessors"].size()) - 1;
  }

  json& doc() { return doc_; }

  // A one-primitive mesh; targets are POSITION accessors (or -1 for none).
  void mesh(int position, int indices, const std::vector<int>& targets,
            const std::vector<std::string>& names = {}, int mode = 4) {
    json prim = {{"attributes", {{"POSITION", position}}}, {"mode", mode}};
    if (indices >= 0) prim["indices"] = indices;
    if (!targets.empty()) {
      prim["targets"] = json::array();
      for (int t : targets) prim["targets"].push_back(t >= 0 ? json{{"POSITION", t}} : json::object());
    }
    json m = {{"primitives", json::array({prim})}};
    if (!names.empty()) m["extras"] = {{"targetNames", names}};
    doc_["meshes"] = json::array({m});
  }

  // Appends a primitive to mesh 0 (after mesh()).
  void add_primitive(int position, int indices, const std::vector<int>& targets) {
    json prim = {{"attributes", {{"POSITION", position}}}, {"mode", 4}, {"indices", indices}};
    prim["targets"] = json::array();
    for (int t : targets) prim["targets"].push_back(json{{"POSITION", t}});
    if (targets.empty()) prim.erase("targets");
    doc_["meshes"][0]["primitives"].push_back(prim);
  }
  // Appends another mesh (which the morph-target importer leaves out).
  void add_mesh(int position, int indices, const std::string& name) {
    doc_["meshes"].push_back({{"name", name},
                              {"primitives", json::array({{{"attributes", {{"POSITION", position}}},
                                                           {"indices", indices}}})}});
  }

  std::vector<unsigned char> glb() {
    std::vector<unsigned char> bin = bin_;
    while (bin.size() % 4 != 0) bin.push_back(0);
    doc_["buffers"] = json::array({{{"byteLength", bin_.size()}}});
    std::string text = doc_.dump();
    while (text.size() % 4 != 0) text.push_back(' ');
    std::vector<unsigned char> out;
    auto u32 = [&out](std::uint32_t v) {
      for (int i = 0; i < 4; ++i) out.push_back(static_cast<unsigned char>(v >> (8 * i)));
    };
    out.insert(out.end(), {'g', 'l', 'T', 'F'});
    u32(2);
    u32(static_cast<std::uint32_t>(12 + 8 + text.size() + 8 + bin.size()));
    u32(static_cast<std::uint32_t>(text.size()));
    u32(0x4E4F534A);
    out.insert(out.end(), text.begin(), text.end());
    u32(static_cast<std::uint32_t>(bin.size()));
    u32(0x004E4942);
    out.insert(out.end(), bin.begin(), bin.end());
    return out;
  }

  std::string gltf_data_uri() {
    static const char* kAlphabet =
        "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string b64;
    for (std::size_t i = 0; i < bin_.size(); i += 3) {
      const std::uint32_t n = (std::uint32_t{bin_[i]} << 16) |
                              (i + 1 < bin_.size() ? std::uint32_t{bin_[i + 1]} << 8 : 0u) |
                              (i + 2 < bin_.size() ? std::uint32_t{bin_[i + 2]} : 0u);
      b64.push_back(kAlphabet[(n >> 18) & 63]);
      b64.push_back(kAlphabet[(n >> 12) & 63]);
      b64.push_back(i + 1 < bin_.size() ? kAlphabet[(n >> 6) & 63] : '=');
      b64.push_back(i + 2 < bin_.size() ? kAlphabet[n & 63] : '=');
    }
    doc_["buffers"] = json::array(
        {{{"byteLength", bin_.size()}, {"uri", "data:application/octet-stream;base64," + b64}}});
    return doc_.dump(2);
  }

 private:
  json doc_;
  std::vector<unsigned char> bin_;
};

constexpr int kU8 = 5121;
constexpr int kU16 = 5123;
constexpr int kU32 = 5125;
constexpr int kF32 = 5126;

// A tetrahedron with outward faces, as float xyz.
const std::vector<float> kTetra = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
const std::vector<std::uint16_t> kTetraFaces = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};

// ------------------------------------------------------------ lion data

TEST(ImportLion, GlbCountsNamesAndTopology) {
  SHELLIK_SKIP_WITHOUT(kLionGlb);
  PoseSet set;
  const Status s = import_pose_set_gltf(kLionGlb.string(), &set);
  ASSERT_TRUE(s.ok()) << describe(s);
  EXPECT_EQ(set.rest.size(), 5000u);
  EXPECT_EQ(set.triangles.size(), 9996u);
  ASSERT_EQ(set.examples.size(), 9u);
  ASSERT_EQ(set.names.size(), 9u);
  for (int i = 0; i < 9; ++i) {
    EXPECT_EQ(set.names[i], "lion-0" + std::to_string(i + 1));
    EXPECT_EQ(set.examples[i].size(), 5000u);
    EXPECT_GT(max_difference(set.examples[i], set.rest), 0.01) << "example " << i << " is a real pose";
  }
  MeshTopology topo;
  const Status t = MeshTopology::build(5000, set.triangles, &topo);
  ASSERT_TRUE(t.ok()) << describe(t);
  EXPECT_EQ(topo.boundary_edge_count(), 0);  // closed (MANIFEST: genus 0)
  // The lion stands on y = 0: y is up (MANIFEST pose conventions).
  double y_min = 1e9;
  for (const Vec3& p : set.rest) y_min = std::min(y_min, p.y());
  EXPECT_NEAR(y_min, 0.0068, 1e-3);
}

TEST(ImportLion, GlbAndObjAgree) {
  SHELLIK_SKIP_WITHOUT(kLionGlb);
  SHELLIK_SKIP_WITHOUT(kLionObjDir / "lion-reference.obj");
  PoseSet glb;
  Status s = import_pose_set_gltf(kLionGlb.string(), &glb);
  ASSERT_TRUE(s.ok()) << describe(s);
  std::vector<std::string> poses;
  for (int i = 1; i <= 9; ++i) poses.push_back((kLionObjDir / ("lion-0" + std::to_string(i) + ".obj")).string());
  PoseSet obj;
  s = import_pose_set_obj((kLionObjDir / "lion-reference.obj").string(), poses, &obj);
  ASSERT_TRUE(s.ok()) << describe(s);

  EXPECT_EQ(obj.rest.size(), 5000u);
  EXPECT_EQ(obj.triangles, glb.triangles);
  EXPECT_EQ(obj.names, glb.names);  // file stems vs targetNames: both "lion-01".."lion-09"
  // The OBJ holds 6 significant digits, the GLB float32 reference + delta.
  EXPECT_LT(max_difference(obj.rest, glb.rest), 1e-5);
  ASSERT_EQ(obj.examples.size(), 9u);
  for (int i = 0; i < 9; ++i) {
    EXPECT_LT(max_difference(obj.examples[i], glb.examples[i]), 1e-5) << obj.names[i];
  }
}

// The reader against damaged files, on the project's creature as the build
// writes it (content/creature.glb: a rest mesh and six morph targets, like the
// Sumner glbs), so that these run without the shared data.
const fs::path kCreatureGlb = testing::pose_set_file(testing::kCreaturePoseSet);

TEST_F(ImportTest, TruncatedCreatureGlbFailsCleanly) {
  const std::vector<unsigned char> bytes = read_bytes(kCreatureGlb);
  ASSERT_GT(bytes.size(), 1000u) << kCreatureGlb;
  // Cut inside the header, inside the JSON, at the BIN chunk header and in the
  // middle of the binary payload.
  std::uint32_t json_length = 0;
  std::memcpy(&json_length, bytes.data() + 12, 4);
  const std::vector<std::size_t> cuts = {0, 3, 10, 19, 21, 20 + json_length / 2, 20 + json_length,
                                         24 + json_length, bytes.size() / 2, bytes.size() - 1};
  for (const std::size_t cut : cuts) {
    const fs::path file = path("truncated_creature_" + std::to_string(cut) + ".glb");
    write_bytes(file, bytes.data(), cut);
    PoseSet set;
    set.names = {"untouched"};
    const Status s = import_pose_set_gltf(file.string(), &set);
    EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument) << "cut at " << cut << ": " << describe(s);
    EXPECT_NE(std::string(s.message()).find(file.filename().string()), std::string::npos)
        << s.message();
    EXPECT_EQ(set.names, std::vector<std::string>{"untouched"}) << "output left unchanged on failure";
  }
}

TEST_F(ImportTest, CorruptCreatureGlbNeverCrashes) {
  std::vector<unsigned char> bytes = read_bytes(kCreatureGlb);
  ASSERT_GT(bytes.size(), 1000u) << kCreatureGlb;
  PoseSet intact;
  ASSERT_TRUE(import_pose_set_gltf(kCreatureGlb.string(), &intact).ok());
  std::uint32_t json_length = 0;
  std::memcpy(&json_length, bytes.data() + 12, 4);
  // Flip bytes in the JSON and in the binary payload; every outcome must be a
  // clean Status (success is possible when a flip lands in a float).
  std::mt19937 rng(1234);
  std::uniform_int_distribution<std::size_t> any_byte(20, bytes.size() - 1);
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<unsigned char> copy = bytes;
    for (int k = 0; k < 4; ++k) copy[any_byte(rng)] ^= static_cast<unsigned char>(1u << (k + trial) % 8);
    const fs::path file = path("corrupt.glb");
    write_bytes(file, copy.data(), copy.size());
    PoseSet set;
    const Status s = import_pose_set_gltf(file.string(), &set);
    if (!s.ok()) {
      EXPECT_NE(std::string(s.message()).find("corrupt.glb"), std::string::npos) << s.message();
    } else {
      EXPECT_EQ(set.rest.size(), intact.rest.size());
    }
  }
}

// The glb and OBJ importers agree on a character-sized mesh: the project's
// creature (content/creature.glb, as the build writes it) written out as OBJ
// files by this test, one per pose, at full precision.
TEST_F(ImportTest, CreatureGlbAndObjAgree) {
  PoseSet glb;
  Status s = import_pose_set_gltf(kCreatureGlb.string(), &glb);
  ASSERT_TRUE(s.ok()) << describe(s);
  ASSERT_GT(glb.examples.size(), 2u);
  const auto write_obj = [&](const std::vector<Vec3>& positions, const std::string& name) {
    std::string text = "# " + name + "\n";
    char line[128];
    for (const Vec3& p : positions) {
      std::snprintf(line, sizeof line, "v %.17g %.17g %.17g\n", p.x(), p.y(), p.z());
      text += line;
    }
    for (const Triangle& t : glb.triangles) {
      std::snprintf(line, sizeof line, "f %d %d %d\n", t[0] + 1, t[1] + 1, t[2] + 1);
      text += line;
    }
    const fs::path file = path(name + ".obj");
    write_text(file, text);
    return file.string();
  };
  const std::string reference = write_obj(glb.rest, "reference");
  std::vector<std::string> poses;
  for (std::size_t i = 0; i < glb.examples.size(); ++i) poses.push_back(write_obj(glb.examples[i], glb.names[i]));
  PoseSet obj;
  s = import_pose_set_obj(reference, poses, &obj);
  ASSERT_TRUE(s.ok()) << describe(s);
  EXPECT_EQ(obj.triangles, glb.triangles);
  EXPECT_EQ(obj.names, glb.names);  // file stems vs targetNames
  EXPECT_EQ(max_difference(obj.rest, glb.rest), 0.0);  // written with 17 digits
  ASSERT_EQ(obj.examples.size(), glb.examples.size());
  for (std::size_t i = 0; i < glb.examples.size(); ++i) {
    EXPECT_LT(max_difference(obj.examples[i], glb.examples[i]), 1e-6) << obj.names[i];
  }
}

// Choosing the mesh and primitives (GltfSelection, shellik-bake --mesh
// --primitive) on a file of the project's own (tests/support/bar_and_helix.h:
// mesh 0 with the bar and the helix as primitives 0 and 1, three shared
// targets, and mesh 1 with the helix alone), the twin of ImportSelection's
// tests on MorphStressTest.
TEST_F(ImportTest, GeneratedPrimitivesAreMergedInTheOrderAskedAndTheRestIsNamedAsLeftOut) {
  const testing::BarAndHelix made = testing::bar_and_helix_glb(true);
  const std::size_t nb = made.bar.rest.size(), nh = made.helix.rest.size();
  const fs::path file = path("bar_and_helix.glb");
  write_bytes(file, made.glb.data(), made.glb.size());
  PoseSet all, second, swapped;
  std::vector<std::string> notes;
  ASSERT_TRUE(import_pose_set_gltf(file.string(), GltfSelection{}, &all, &notes).ok());
  ASSERT_EQ(all.rest.size(), nb + nh);
  ASSERT_EQ(all.examples.size(), 3u);
  ASSERT_FALSE(notes.empty());
  const std::string merged = "2 primitives (" + std::to_string(nb) + " + " + std::to_string(nh) + " vertices";
  EXPECT_NE(notes[0].find(merged), std::string::npos) << notes[0];
  for (std::size_t v = 0; v < nb; ++v) ASSERT_LT((all.rest[v] - made.bar.rest[v]).norm(), 1e-6);
  for (std::size_t v = 0; v < nh; ++v) ASSERT_LT((all.examples[2][nb + v] - made.helix.examples[2][v]).norm(), 1e-6);

  ASSERT_TRUE(import_pose_set_gltf(file.string(), GltfSelection{"", {1}}, &second, &notes).ok());
  ASSERT_EQ(second.rest.size(), nh);
  bool left_out = false;
  for (const std::string& n : notes) left_out = left_out || n.find("primitive 0: left out") != std::string::npos;
  EXPECT_TRUE(left_out) << notes.back();
  // Primitive 1 alone is the tail of the merged mesh, with its triangles shifted back.
  for (std::size_t v = 0; v < nh; ++v) {
    ASSERT_EQ(second.rest[v], all.rest[nb + v]);
    for (std::size_t i = 0; i < 3; ++i) ASSERT_EQ(second.examples[i][v], all.examples[i][nb + v]);
  }
  const std::size_t first_triangles = all.triangles.size() - second.triangles.size();
  ASSERT_EQ(first_triangles, made.bar.triangles.size());
  for (std::size_t t = 0; t < second.triangles.size(); ++t)
    for (int c = 0; c < 3; ++c)
      ASSERT_EQ(second.triangles[t][c] + static_cast<int>(nb), all.triangles[first_triangles + t][c]);

  // 1, 0: the helix's vertices first.
  ASSERT_TRUE(import_pose_set_gltf(file.string(), GltfSelection{"0", {1, 0}}, &swapped, &notes).ok());
  ASSERT_EQ(swapped.rest.size(), nb + nh);
  const std::string order = "primitives 1, 0 of 2 (" + std::to_string(nh) + " + " + std::to_string(nb) + " vertices";
  EXPECT_NE(notes[0].find(order), std::string::npos) << notes[0];
  for (std::size_t v = 0; v < nh; ++v) ASSERT_EQ(swapped.rest[v], all.rest[nb + v]);
  for (std::size_t v = 0; v < nb; ++v) ASSERT_EQ(swapped.rest[nh + v], all.rest[v]);
}

TEST_F(ImportTest, GeneratedMeshIsChosenByNameOrIndexAndTheOthersAreNamedAsLeftOut) {
  const testing::BarAndHelix made = testing::bar_and_helix_glb(true);
  const fs::path file = path("bar_and_helix.glb");
  write_bytes(file, made.glb.data(), made.glb.size());
  PoseSet by_name, by_index, first;
  std::vector<std::string> notes;
  ASSERT_TRUE(import_pose_set_gltf(file.string(), GltfSelection{"HelixOnly", {}}, &by_name, &notes).ok());
  ASSERT_EQ(by_name.rest.size(), made.helix.rest.size());
  for (std::size_t v = 0; v < by_name.rest.size(); ++v) ASSERT_LT((by_name.rest[v] - made.helix.rest[v]).norm(), 1e-6);
  ASSERT_EQ(notes.size(), 2u);
  EXPECT_NE(notes[0].find("mesh 1 'HelixOnly'"), std::string::npos) << notes[0];
  EXPECT_NE(notes[1].find("mesh 0 'BarAndHelix': left out"), std::string::npos) << notes[1];
  ASSERT_TRUE(import_pose_set_gltf(file.string(), GltfSelection{"1", {}}, &by_index, &notes).ok());
  EXPECT_EQ(by_index.rest, by_name.rest);
  EXPECT_EQ(by_index.triangles, by_name.triangles);
  ASSERT_TRUE(import_pose_set_gltf(file.string(), GltfSelection{}, &first, &notes).ok());
  EXPECT_EQ(first.rest.size(), made.bar.rest.size() + made.helix.rest.size());
  EXPECT_NE(notes.back().find("mesh 1 'HelixOnly': left out"), std::string::npos) << notes.back();
  BakeExtras extras;
  EXPECT_TRUE(import_gltf_extras(file.string(), GltfSelection{"HelixOnly", {}}, &extras).ok());
}

// Several meshes driven by one set of morph targets (a face, its teeth and
// eyelashes, as exporters write them): a mesh with the read mesh's target
// names follows it, every primitive, moved into its frame by the two nodes;
// a mesh with other targets is left out, and naming a mesh reads it alone
// (issue 16, item 1).
TEST_F(ImportTest, GeneratedMeshesSharingTheMorphTargetsAreMergedInTheFirstMeshsFrame) {
  const testing::BarAndHelix made = testing::bar_and_helix_glb(/*second_mesh=*/true, /*shared_mesh=*/true);
  const std::size_t nb = made.bar.rest.size(), nh = made.helix.rest.size();
  const fs::path file = path("shared.glb");
  write_bytes(file, made.glb.data(), made.glb.size());
  PoseSet all, alone;
  std::vector<std::string> notes;
  ASSERT_TRUE(import_pose_set_gltf(file.string(), GltfSelection{}, &all, &notes).ok());
  ASSERT_EQ(all.rest.size(), nb + nh + 2 * nb);
  ASSERT_EQ(all.examples.size(), 3u);
  ASSERT_EQ(all.parts.size(), 4u);
  EXPECT_EQ(all.parts[0].name.rfind("BarAndHelix/", 0), 0u) << all.parts[0].name;
  // Cap's two instances, each named after its node, each moved by it.
  const std::vector<std::pair<std::string, Vec3>> instances = {{"CapNode/", made.cap_shift}, {"CapNode2/", made.cap_shift2}};
  for (std::size_t c = 0; c < 2; ++c) {
    const RenderPart& part = all.parts[2 + c];
    EXPECT_EQ(part.name.rfind(instances[c].first, 0), 0u) << part.name;
    EXPECT_EQ(part.first_vertex, nb + nh + c * nb);
    EXPECT_EQ(part.vertex_count, nb);
    EXPECT_EQ(part.source_index, 0);
    for (std::size_t v = 0; v < nb; ++v) {
      ASSERT_LT((all.rest[part.first_vertex + v] - (made.bar.rest[v] + instances[c].second)).norm(), 1e-5) << v;
      for (std::size_t i = 0; i < 3; ++i)
        ASSERT_LT((all.examples[i][part.first_vertex + v] - (made.bar.examples[i][v] + instances[c].second)).norm(), 1e-5) << v;
    }
    for (std::size_t t = 0; t < made.bar.triangles.size(); ++t)
      for (int k = 0; k < 3; ++k)
        ASSERT_EQ(all.triangles[part.first_triangle + t][k], made.bar.triangles[t][k] + static_cast<int>(part.first_vertex));
  }
  bool merged = false, left_out = false;
  for (const std::string& n : notes) {
    merged = merged || n.find("mesh 2 'Cap' under node 3 'CapNode2': merged after mesh 0") != std::string::npos;
    left_out = left_out || (n.find("mesh 1 'HelixOnly': left out") != std::string::npos &&
                            n.find("not the read mesh's by name") != std::string::npos);
  }
  EXPECT_TRUE(merged && left_out) << ::testing::PrintToString(notes);
  // Naming the mesh reads it alone; the notes say why the cap is left out.
  ASSERT_TRUE(import_pose_set_gltf(file.string(), GltfSelection{"0", {}}, &alone, &notes).ok());
  EXPECT_EQ(alone.rest.size(), nb + nh);
  EXPECT_NE(notes.back().find("mesh 2 'Cap': left out (--mesh and --primitive"), std::string::npos) << notes.back();
  // Naming the cap reads its first instance and says the other is left out.
  ASSERT_TRUE(import_pose_set_gltf(file.string(), GltfSelection{"Cap", {}}, &alone, &notes).ok());
  EXPECT_EQ(alone.rest.size(), nb);
  bool one_instance = false;
  for (const std::string& n : notes) one_instance = one_instance || n.find("shown by 2 nodes; the first is read") != std::string::npos;
  EXPECT_TRUE(one_instance) << ::testing::PrintToString(notes);
  // And the baker takes it all: four render parts.
  const std::string out = path("shared.shk").string();
  ASSERT_EQ(std::system((std::string(SHELLIK_BAKE_EXE) + " '" + file.string() + "' --levels 100 -q -o '" + out + "'").c_str()), 0);
  const std::vector<unsigned char> bytes = testing::read_bytes(out);
  Asset asset;
  ASSERT_TRUE(Asset::open(std::as_bytes(std::span(bytes.data(), bytes.size())), &asset).ok());
  EXPECT_EQ(asset.render_vertex_count(), nb + nh + 2 * nb);
  EXPECT_EQ(asset.render_part_count(), 4u);
}

TEST_F(ImportTest, GeneratedSelectionOfWhatTheFileLacksIsAClearErrorAndTheOutputIsKept) {
  const testing::BarAndHelix made = testing::bar_and_helix_glb(false);
  const fs::path file = path("bar_and_helix.glb");
  write_bytes(file, made.glb.data(), made.glb.size());
  testing::expect_bad_selections_refused(file.string(), "bar_and_helix.glb", "1", 0, "0 'BarAndHelix'");
}

TEST_F(ImportTest, BakerCliTakesMeshAndPrimitiveOnAGeneratedFile) {
  const testing::BarAndHelix made = testing::bar_and_helix_glb(true);
  const fs::path file = path("bar_and_helix.glb");
  write_bytes(file, made.glb.data(), made.glb.size());
  const std::string out = path("helix.shk").string();
  const std::string base = std::string(SHELLIK_BAKE_EXE) + " '" + file.string() + "' --levels 100 -o '" + out + "'";
  EXPECT_EQ(std::system((base + " --primitive 1 -q").c_str()), 0);
  EXPECT_TRUE(fs::exists(out));
  fs::remove(out);
  EXPECT_EQ(std::system((base + " --mesh HelixOnly -q").c_str()), 0);
  EXPECT_TRUE(fs::exists(out));
  const int bad = std::system((base + " --mesh Nope -q 2>/dev/null").c_str());
  EXPECT_TRUE(WIFEXITED(bad) && WEXITSTATUS(bad) == 2) << "bad input: exit 2";
  const int usage = std::system((base + " --mesh 0 --clip Run -q 2>/dev/null").c_str());
  EXPECT_TRUE(WIFEXITED(usage) && WEXITSTATUS(usage) == 1) << "--mesh with --clip: exit 1";
}

TEST(ImportGltf, MissingFile) {
  const std::string missing = "/nonexistent/dir/no_such_pose_set.glb";
  PoseSet set;
  const Status s = import_pose_set_gltf(missing, &set);
  EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument);
  EXPECT_NE(std::string(s.message()).find("no_such_pose_set.glb"), std::string::npos) << s.message();
  EXPECT_NE(std::string(s.message()).find("does not exist"), std::string::npos) << s.message();
}

TEST(ImportGltf, CatImports) {
  SHELLIK_SKIP_WITHOUT(kCatGlb);
  PoseSet set;
  const Status s = import_pose_set_gltf(kCatGlb.string(), &set);
  ASSERT_TRUE(s.ok()) << describe(s);
  EXPECT_EQ(set.rest.size(), 7207u);
  EXPECT_EQ(set.triangles.size(), 14410u);
  EXPECT_EQ(set.examples.size(), 9u);
}

// ------------------------------------------------------------ synthetic glTF

TEST_F(ImportTest, GlbStridedSparseAndNamed) {
  GltfBuilder b;
  // POSITION interleaved with a dummy float (16-byte stride), 4 bytes in.
  std::vector<float> interleaved;
  for (int v = 0; v < 4; ++v) {
    interleaved.push_back(-7.0f);  // not part of POSITION
    for (int c = 0; c < 3; ++c) interleaved.push_back(kTetra[v * 3 + c]);
  }
  const int pos = b.accessor(b.view(interleaved, 16), 4, kF32, 4, "VEC3");
  const int idx = b.accessor(b.view(kTetraFaces), 0, kU16, 12, "SCALAR");
  // Target 0: dense deltas. Target 1: sparse-only (no bufferView), vertex 3 moves.
  const std::vector<float> deltas = {0, 0, 0, 0.5f, 0, 0, 0, 0.25f, 0, 0, 0, -0.5f};
  const int t0 = b.accessor(b.view(deltas), 0, kF32, 4, "VEC3");
  const int t1 = b.accessor(-1, 0, kF32, 4, "VEC3");
  const std::vector<std::uint8_t> sparse_idx = {3, 0, 0, 0};  // padded to 4 bytes
  const std::vector<float> sparse_val = {1.0f, 2.0f, 3.0f};
  const int si = b.view(sparse_idx);
  const int sv = b.view(sparse_val);
  b.doc()["accessors"][t1]["sparse"] = {
      {"count", 1},
      {"indices", {{"bufferView", si}, {"componentType", kU8}}},
      {"values", {{"bufferView", sv}}}};
  b.mesh(pos, idx, {t0, t1, -1}, {"open", "lift", "same"});
  const auto bytes = b.glb();
  const fs::path file = path("tetra.glb");
  write_bytes(file, bytes.data(), bytes.size());

  PoseSet set;
  const Status s = import_pose_set_gltf(file.string(), &set);
  ASSERT_TRUE(s.ok()) << describe(s);
  ASSERT_EQ(set.rest.size(), 4u);
  for (int v = 0; v < 4; ++v) {
    EXPECT_EQ(set.rest[v], Vec3(kTetra[3 * v], kTetra[3 * v + 1], kTetra[3 * v + 2])) << v;
  }
  ASSERT_EQ(set.triangles.size(), 4u);
  EXPECT_EQ(set.triangles[0], (Triangle{0, 2, 1}));
  EXPECT_EQ(set.triangles[3], (Triangle{1, 2, 3}));
  EXPECT_EQ(set.names, (std::vector<std::string>{"open", "lift", "same"}));
  ASSERT_EQ(set.examples.size(), 3u);
  EXPECT_EQ(set.examples[0][1], Vec3(1.5, 0, 0));
  EXPECT_EQ(set.examples[0][2], Vec3(0, 1.25, 0));
  EXPECT_EQ(set.examples[0][3], Vec3(0, 0, 0.5));
  EXPECT_EQ(set.examples[1][0], set.rest[0]);
  EXPECT_EQ(set.examples[1][3], Vec3(1, 2, 4));
  EXPECT_EQ(set.examples[2], set.rest);  // a target without POSITION

  MeshTopology topo;
  const Status t = MeshTopology::build(4, set.triangles, &topo);
  ASSERT_TRUE(t.ok()) << describe(t);
  EXPECT_EQ(topo.boundary_edge_count(), 0);
}

TEST_F(ImportTest, GltfJsonWithDataUriAndUnnamedTargets) {
  GltfBuilder b;
  const int pos = b.accessor(b.view(kTetra), 0, kF32, 4, "VEC3");
  const std::vector<std::uint32_t> faces(kTetraFaces.begin(), kTetraFaces.end());
  const int idx = b.accessor(b.view(faces), 0, kU32, 12, "SCALAR");
  const int t0 = b.accessor(b.view(std::vector<float>(12, 0.125f)), 0, kF32, 4, "VEC3");
  b.mesh(pos, idx, {t0, t0});
  const fs::path file = path("tetra.gltf");
  write_text(file, b.gltf_data_uri());
  PoseSet set;
  const Status s = import_pose_set_gltf(file.string(), &set);
  ASSERT_TRUE(s.ok()) << describe(s);
  EXPECT_EQ(set.triangles.size(), 4u);
  EXPECT_EQ(set.names, (std::vector<std::string>{"target_0", "target_1"}));
  EXPECT_EQ(set.examples[1][3], Vec3(0.125, 0.125, 1.125));
}

// Every primitive of mesh 0 is read, in file order, its triangles offset by
// the vertices before it; primitives with different targets are refused,
// naming the primitive; other meshes are named as left out (issue 16).
TEST_F(ImportTest, GltfPrimitivesAreMergedAndOtherMeshesNamed) {
  GltfBuilder b;
  const int pos = b.accessor(b.view(kTetra), 0, kF32, 4, "VEC3");
  const std::vector<std::uint32_t> faces(kTetraFaces.begin(), kTetraFaces.end());
  const int idx = b.accessor(b.view(faces), 0, kU32, 12, "SCALAR");
  const int t0 = b.accessor(b.view(std::vector<float>(12, 0.125f)), 0, kF32, 4, "VEC3");
  const int t1 = b.accessor(b.view(std::vector<float>(12, -0.5f)), 0, kF32, 4, "VEC3");
  b.mesh(pos, idx, {t0});
  b.add_primitive(pos, idx, {t1});
  b.add_mesh(pos, idx, "hat");
  const fs::path file = path("two_primitives.gltf");
  write_text(file, b.gltf_data_uri());
  PoseSet set;
  std::vector<std::string> notes;
  const Status s = import_pose_set_gltf(file.string(), &set, &notes);
  ASSERT_TRUE(s.ok()) << describe(s);
  ASSERT_EQ(set.rest.size(), 8u);
  ASSERT_EQ(set.triangles.size(), 8u);
  EXPECT_EQ(set.triangles[4][0], static_cast<std::int32_t>(kTetraFaces[0]) + 4);
  ASSERT_EQ(set.examples.size(), 1u);
  EXPECT_EQ(set.examples[0][0], set.rest[0] + Vec3(0.125, 0.125, 0.125));
  EXPECT_EQ(set.examples[0][4], set.rest[4] + Vec3(-0.5, -0.5, -0.5));
  ASSERT_EQ(notes.size(), 2u);
  EXPECT_NE(notes[0].find("2 primitives (4 + 4 vertices, 1 morph targets)"), std::string::npos) << notes[0];
  EXPECT_NE(notes[1].find("mesh 1 'hat': left out"), std::string::npos) << notes[1];

  GltfBuilder c;
  const int pos2 = c.accessor(c.view(kTetra), 0, kF32, 4, "VEC3");
  const int idx2 = c.accessor(c.view(faces), 0, kU32, 12, "SCALAR");
  const int d0 = c.accessor(c.view(std::vector<float>(12, 0.125f)), 0, kF32, 4, "VEC3");
  c.mesh(pos2, idx2, {d0, d0});
  c.add_primitive(pos2, idx2, {d0});
  const fs::path bad = path("mismatched_targets.gltf");
  write_text(bad, c.gltf_data_uri());
  PoseSet unchanged;
  const Status e = import_pose_set_gltf(bad.string(), &unchanged);
  EXPECT_EQ(e.code(), ErrorCode::kConnectivityMismatch) << describe(e);
  EXPECT_NE(std::string(e.message()).find("mesh 0 primitive 1 has 1 morph targets, primitive 0 has 2"),
            std::string::npos) << e.message();
  EXPECT_TRUE(unchanged.rest.empty());
}

// A lines primitive beside the triangles (a hair guide, a debug line): left
// out of a default import, and said so, not an error for the whole mesh;
// asked for by --primitive, it is the error it was (issue 16: nothing dropped
// silently, nothing refused that can be baked).
TEST_F(ImportTest, LinesBesideTrianglesAreLeftOutAndNamed) {
  GltfBuilder b;
  const int pos = b.accessor(b.view(kTetra), 0, kF32, 4, "VEC3");
  const std::vector<std::uint8_t> faces(kTetraFaces.begin(), kTetraFaces.end());
  const int idx = b.accessor(b.view(faces), 0, kU8, 12, "SCALAR");
  b.mesh(pos, idx, {});
  b.add_primitive(pos, idx, {});
  b.doc()["meshes"][0]["primitives"][1]["mode"] = 1;  // LINES
  const auto bytes = b.glb();
  const fs::path file = path("with_lines.glb");
  write_bytes(file, bytes.data(), bytes.size());
  PoseSet set;
  std::vector<std::string> notes;
  const Status s = import_pose_set_gltf(file.string(), GltfSelection{}, &set, &notes);
  ASSERT_TRUE(s.ok()) << describe(s);
  EXPECT_EQ(set.rest.size(), 4u);
  EXPECT_EQ(set.parts.size(), 1u);
  bool named = false;
  for (const std::string& n : notes) named = named || n.find("primitive 1: left out (mode 1, not triangles)") != std::string::npos;
  EXPECT_TRUE(named) << ::testing::PrintToString(notes);
  BakeExtras extras;
  EXPECT_TRUE(import_gltf_extras(file.string(), GltfSelection{}, &extras).ok());
  PoseSet kept;
  const Status asked = import_pose_set_gltf(file.string(), GltfSelection{"", {0, 1}}, &kept, &notes);
  EXPECT_EQ(asked.code(), ErrorCode::kInvalidArgument) << describe(asked);
  EXPECT_NE(std::string(asked.message()).find("mode 1 is not TRIANGLES"), std::string::npos) << asked.message();
}

TEST_F(ImportTest, GlbDetectedByMagicNotExtension) {
  GltfBuilder b;
  const int pos = b.accessor(b.view(kTetra), 0, kF32, 4, "VEC3");
  const std::vector<std::uint8_t> faces(kTetraFaces.begin(), kTetraFaces.end());
  const int idx = b.accessor(b.view(faces), 0, kU8, 12, "SCALAR");
  b.mesh(pos, idx, {});
  const auto bytes = b.glb();
  const fs::path file = path("actually_binary.gltf");
  write_bytes(file, bytes.data(), bytes.size());
  PoseSet set;
  const Status s = import_pose_set_gltf(file.string(), &set);
  ASSERT_TRUE(s.ok()) << describe(s);
  EXPECT_EQ(set.triangles.size(), 4u);
  EXPECT_TRUE(set.examples.empty());
}

TEST_F(ImportTest, GlbWithoutIndicesIsATriangleSoup) {
  GltfBuilder b;
  const std::vector<float> soup = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  const int pos = b.accessor(b.view(soup), 0, kF32, 6, "VEC3");
  b.mesh(pos, -1, {});
  const auto bytes = b.glb();
  const fs::path file = path("soup.glb");
  write_bytes(file, bytes.data(), bytes.size());
  PoseSet set;
  const Status s = import_pose_set_gltf(file.string(), &set);
  ASSERT_TRUE(s.ok()) << describe(s);
  EXPECT_EQ(set.triangles, (std::vector<Triangle>{{0, 1, 2}, {3, 4, 5}}));
}

// One malformed file per failure mode: code, and the file and element named.
struct BadGltf {
  const char* name;
  ErrorCode code;
  const char* must_mention;  // besides the file name
};

class MalformedGltf : public ImportTest {
 protected:
  void expect_failure(GltfBuilder& b, const BadGltf& bad) {
    const auto bytes = b.glb();
    const fs::path file = path(std::string(bad.name) + ".glb");
    write_bytes(file, bytes.data(), bytes.size());
    PoseSet set;
    const Status s = import_pose_set_gltf(file.string(), &set);
    EXPECT_EQ(s.code(), bad.code) << bad.name << ": " << describe(s);
    const std::string message = s.message();
    EXPECT_NE(message.find(file.filename().string()), std::string::npos) << message;
    EXPECT_NE(message.find(bad.must_mention), std::string::npos) << message;
    EXPECT_TRUE(set.rest.empty()) << "output left unchanged on failure";
  }
};

TEST_F(MalformedGltf, IndexOutOfRange) {
  GltfBuilder b;
  const int pos = b.accessor(b.view(kTetra), 0, kF32, 4, "VEC3");
  std::vector<std::uint16_t> faces = kTetraFaces;
  faces[7] = 4;
  const int idx = b.accessor(b.view(faces), 0, kU16, 12, "SCALAR");
  b.mesh(pos, idx, {});
  expect_failure(b, {"bad_index", ErrorCode::kIndexOutOfRange, "indices accessor 1"});
}

TEST_F(MalformedGltf, TargetCountMismatch) {
  GltfBuilder b;
  const int pos = b.accessor(b.view(kTetra), 0, kF32, 4, "VEC3");
  const int idx = b.accessor(b.view(kTetraFaces), 0, kU16, 12, "SCALAR");
  const int good = b.accessor(b.view(std::vector<float>(12, 0.f)), 0, kF32, 4, "VEC3");
  const int short_target = b.accessor(b.view(std::vector<float>(9, 0.f)), 0, kF32, 3, "VEC3");
  b.mesh(pos, idx, {good, short_target});
  expect_failure(b, {"short_target", ErrorCode::kConnectivityMismatch,
                     "mesh 0 primitive 0 target 1 POSITION accessor 3"});
}

TEST_F(MalformedGltf, AccessorOverrunsItsBufferView) {
  GltfBuilder b;
  const int pos = b.accessor(b.view(kTetra), 4, kF32, 4, "VEC3");  // 4 bytes too far
  const int idx = b.accessor(b.view(kTetraFaces), 0, kU16, 12, "SCALAR");
  b.mesh(pos, idx, {});
  expect_failure(b, {"overrun", ErrorCode::kInvalidArgument, "POSITION accessor 0"});
}

TEST_F(MalformedGltf, StrideTooSmall) {
  GltfBuilder b;
  const int pos = b.accessor(b.view(kTetra.data(), kTetra.size() * 4, 8), 0, kF32, 4, "VEC3");
  const int idx = b.accessor(b.view(kTetraFaces), 0, kU16, 12, "SCALAR");
  b.mesh(pos, idx, {});
  expect_failure(b, {"small_stride", ErrorCode::kInvalidArgument, "byteStride"});
}

TEST_F(MalformedGltf, BufferViewOverrunsBuffer) {
  GltfBuilder b;
  const int pos = b.accessor(b.view(kTetra), 0, kF32, 4, "VEC3");
  const int idx = b.accessor(b.view(kTetraFaces), 0, kU16, 12, "SCALAR");
  b.doc()["bufferViews"][idx]["byteLength"] = 4096;
  b.mesh(pos, idx, {});
  // tinygltf or the importer may catch it first; either way a clean error.
  expect_failure(b, {"view_overrun", ErrorCode::kInvalidArgument, "bufferView"});
}

TEST_F(MalformedGltf, NonFinitePosition) {
  GltfBuilder b;
  std::vector<float> tetra = kTetra;
  tetra[7] = std::numeric_limits<float>::quiet_NaN();
  const int pos = b.accessor(b.view(tetra), 0, kF32, 4, "VEC3");
  const int idx = b.accessor(b.view(kTetraFaces), 0, kU16, 12, "SCALAR");
  b.mesh(pos, idx, {});
  expect_failure(b, {"nan", ErrorCode::kNonFiniteInput, "vertex 2"});
}

TEST_F(MalformedGltf, InfiniteDelta) {
  GltfBuilder b;
  const int pos = b.accessor(b.view(kTetra), 0, kF32, 4, "VEC3");
  const int idx = b.accessor(b.view(kTetraFaces), 0, kU16, 12, "SCALAR");
  std::vector<float> deltas(12, 0.f);
  deltas[0] = std::numeric_limits<float>::infinity();
  const int t = b.accessor(b.view(deltas), 0, kF32, 4, "VEC3");
  b.mesh(pos, idx, {t});
  expect_failure(b, {"inf_delta", ErrorCode::kNonFiniteInput, "target 0 POSITION"});
}

TEST_F(MalformedGltf, LinesAreNotTriangles) {
  GltfBuilder b;
  const int pos = b.accessor(b.view(kTetra), 0, kF32, 4, "VEC3");
  const int idx = b.accessor(b.view(kTetraFaces), 0, kU16, 12, "SCALAR");
  b.mesh(pos, idx, {}, {}, 1);
  expect_failure(b, {"lines", ErrorCode::kInvalidArgument, "TRIANGLES"});
}

TEST_F(MalformedGltf, IntegerPositions) {
  GltfBuilder b;
  const std::vector<std::uint16_t> ints(12, 1);
  const int pos = b.accessor(b.view(ints), 0, kU16, 4, "VEC3");
  const int idx = b.accessor(b.view(kTetraFaces), 0, kU16, 12, "SCALAR");
  b.mesh(pos, idx, {});
  expect_failure(b, {"int_positions", ErrorCode::kInvalidArgument, "expected FLOAT VEC3"});
}

TEST_F(MalformedGltf, SparseIndexOutOfRange) {
  GltfBuilder b;
  const int pos = b.accessor(b.view(kTetra), 0, kF32, 4, "VEC3");
  const int idx = b.accessor(b.view(kTetraFaces), 0, kU16, 12, "SCALAR");
  const int t = b.accessor(-1, 0, kF32, 4, "VEC3");
  const int si = b.view(std::vector<std::uint32_t>{9});
  const int sv = b.view(std::vector<float>{1, 2, 3});
  b.doc()["accessors"][t]["sparse"] = {{"count", 1},
                                       {"indices", {{"bufferView", si}, {"componentType", kU32}}},
                                       {"values", {{"bufferView", sv}}}};
  b.mesh(pos, idx, {t});
  expect_failure(b, {"sparse_oob", ErrorCode::kIndexOutOfRange, "sparse index"});
}

TEST_F(MalformedGltf, MissingAccessor) {
  GltfBuilder b;
  const int pos = b.accessor(b.view(kTetra), 0, kF32, 4, "VEC3");
  b.mesh(pos, 7, {});
  // tinygltf itself rejects the dangling index ("primitive indices accessor out of bounds").
  expect_failure(b, {"no_accessor", ErrorCode::kInvalidArgument, "indices accessor"});
}

TEST_F(ImportTest, GltfGarbageAndEmptyFiles) {
  const fs::path garbage = path("garbage.gltf");
  write_text(garbage, "{ this is not json");
  PoseSet set;
  Status s = import_pose_set_gltf(garbage.string(), &set);
  EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument) << describe(s);
  EXPECT_NE(std::string(s.message()).find("garbage.gltf"), std::string::npos) << s.message();

  const fs::path empty = path("empty.glb");
  write_text(empty, "");
  s = import_pose_set_gltf(empty.string(), &set);
  EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument) << describe(s);
  EXPECT_NE(std::string(s.message()).find("empty.glb"), std::string::npos) << s.message();

  s = import_pose_set_gltf(dir_.string(), &set);  // a directory
  EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument) << describe(s);
}

// ------------------------------------------------------------ OBJ

const char* kQuadPyramid =
    "# a square pyramid, base as one quad\n"
    "v 0 0 0\n"
    "v 1 0 0\n"
    "v 1 1 0\n"
    "v 0 1 0\n"
    "v 0.5 0.5 1\n"
    "vt 0 0\n"
    "vn 0 0 1\n"
    "f 1/1/1 4/1/1 3/1/1 2/1/1\n"  // base quad, facing down
    "f 1//1 2//1 5//1\n"
    "f 2/1 3/1 5/1\n"
    "f -3 -2 -1\n"  // 3 4 5, relative to the 5 vertices read so far
    "f 4 1 5 # trailing comment\n";

TEST_F(ImportTest, ObjFaceFormsNegativeIndicesAndFans) {
  const fs::path ref = path("pyramid.obj");
  const fs::path pose = path("pyramid-up.obj");
  write_text(ref, kQuadPyramid);
  std::string moved = kQuadPyramid;
  moved.replace(moved.find("v 0.5 0.5 1"), 11, "v 0.5 0.5 2");
  write_text(pose, moved);
  PoseSet set;
  const std::vector<std::string> poses = {pose.string()};
  const Status s = import_pose_set_obj(ref.string(), poses, &set);
  ASSERT_TRUE(s.ok()) << describe(s);
  ASSERT_EQ(set.rest.size(), 5u);
  const std::vector<Triangle> expected = {{0, 3, 2}, {0, 2, 1}, {0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}};
  EXPECT_EQ(set.triangles, expected);
  EXPECT_EQ(set.names, std::vector<std::string>{"pyramid-up"});
  ASSERT_EQ(set.examples.size(), 1u);
  EXPECT_EQ(set.examples[0][4], Vec3(0.5, 0.5, 2));
  MeshTopology topo;
  const Status t = MeshTopology::build(5, set.triangles, &topo);
  ASSERT_TRUE(t.ok()) << describe(t);
  EXPECT_EQ(topo.boundary_edge_count(), 0);
}

TEST_F(ImportTest, ObjFaceIndexOutOfRange) {
  for (const std::string face : {"f 1 2 6", "f 1 0 2", "f 1 2 -6"}) {
    const fs::path ref = path("bad_index.obj");
    write_text(ref, "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv 1 1 1\nf 1 2 3\n" + face + "\n");
    PoseSet set;
    const Status s = import_pose_set_obj(ref.string(), {}, &set);
    EXPECT_EQ(s.code(), ErrorCode::kIndexOutOfRange) << face << ": " << describe(s);
    EXPECT_NE(std::string(s.message()).find("bad_index.obj:7"), std::string::npos)
        << "file and line: " << s.message();
  }
}

TEST_F(ImportTest, ObjPoseWithDifferentVertexCount) {
  const fs::path ref = path("pyramid.obj");
  const fs::path pose = path("pyramid-extra.obj");
  write_text(ref, kQuadPyramid);
  write_text(pose, std::string(kQuadPyramid) + "v 9 9 9\n");
  PoseSet set;
  const std::vector<std::string> poses = {pose.string()};
  const Status s = import_pose_set_obj(ref.string(), poses, &set);
  EXPECT_EQ(s.code(), ErrorCode::kConnectivityMismatch) << describe(s);
  EXPECT_NE(std::string(s.message()).find("pyramid-extra.obj"), std::string::npos) << s.message();
  EXPECT_NE(std::string(s.message()).find("6 vertices"), std::string::npos) << s.message();
}

TEST_F(ImportTest, ObjPoseWithDifferentFaces) {
  const fs::path ref = path("pyramid.obj");
  const fs::path pose = path("pyramid-flipped.obj");
  write_text(ref, kQuadPyramid);
  std::string flipped = kQuadPyramid;
  flipped.replace(flipped.find("f 2/1 3/1 5/1"), 13, "f 3/1 2/1 5/1");
  write_text(pose, flipped);
  PoseSet set;
  const std::vector<std::string> poses = {pose.string()};
  const Status s = import_pose_set_obj(ref.string(), poses, &set);
  EXPECT_EQ(s.code(), ErrorCode::kConnectivityMismatch) << describe(s);
  EXPECT_NE(std::string(s.message()).find("pyramid-flipped.obj:11: face 2"), std::string::npos)
      << s.message();
}

TEST_F(ImportTest, ObjMalformedAndNonFinite) {
  struct Case {
    const char* text;
    ErrorCode code;
  };
  const Case cases[] = {
      {"v 0 0\nf 1 1 1\n", ErrorCode::kInvalidArgument},            // short vertex
      {"v 0 0 zero\n", ErrorCode::kInvalidArgument},                // not a number
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", ErrorCode::kInvalidArgument},      // 2-gon
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n", ErrorCode::kInvalidArgument},    // bad item
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3/1/1/1\n", ErrorCode::kInvalidArgument},
      {"v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", ErrorCode::kNonFiniteInput},
      {"v 0 0 0\nv 1 0 0\nv 0 1 inf\nf 1 2 3\n", ErrorCode::kNonFiniteInput},
      {"# nothing\n", ErrorCode::kEmptyMesh},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\n", ErrorCode::kEmptyMesh},
  };
  for (const Case& c : cases) {
    const fs::path ref = path("malformed.obj");
    write_text(ref, c.text);
    PoseSet set;
    const Status s = import_pose_set_obj(ref.string(), {}, &set);
    EXPECT_EQ(s.code(), c.code) << c.text << describe(s);
    EXPECT_NE(std::string(s.message()).find("malformed.obj"), std::string::npos) << s.message();
  }
}

TEST_F(ImportTest, ObjMissingPoseFile) {
  const std::string tetra = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
  write_text(path("reference.obj"), tetra);
  write_text(path("pose-01.obj"), tetra);
  PoseSet set;
  set.names = {"untouched"};
  const std::vector<std::string> poses = {path("pose-01.obj").string(), path("pose-99.obj").string()};
  const Status s = import_pose_set_obj(path("reference.obj").string(), poses, &set);
  EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument) << describe(s);
  EXPECT_NE(std::string(s.message()).find("pose-99.obj"), std::string::npos) << s.message();
  EXPECT_EQ(set.names, std::vector<std::string>{"untouched"}) << "output left unchanged on failure";
  // Without the missing one, the same files import.
  const std::vector<std::string> present = {poses[0]};
  ASSERT_TRUE(import_pose_set_obj(path("reference.obj").string(), present, &set).ok());
  EXPECT_EQ(set.examples.size(), 1u);
}

}  // namespace
}  // namespace shellik::baker

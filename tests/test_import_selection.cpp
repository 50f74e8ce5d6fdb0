// Choosing the mesh and primitives of a glTF file (issue 16 item 1):
// GltfSelection / shellik-bake --mesh --primitive, on MorphStressTest (one
// mesh, primitives of 24 and 1504 vertices, 8 morph targets) and on a copy
// with a second mesh added.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "shellik/baker/import.h"
#include "shellik/baker/import_extras.h"
#include "selection_checks.h"
#include "test_files.h"

namespace shellik {
namespace {

using baker::GltfSelection;
namespace fs = std::filesystem;

class ImportSelection : public testing::ScratchDirTest {
 protected:
  ImportSelection() : ScratchDirTest("shellik_selection_") {}
  void SetUp() override {
    ScratchDirTest::SetUp();
    file_ = testing::test_data_dir() / "morph" / "MorphStressTest.gltf";
  }
  // MorphStressTest with a second mesh "Second" (primitive 1 of mesh 0 only)
  // shown by a second node.
  std::string two_meshes() {
    std::ifstream in(file_);
    nlohmann::json doc = nlohmann::json::parse(in);
    nlohmann::json second = doc["meshes"][0];
    second["name"] = "Second";
    second["primitives"] = nlohmann::json::array({doc["meshes"][0]["primitives"][1]});
    doc["meshes"].push_back(second);
    doc["nodes"].push_back({{"mesh", 1}, {"name", "SecondNode"}});
    doc["scenes"][0]["nodes"].push_back(static_cast<int>(doc["nodes"].size()) - 1);
    const std::string out = path("two_meshes.gltf").string();
    std::ofstream(out) << doc.dump();
    return out;
  }
  fs::path file_;
};

TEST_F(ImportSelection, PrimitivesAreMergedInTheOrderAskedAndTheRestIsNamedAsLeftOut) {
  SHELLIK_SKIP_WITHOUT(file_);
  PoseSet all, second, swapped;
  std::vector<std::string> notes;
  ASSERT_TRUE(baker::import_pose_set_gltf(file_.string(), GltfSelection{}, &all, &notes).ok());
  ASSERT_EQ(all.rest.size(), 1528u);
  ASSERT_EQ(all.examples.size(), 8u);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("2 primitives (24 + 1504 vertices, 8 morph targets)"), std::string::npos) << notes[0];

  ASSERT_TRUE(baker::import_pose_set_gltf(file_.string(), GltfSelection{"", {1}}, &second, &notes).ok());
  ASSERT_EQ(second.rest.size(), 1504u);
  ASSERT_EQ(notes.size(), 2u);
  EXPECT_NE(notes[1].find("primitive 0: left out"), std::string::npos) << notes[1];
  // Primitive 1 alone is the tail of the merged mesh, rest and every example, with its triangles shifted back.
  for (std::size_t v = 0; v < 1504; ++v) {
    ASSERT_EQ(second.rest[v], all.rest[24 + v]);
    for (std::size_t i = 0; i < 8; ++i) ASSERT_EQ(second.examples[i][v], all.examples[i][24 + v]);
  }
  const std::size_t first_triangles = all.triangles.size() - second.triangles.size();
  for (std::size_t t = 0; t < second.triangles.size(); ++t)
    for (int c = 0; c < 3; ++c) ASSERT_EQ(second.triangles[t][c] + 24, all.triangles[first_triangles + t][c]);

  // 1, 0: primitive 1's vertices first.
  ASSERT_TRUE(baker::import_pose_set_gltf(file_.string(), GltfSelection{"0", {1, 0}}, &swapped, &notes).ok());
  ASSERT_EQ(swapped.rest.size(), 1528u);
  EXPECT_NE(notes[0].find("primitives 1, 0 of 2 (1504 + 24 vertices"), std::string::npos) << notes[0];
  for (std::size_t v = 0; v < 1504; ++v) ASSERT_EQ(swapped.rest[v], all.rest[24 + v]);
  for (std::size_t v = 0; v < 24; ++v) ASSERT_EQ(swapped.rest[1504 + v], all.rest[v]);
}

TEST_F(ImportSelection, AMeshIsChosenByNameOrIndexAndTheOthersAreNamedAsLeftOut) {
  SHELLIK_SKIP_WITHOUT(file_);
  const std::string two = two_meshes();
  PoseSet by_name, by_index, first;
  std::vector<std::string> notes;
  ASSERT_TRUE(baker::import_pose_set_gltf(two, GltfSelection{"Second", {}}, &by_name, &notes).ok());
  EXPECT_EQ(by_name.rest.size(), 1504u);
  ASSERT_EQ(notes.size(), 2u);
  EXPECT_NE(notes[0].find("mesh 1 'Second'"), std::string::npos) << notes[0];
  EXPECT_NE(notes[1].find("mesh 0 'Cube.001': left out"), std::string::npos) << notes[1];
  ASSERT_TRUE(baker::import_pose_set_gltf(two, GltfSelection{"1", {}}, &by_index, &notes).ok());
  EXPECT_EQ(by_index.rest, by_name.rest);
  // By default the second mesh, which has mesh 0's target names, is merged
  // after it (issue 16: meshes sharing the morph targets); naming mesh 0
  // reads it alone.
  ASSERT_TRUE(baker::import_pose_set_gltf(two, GltfSelection{}, &first, &notes).ok());
  EXPECT_EQ(first.rest.size(), 1528u + 1504u);
  EXPECT_EQ(first.parts.size(), 3u);
  EXPECT_NE(notes.back().find("mesh 1 'Second' under node 1 'SecondNode': merged after mesh 0"), std::string::npos) << notes.back();
  ASSERT_TRUE(baker::import_pose_set_gltf(two, GltfSelection{"0", {}}, &first, &notes).ok());
  EXPECT_EQ(first.rest.size(), 1528u);
  EXPECT_NE(notes.back().find("mesh 1 'Second': left out"), std::string::npos) << notes.back();
  // The extras come from the same mesh and node.
  baker::BakeExtras extras;
  EXPECT_TRUE(baker::import_gltf_extras(two, GltfSelection{"Second", {}}, &extras).ok());
}

TEST_F(ImportSelection, AMeshOrPrimitiveTheFileLacksIsAClearErrorAndTheOutputIsKept) {
  SHELLIK_SKIP_WITHOUT(file_);
  testing::expect_bad_selections_refused(file_.string(), "MorphStressTest.gltf", "7", 1, "0 'Cube.001'");
}

TEST_F(ImportSelection, TheBakerCliTakesMeshAndPrimitive) {
  SHELLIK_SKIP_WITHOUT(file_);
  const std::string out = path("second.shk").string();
  const std::string base = std::string(SHELLIK_BAKE_EXE) + " '" + file_.string() + "' --levels 100 -o '" + out + "'";
  EXPECT_EQ(std::system((base + " --primitive 1 -q").c_str()), 0);
  EXPECT_TRUE(fs::exists(out));
  const int bad = std::system((base + " --mesh Nope -q 2>/dev/null").c_str());
  EXPECT_TRUE(WIFEXITED(bad) && WEXITSTATUS(bad) == 2) << "bad input: exit 2";
  const int usage = std::system((base + " --mesh 0 --clip Run -q 2>/dev/null").c_str());
  EXPECT_TRUE(WIFEXITED(usage) && WEXITSTATUS(usage) == 1) << "--mesh with --clip: exit 1";
}

}  // namespace
}  // namespace shellik

// The render mesh's parts (issue 16 item 1: a per-primitive render-vertex
// map): the baker refuses parts that do not tile the mesh, Asset::open refuses
// a corrupt parts section, an asset without one is a single whole part, the
// C interface reads them, and shellik-bake names them. The per-primitive
// content of the parts is checked on real and generated two-primitive meshes
// in test_bake.cpp (BakeMorphTargets).
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "asset_patch.h"
#include "bar_and_helix.h"
#include "shellik/asset.h"
#include "shellik/asset_container.h"
#include "shellik/asset_schema.h"
#include "shellik/baker/bake.h"
#include "shellik/baker/import.h"
#include "shellik/shellik_c.h"
#include "test_files.h"

namespace shellik {
namespace {

namespace fs = std::filesystem;

class RenderParts : public testing::ScratchDirTest {
 protected:
  RenderParts() : ScratchDirTest("shellik_parts_") {}
  void SetUp() override {
    ScratchDirTest::SetUp();
    const testing::BarAndHelix made = testing::bar_and_helix_glb();
    glb_ = path("bar_and_helix.glb");
    testing::write_bytes(glb_, made.glb.data(), made.glb.size());
    ASSERT_TRUE(baker::import_pose_set_gltf(glb_.string(), &mesh_, nullptr).ok());
    ASSERT_EQ(mesh_.parts.size(), 2u);
    const Status s = baker::bake(mesh_, {}, baker::BakeDescription{}, &bytes_);
    ASSERT_TRUE(s.ok()) << s.message();
  }
  // The asset with one 32-bit word of a part's record replaced (resealed).
  std::vector<std::byte> patched(std::size_t part, std::size_t word, std::uint32_t value) const {
    return testing::patched_section(bytes_, asset::kRenderPartsSection,
                                    part * sizeof(asset::RenderPartRecord) + 4 * word, value);
  }
  fs::path glb_;
  PoseSet mesh_;
  std::vector<std::byte> bytes_;
};

TEST_F(RenderParts, TheBakerRefusesPartsThatDoNotTileTheMesh) {
  struct Case {
    const char* what;
    void (*spoil)(PoseSet*);
    const char* expected;
  };
  const Case cases[] = {
      {"a gap", [](PoseSet* m) { m->parts[1].first_vertex += 1; }, "does not start at vertex"},
      {"short", [](PoseSet* m) { m->parts[1].vertex_count -= 1; }, "outside the part"},
      {"too long", [](PoseSet* m) { m->parts[1].triangle_count += 1; }, "runs past"},
      {"empty", [](PoseSet* m) { m->parts[0].vertex_count = 0; }, "is empty"},
      {"not covering", [](PoseSet* m) { m->parts.pop_back(); }, "cover"},
      {"crossing triangle", [](PoseSet* m) { m->triangles[0][0] = static_cast<std::int32_t>(m->rest.size()) - 1; },
       "outside the part"},
  };
  for (const Case& c : cases) {
    PoseSet spoilt = mesh_;
    c.spoil(&spoilt);
    std::vector<std::byte> out;
    const Status s = baker::bake(spoilt, {}, baker::BakeDescription{}, &out);
    EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument) << c.what;
    EXPECT_NE(std::string(s.message()).find(c.expected), std::string::npos) << c.what << ": " << s.message();
    EXPECT_TRUE(out.empty()) << c.what;
  }
}

TEST_F(RenderParts, ACorruptPartsSectionIsRefusedAtOpen) {
  Asset good;
  ASSERT_TRUE(Asset::open(bytes_, &good).ok());
  ASSERT_EQ(good.render_part_count(), 2u);
  const std::uint32_t split = good.render_part(1).first_vertex;
  const std::uint32_t n = good.render_vertex_count();
  // Words of a RenderPartRecord: 0-1 name, 2 first_vertex, 3 vertex_count,
  // 4 first_triangle, 5 triangle_count, 6 source_index, 7 reserved.
  struct Case {
    std::size_t part, word;
    std::uint32_t value;
    const char* expected;
  };
  const Case cases[] = {
      {1, 2, split + 1, "does not start where"},
      {0, 3, 0, "is empty"},
      {1, 3, n, "runs past"},
      {0, 3, split - 1, "outside the part"},  // part 0's last vertex left out
      {0, 1, 1u << 30, "name of render part 0"},
  };
  for (const Case& c : cases) {
    Asset asset;
    const Status s = Asset::open(patched(c.part, c.word, c.value), &asset);
    EXPECT_EQ(s.code(), ErrorCode::kCorruptAsset) << c.expected;
    EXPECT_NE(std::string(s.message()).find(c.expected), std::string::npos) << s.message();
  }
  // Parts that tile the vertices but put a triangle outside its part: move
  // the split by one vertex in both records.
  const std::uint32_t record = sizeof(asset::RenderPartRecord);
  std::vector<std::byte> moved = patched(0, 3, split + 1);
  moved = testing::patched_section(moved, asset::kRenderPartsSection, record + 8, split + 1);
  moved = testing::patched_section(moved, asset::kRenderPartsSection, record + 12, n - split - 1);
  Asset asset;
  const Status s = Asset::open(moved, &asset);
  EXPECT_EQ(s.code(), ErrorCode::kCorruptAsset);
  EXPECT_NE(std::string(s.message()).find("outside the part"), std::string::npos) << s.message();
}

TEST_F(RenderParts, AnAssetWithoutThemIsOneWholePart) {
  // A single-part mesh (OBJ, generated) is baked without the section.
  PoseSet single = mesh_;
  single.parts.clear();
  std::vector<std::byte> out;
  ASSERT_TRUE(baker::bake(single, {}, baker::BakeDescription{}, &out).ok());
  asset::Container c;
  ASSERT_TRUE(asset::Container::open(out, &c).ok());
  EXPECT_EQ(c.find(asset::kRenderPartsSection).element_size, 0u);
  Asset asset;
  ASSERT_TRUE(Asset::open(out, &asset).ok());
  ASSERT_EQ(asset.render_part_count(), 1u);
  const RenderPartView whole = asset.render_part(0);
  EXPECT_TRUE(whole.name.empty());
  EXPECT_EQ(whole.first_vertex, 0u);
  EXPECT_EQ(whole.vertex_count, asset.render_vertex_count());
  EXPECT_EQ(whole.first_triangle, 0u);
  EXPECT_EQ(whole.triangle_count, asset.render_triangle_count());
  EXPECT_EQ(whole.source_index, -1);
}

TEST_F(RenderParts, TheCInterfaceReadsThem) {
  shk_asset* a = nullptr;
  shk_error error{};
  ASSERT_EQ(shk_asset_open(bytes_.data(), bytes_.size(), &a, &error), SHK_OK) << error.message;
  ASSERT_EQ(shk_asset_render_part_count(a), 2u);
  std::uint32_t next = 0;
  for (std::uint32_t p = 0; p < 2; ++p) {
    shk_render_part part{};
    ASSERT_EQ(shk_asset_render_part(a, p, &part, &error), SHK_OK) << error.message;
    EXPECT_EQ(part.first_vertex, next);
    EXPECT_EQ(part.vertex_count, mesh_.parts[p].vertex_count);
    EXPECT_EQ(part.triangle_count, mesh_.parts[p].triangle_count);
    EXPECT_EQ(part.source_index, static_cast<std::int32_t>(p));
    next += part.vertex_count;
    char name[64];
    const std::size_t length = shk_asset_render_part_name(a, p, name, sizeof name);
    EXPECT_EQ(std::string(name, length), mesh_.parts[p].name);
  }
  shk_render_part untouched{7, 7, 7, 7, 7};
  EXPECT_EQ(shk_asset_render_part(a, 2, &untouched, &error), SHK_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(error.message).find("out of range"), std::string::npos) << error.message;
  EXPECT_EQ(untouched.first_vertex, 7u);
  EXPECT_EQ(shk_asset_render_part_name(a, 2, nullptr, 0), 0u);
  shk_asset_destroy(a);
}

TEST_F(RenderParts, TheBakerCliNamesThemAndValidateListsThem) {
  const std::string out = path("parts.shk").string(), log = path("log.txt").string();
  const std::string bake = std::string(SHELLIK_BAKE_EXE) + " " + glb_.string() + " -o " + out + " 2> " + log;
  ASSERT_EQ(std::system(bake.c_str()), 0);
  auto read = [](const std::string& file) {
    std::ifstream in(file);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  };
  const std::string said = read(log);
  EXPECT_NE(said.find("2 render parts"), std::string::npos) << said;
  EXPECT_NE(said.find("'" + mesh_.parts[1].name + "' " + std::to_string(mesh_.parts[1].vertex_count) + " vertices"),
            std::string::npos)
      << said;
  const std::string validate = std::string(SHELLIK_BAKE_EXE) + " --validate " + out + " > " + log;
  ASSERT_EQ(std::system(validate.c_str()), 0);
  const std::string listed = read(log);
  EXPECT_NE(listed.find("render parts (2)"), std::string::npos) << listed;
}

}  // namespace
}  // namespace shellik

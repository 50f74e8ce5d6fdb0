// Bake → load → solve → upsample, end to end (issue 3).
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "bar_and_helix.h"
#include "shellik/asset.h"
#include "shellik/baker/bake.h"
#include "shellik/baker/import.h"
#include "shellik/baker/import_skinned.h"
#include "shellik/content/deformers.h"
#include "shellik/content/selection.h"
#include "shellik/content/shapes.h"
#include "shellik/frame_job.h"
#include "shellik/instance.h"
#include "quadruped_feet.h"
#include "reproduce.h"
#include "skinned_bar.h"
#include "test_files.h"
#include "test_meshes.h"

namespace shellik {
namespace {

using testing::feet_description;

using testing::RenderError;

class BakeRealData : public ::testing::TestWithParam<const char*> {};

TEST_P(BakeRealData, ReproducesEveryExampleThroughTheHierarchy) {
  const std::string path = testing::pose_set_file(GetParam());
  if (path.empty()) GTEST_SKIP() << "shared data poses/" << GetParam() << " not found";
  PoseSet render;
  ASSERT_TRUE(baker::import_pose_set_gltf(path, &render).ok());
  const baker::BakeDescription description = feet_description(render, {500, 150});
  std::vector<std::byte> bytes;
  baker::BakeReport report;
  const Status s = baker::bake(render, {}, description, &bytes, &report);
  ASSERT_TRUE(s.ok()) << s.message();
  Asset asset;
  const Status o = Asset::open(bytes, &asset);
  ASSERT_TRUE(o.ok()) << o.message();
  ASSERT_EQ(asset.level_count(), 2u);
  for (std::uint32_t level = 0; level < asset.level_count(); ++level) {
    double worst_mean = 0, worst_max = 0;
    for (std::size_t i = 0; i < render.examples.size(); ++i) {
      const RenderError e = testing::reproduce_example(asset, render.examples, level, i);
      worst_mean = std::max(worst_mean, e.mean);
      worst_max = std::max(worst_max, e.max);
      EXPECT_LT(e.max, 0.005) << GetParam() << " level " << level << " example " << i;
    }
    std::printf("[ reproduce ] %s level %u (%d vertices): mean %.6f%%, max %.6f%% of the bbox diagonal (worst example)\n",
                GetParam(), level, asset.level(level).model.vertex_count(), 100 * worst_mean, 100 * worst_max);
  }
}

// The asset's render parts are the primitives, in order: part p holds exactly
// the vertices and triangles of pieces[p] (each primitive as its own mesh), so
// an engine splits every output back per primitive with them.
void expect_parts_are(const Asset& asset, const std::vector<const PoseSet*>& pieces) {
  ASSERT_EQ(asset.render_part_count(), pieces.size());
  std::uint32_t first_vertex = 0, first_triangle = 0;
  for (std::uint32_t p = 0; p < asset.render_part_count(); ++p) {
    const RenderPartView part = asset.render_part(p);
    const PoseSet& piece = *pieces[p];
    EXPECT_EQ(part.source_index, static_cast<std::int32_t>(p));
    EXPECT_FALSE(part.name.empty());
    EXPECT_EQ(part.first_vertex, first_vertex);
    ASSERT_EQ(part.vertex_count, piece.rest.size()) << "part " << p;
    EXPECT_EQ(part.first_triangle, first_triangle);
    ASSERT_EQ(part.triangle_count, piece.triangles.size()) << "part " << p;
    for (std::uint32_t v = 0; v < part.vertex_count; ++v) {
      const Float4& r = asset.render_rest()[part.first_vertex + v];
      ASSERT_LT((Vec3(r.x, r.y, r.z) - piece.rest[v]).norm(), 1e-5 * asset.bbox_diagonal()) << "part " << p << " vertex " << v;
    }
    for (std::uint32_t t = 0; t < part.triangle_count; ++t)
      for (int c = 0; c < 3; ++c)
        ASSERT_EQ(asset.render_triangles()[3 * (part.first_triangle + t) + static_cast<std::uint32_t>(c)],
                  part.first_vertex + static_cast<std::uint32_t>(piece.triangles[t][static_cast<std::size_t>(c)]))
            << "part " << p << " triangle " << t;
    first_vertex += part.vertex_count;
    first_triangle += part.triangle_count;
  }
}

// A mesh with two primitives (one per material, as game meshes come):
// MorphStressTest's 24 + 1,504 vertices share eight morph targets. Both are
// baked, in file order, and every target is reproduced at α = e_i (issue 16).
TEST(BakeMorphTargets, EveryPrimitiveOfTheMeshIsBakedAndEachTargetReproduced) {
  const std::string path = testing::shared_data_file("morph/MorphStressTest.gltf");
  if (path.empty()) GTEST_SKIP() << "shared data morph/MorphStressTest.gltf not found";
  PoseSet render;
  std::vector<std::string> notes;
  ASSERT_TRUE(baker::import_pose_set_gltf(path, &render, &notes).ok());
  ASSERT_EQ(render.rest.size(), 1528u);
  ASSERT_EQ(render.examples.size(), 8u);
  ASSERT_FALSE(notes.empty());
  EXPECT_NE(notes[0].find("2 primitives (24 + 1504 vertices"), std::string::npos) << notes[0];
  std::vector<std::byte> bytes;
  const Status s = baker::bake(render, {}, baker::BakeDescription{}, &bytes);
  ASSERT_TRUE(s.ok()) << s.message();
  Asset asset;
  ASSERT_TRUE(Asset::open(bytes, &asset).ok());
  ASSERT_EQ(asset.render_vertex_count(), 1528u);
  PoseSet first, second;  // each primitive alone
  ASSERT_TRUE(baker::import_pose_set_gltf(path, baker::GltfSelection{"", {0}}, &first, nullptr).ok());
  ASSERT_TRUE(baker::import_pose_set_gltf(path, baker::GltfSelection{"", {1}}, &second, nullptr).ok());
  expect_parts_are(asset, {&first, &second});
  for (std::uint32_t level = 0; level < asset.level_count(); ++level)
    for (std::size_t i = 0; i < render.examples.size(); ++i) {
      const RenderError e = testing::reproduce_example(asset, render.examples, level, i);
      EXPECT_LT(e.max, 1e-3) << "level " << level << " target " << i;
    }
}

// The same on a mesh of the project's own: the bar and the helix (beside it)
// as two primitives of one mesh sharing three morph targets
// (tests/support/bar_and_helix.h).
TEST(BakeMorphTargets, BothGeneratedPrimitivesAreBakedAndEachTargetReproduced) {
  const testing::BarAndHelix made = testing::bar_and_helix_glb();
  const PoseSet& bar = made.bar;
  const PoseSet& helix = made.helix;
  constexpr std::size_t kTargets = 3;
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("shellik_two_primitives_" + std::to_string(::getpid()) + ".glb");
  testing::write_bytes(path, made.glb.data(), made.glb.size());
  PoseSet render;
  std::vector<std::string> notes;
  const Status imported = baker::import_pose_set_gltf(path.string(), &render, &notes);
  std::filesystem::remove(path);
  ASSERT_TRUE(imported.ok()) << imported.message();
  const std::size_t n = bar.rest.size() + helix.rest.size();
  ASSERT_EQ(render.rest.size(), n);
  ASSERT_EQ(render.examples.size(), kTargets);
  EXPECT_EQ(render.names, (std::vector<std::string>{"first", "second", "third"}));
  ASSERT_FALSE(notes.empty());
  const std::string counts =
      "(" + std::to_string(bar.rest.size()) + " + " + std::to_string(helix.rest.size()) + " vertices";
  EXPECT_NE(notes[0].find(counts), std::string::npos) << notes[0];
  std::vector<std::byte> bytes;
  const Status s = baker::bake(render, {}, baker::BakeDescription{}, &bytes);
  ASSERT_TRUE(s.ok()) << s.message();
  Asset asset;
  ASSERT_TRUE(Asset::open(bytes, &asset).ok());
  ASSERT_EQ(asset.render_vertex_count(), n);
  expect_parts_are(asset, {&bar, &helix});
  for (std::uint32_t level = 0; level < asset.level_count(); ++level)
    for (std::size_t i = 0; i < render.examples.size(); ++i) {
      const RenderError e = testing::reproduce_example(asset, render.examples, level, i);
      EXPECT_LT(e.max, 1e-3) << "level " << level << " target " << i;
    }
}

// A skinned clip baked as examples (every sixth frame of the skinned bar's
// Bend, tests/support/skinned_bar.h, through the skinned importer), with
// three vertices as handles (two opposite ones of the bottom ring, one of the
// top ring: three points fix the rigid motion, two would leave the turn about
// the line through them): each sampled frame is reproduced through the
// hierarchy from its handles.
TEST(BakeSkinned, SampledFramesOfAGeneratedClipAreReproducedThroughTheHierarchy) {
  const std::vector<unsigned char> file = testing::skinned_bar_glb();
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("shellik_skinned_bar_" + std::to_string(::getpid()) + ".glb");
  testing::write_bytes(path, file.data(), file.size());
  baker::SkinnedImportOptions options;
  options.samples = {{"Bend", {}, 6, 24.0}};
  PoseSet render;
  const Status imported = baker::import_pose_set_skinned(path.string(), options, &render);
  std::filesystem::remove(path);
  ASSERT_TRUE(imported.ok()) << imported.message();
  ASSERT_EQ(render.examples.size(), 5u);  // frames 0, 6, ..., 24
  baker::BakeDescription description;
  description.levels = {150};
  constexpr std::int32_t kSegments = 12;
  const std::pair<const char*, std::int32_t> handles[3] = {
      {"bottom_a", 0}, {"bottom_b", kSegments / 2}, {"top", testing::kSkinnedBarVertices - kSegments}};
  for (const auto& [name, vertex] : handles) {
    baker::HandleSpec h;
    h.name = name;
    h.vertices = {vertex};
    description.handles.push_back(h);
  }
  std::vector<std::byte> bytes;
  const Status s = baker::bake(render, {}, description, &bytes);
  ASSERT_TRUE(s.ok()) << s.message();
  Asset asset;
  ASSERT_TRUE(Asset::open(bytes, &asset).ok());
  for (std::uint32_t level = 0; level < asset.level_count(); ++level)
    for (std::size_t i = 0; i < render.examples.size(); ++i) {
      const RenderError e = testing::reproduce_example(asset, render.examples, level, i);
      EXPECT_LT(e.max, 0.005) << "level " << level << " " << render.names[i];
    }
}

INSTANTIATE_TEST_SUITE_P(Sumner, BakeRealData,
                         ::testing::Values("sumner_lion_poses.glb", "sumner_cat_poses.glb", "sumner_horse_poses.glb",
                                           "sumner_elephant_poses.glb"));
// The project's own pose sets (the build's content/creature.glb and gallop.glb): no shared data.
INSTANTIATE_TEST_SUITE_P(OwnContent, BakeRealData, ::testing::ValuesIn(testing::kOwnPoseSets),
                         testing::own_pose_set_name);

}  // namespace
}  // namespace shellik

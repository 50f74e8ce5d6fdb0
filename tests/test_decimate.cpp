// Multi-pose decimation: the coarse mesh is a valid shell in every pose, keeps
// its handles, is deterministic, and reaches the requested size.
#include <gtest/gtest.h>

#include <chrono>
#include <iostream>

#include "shellik/baker/decimate.h"
#include "shellik/baker/import.h"
#include "shellik/content/selection.h"
#include "shellik/content/shapes.h"
#include "shellik/features.h"
#include "shellik/shell_model.h"
#include "shellik/topology.h"
#include "test_meshes.h"

namespace shellik {
namespace {

// Smallest triangle area of a pose relative to its mean: > 0 means no triangle collapsed.
double smallest_relative_area(std::span<const Vec3> x, std::span<const Triangle> tris) {
  double smallest = 1e300, mean = 0.0;
  for (const Triangle& t : tris) {
    const double a = triangle_area(x[static_cast<std::size_t>(t[0])], x[static_cast<std::size_t>(t[1])], x[static_cast<std::size_t>(t[2])]);
    smallest = std::min(smallest, a);
    mean += a / static_cast<double>(tris.size());
  }
  return smallest / mean;
}

void expect_valid_coarse_shell(const baker::DecimatedMesh& coarse, const char* what) {
  MeshTopology topo;
  const Status s = MeshTopology::build(static_cast<std::int32_t>(coarse.fine_vertex.size()), coarse.poses.triangles, &topo);
  ASSERT_TRUE(s.ok()) << what << ": " << s.message();
  EXPECT_EQ(topo.boundary_edge_count(), 0) << what;
  const auto v = static_cast<std::int64_t>(coarse.fine_vertex.size());
  EXPECT_EQ(v - static_cast<std::int64_t>(topo.edges().size()) + static_cast<std::int64_t>(coarse.poses.triangles.size()), 2) << what;
  ShellModel model;
  const Status m = ShellModel::build(coarse.poses, &model);
  ASSERT_TRUE(m.ok()) << what << ": " << m.message();
  EXPECT_GT(smallest_relative_area(coarse.poses.rest, coarse.poses.triangles), 1e-4) << what;
  for (std::size_t i = 0; i < coarse.poses.examples.size(); ++i)
    EXPECT_GT(smallest_relative_area(coarse.poses.examples[i], coarse.poses.triangles), 1e-4) << what << " example " << i;
}

// A quadruped to the default levels (500 and 150 vertices), its feet locked.
void expect_decimates_keeping_feet(const PoseSet& poses, const char* what) {
  const auto feet = content::lowest_vertex_per_quadrant(poses.rest, Vec3::UnitY(), Vec3::UnitZ());
  for (std::int32_t target : {500, 150}) {
    baker::DecimateOptions options;
    options.target_vertices = target;
    options.locked = feet;
    baker::DecimatedMesh coarse;
    const auto start = std::chrono::steady_clock::now();
    ASSERT_TRUE(baker::decimate(poses, options, &coarse).ok());
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    std::cout << what << " " << poses.rest.size() << " -> " << coarse.fine_vertex.size() << " vertices in " << ms
              << " ms; pose errors";
    for (double e : coarse.pose_error) std::cout << " " << e;
    std::cout << "\n";
    EXPECT_EQ(static_cast<std::int32_t>(coarse.fine_vertex.size()), target);
    for (std::int32_t f : feet) EXPECT_GE(coarse.coarse_of_fine[static_cast<std::size_t>(f)], 0) << "foot " << f;
    expect_valid_coarse_shell(coarse, what);
    EXPECT_EQ(coarse.pose_error.size(), poses.examples.size() + 1);
  }
}

// The project's creature as the build writes it (about 4,400 vertices, six
// examples), so that it runs without the shared data.
TEST(Decimate, CreatureToFiveHundredAndOneFiftyKeepsFeetAndValidity) {
  const std::string path = testing::pose_set_file(testing::kCreaturePoseSet);
  PoseSet creature;
  ASSERT_TRUE(baker::import_pose_set_gltf(path, &creature).ok()) << path;
  expect_decimates_keeping_feet(creature, "creature");
}

TEST(Decimate, IsDeterministicAndKeepsFineVertexPositions) {
  const PoseSet bar = content::make_bar_pose_set();
  baker::DecimateOptions options;
  options.target_vertices = 150;
  baker::DecimatedMesh a, b;
  ASSERT_TRUE(baker::decimate(bar, options, &a).ok());
  ASSERT_TRUE(baker::decimate(bar, options, &b).ok());
  EXPECT_EQ(a.fine_vertex, b.fine_vertex);
  EXPECT_EQ(a.poses.triangles, b.poses.triangles);
  for (std::size_t c = 0; c < a.fine_vertex.size(); ++c)
    EXPECT_EQ(a.poses.rest[c], bar.rest[static_cast<std::size_t>(a.fine_vertex[c])]);
  expect_valid_coarse_shell(a, "bar");
}

TEST(Decimate, StopsAtABoundaryItMustKeep) {
  // An open square grid: every vertex on the outline is pinned.
  PoseSet grid;
  const int n = 8;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) grid.rest.push_back(Vec3(i, j, 0.1 * ((i * 7 + j * 3) % 5)));
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const int a = j * n + i, b = a + 1, c = a + n, d = c + 1;
      grid.triangles.push_back({a, b, d});
      grid.triangles.push_back({a, d, c});
    }
  baker::DecimateOptions options;
  options.target_vertices = 4;
  baker::DecimatedMesh coarse;
  ASSERT_TRUE(baker::decimate(grid, options, &coarse).ok());
  for (int i = 0; i < n; ++i) {
    EXPECT_GE(coarse.coarse_of_fine[static_cast<std::size_t>(i)], 0);
    EXPECT_GE(coarse.coarse_of_fine[static_cast<std::size_t>((n - 1) * n + i)], 0);
  }
  EXPECT_GE(coarse.fine_vertex.size(), static_cast<std::size_t>(4 * (n - 1)));
  MeshTopology topo;
  EXPECT_TRUE(MeshTopology::build(static_cast<std::int32_t>(coarse.fine_vertex.size()), coarse.poses.triangles, &topo).ok());
}

TEST(Decimate, RejectsBadInput) {
  const PoseSet bar = content::make_bar();
  baker::DecimatedMesh coarse;
  baker::DecimateOptions options;
  const std::vector<std::int32_t> bad = {3, 100000};
  options.locked = bad;
  EXPECT_EQ(baker::decimate(bar, options, &coarse).code(), ErrorCode::kIndexOutOfRange);
  options = {};
  options.target_vertices = 2;
  EXPECT_EQ(baker::decimate(bar, options, &coarse).code(), ErrorCode::kInvalidArgument);
  PoseSet broken = bar;
  broken.triangles.push_back(broken.triangles[0]);
  EXPECT_EQ(baker::decimate(broken, {}, &coarse).code(), ErrorCode::kNonManifoldEdge);
}

}  // namespace
}  // namespace shellik

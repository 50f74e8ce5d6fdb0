// Mesh validation: each broken input gives its own error code, never a crash.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "shellik/shell_model.h"
#include "shellik/topology.h"
#include "test_meshes.h"

namespace shellik {
namespace {

// Two triangles sharing edge (1, 2): a square in the plane.
std::vector<Triangle> square() { return {{0, 1, 2}, {3, 2, 1}}; }

TEST(Topology, BuildsStencilsWithTheDesignOrientation) {
  MeshTopology topo;
  ASSERT_TRUE(MeshTopology::build(4, square(), &topo).ok());
  EXPECT_EQ(topo.edges().size(), 5u);
  EXPECT_EQ(topo.boundary_edge_count(), 4);
  int interior = 0;
  for (const EdgeStencil& e : topo.edges()) {
    if (!e.interior()) continue;
    ++interior;
    // (p0, p1, p2) is triangle 0 and (p3, p2, p1) is triangle 1.
    EXPECT_EQ(e.p0, 0);
    EXPECT_EQ(e.p1, 1);
    EXPECT_EQ(e.p2, 2);
    EXPECT_EQ(e.p3, 3);
  }
  EXPECT_EQ(interior, 1);
}

TEST(Topology, ClosedSphereHasNoBoundaryAndEulerCharacteristicTwo) {
  const PoseSet sphere = testing::icosphere(3);
  MeshTopology topo;
  ASSERT_TRUE(MeshTopology::build(static_cast<std::int32_t>(sphere.rest.size()), sphere.triangles, &topo).ok());
  EXPECT_EQ(topo.boundary_edge_count(), 0);
  const auto v = static_cast<std::int64_t>(sphere.rest.size());
  const auto e = static_cast<std::int64_t>(topo.edges().size());
  const auto f = static_cast<std::int64_t>(sphere.triangles.size());
  EXPECT_EQ(v - e + f, 2);
}

void expect_error(std::int32_t n, const std::vector<Triangle>& tris, ErrorCode code,
                  const std::string& fragment) {
  MeshTopology topo;
  const Status s = MeshTopology::build(n, tris, &topo);
  EXPECT_EQ(s.code(), code) << s.message();
  EXPECT_NE(std::string(s.message()).find(fragment), std::string::npos) << s.message();
}

TEST(Topology, RejectsEachKindOfBrokenMesh) {
  expect_error(4, {}, ErrorCode::kEmptyMesh, "0 triangles");
  expect_error(4, {{0, 1, 2}, {3, 2, 7}}, ErrorCode::kIndexOutOfRange, "vertex 7");
  expect_error(4, {{0, 1, 2}, {3, 2, -1}}, ErrorCode::kIndexOutOfRange, "vertex -1");
  expect_error(4, {{0, 1, 2}, {3, 3, 1}}, ErrorCode::kDegenerateTriangle, "triangle 1");
  // Three triangles on edge (1, 2).
  expect_error(5, {{0, 1, 2}, {3, 2, 1}, {4, 2, 1}}, ErrorCode::kNonManifoldEdge, "edge (1, 2)");
  // Second triangle traverses 1 -> 2 as well.
  expect_error(4, {{0, 1, 2}, {3, 1, 2}}, ErrorCode::kInconsistentOrientation, "1 -> 2");
  expect_error(5, square(), ErrorCode::kIsolatedVertex, "vertex 4");
  // Two triangles touching at vertex 0 only (bow-tie).
  expect_error(5, {{0, 1, 2}, {0, 3, 4}}, ErrorCode::kNonManifoldVertex, "vertex 0");
}

TEST(ShellModel, RejectsBadPosesAndOptions) {
  PoseSet mesh = testing::icosphere(1);
  ShellModel model;
  ASSERT_TRUE(ShellModel::build(mesh, &model).ok());

  PoseSet short_example = mesh;
  short_example.examples.push_back(std::vector<Vec3>(mesh.rest.begin(), mesh.rest.end() - 1));
  Status s = ShellModel::build(short_example, &model);
  EXPECT_EQ(s.code(), ErrorCode::kConnectivityMismatch) << s.message();
  EXPECT_NE(std::string(s.message()).find("example 0"), std::string::npos);

  PoseSet nan_example = mesh;
  nan_example.examples.push_back(mesh.rest);
  nan_example.examples[0][17].y() = std::numeric_limits<double>::quiet_NaN();
  s = ShellModel::build(nan_example, &model);
  EXPECT_EQ(s.code(), ErrorCode::kNonFiniteInput);
  EXPECT_NE(std::string(s.message()).find("vertex 17"), std::string::npos) << s.message();

  PoseSet inf_rest = mesh;
  inf_rest.rest[3].x() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(ShellModel::build(inf_rest, &model).code(), ErrorCode::kNonFiniteInput);

  PoseSet flat = mesh;
  const Triangle t = flat.triangles[5];
  flat.rest[static_cast<std::size_t>(t[2])] = 0.5 * (flat.rest[static_cast<std::size_t>(t[0])] + flat.rest[static_cast<std::size_t>(t[1])]);
  s = ShellModel::build(flat, &model);
  EXPECT_EQ(s.code(), ErrorCode::kDegenerateTriangle) << s.message();

  ShellModelDesc desc;
  desc.rest = mesh.rest;
  desc.triangles = mesh.triangles;
  std::vector<double> stiffness(mesh.rest.size(), 1.0);
  stiffness[2] = -1.0;
  desc.vertex_stiffness = stiffness;
  EXPECT_EQ(ShellModel::build(desc, &model).code(), ErrorCode::kInvalidArgument);
  desc.vertex_stiffness = {};
  desc.bend_drop_margin = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ShellModel::build(desc, &model).code(), ErrorCode::kInvalidArgument);
}

TEST(ShellModel, DropsHingesThatFoldByNearlyPi) {
  // A square folded almost flat onto itself in the example: the hinge changes
  // by ~pi, so the ±pi rule removes its bending term.
  PoseSet mesh;
  mesh.rest = {{0.5, -1, 0}, {0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}};
  mesh.triangles = square();
  const double fold = std::numbers::pi - 0.1;
  mesh.examples.push_back({{0.5, -1, 0}, {0, 0, 0}, {1, 0, 0},
                           {0.5, std::cos(fold), std::sin(fold)}});
  ShellModel model;
  ASSERT_TRUE(ShellModel::build(mesh, &model, 0.3).ok());
  EXPECT_EQ(model.dropped_bend_count(), 1);
  EXPECT_TRUE(model.bend_edges().empty());
  ASSERT_TRUE(ShellModel::build(mesh, &model, 0.05).ok());
  EXPECT_EQ(model.dropped_bend_count(), 0);
  ASSERT_EQ(model.bend_edges().size(), 1u);
  EXPECT_NEAR(std::abs(model.angle_delta(0)[0]), fold, 1e-12);
}

}  // namespace
}  // namespace shellik

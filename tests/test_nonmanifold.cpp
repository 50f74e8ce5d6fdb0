// Meshes that are not closed manifolds in one piece (issue 16, items 2–3): the
// baker splits non-manifold edges and vertices into a manifold shell
// (manifold_shell.h), ties the copies and glues free parts with glue edges
// (glue.h), and the runtime solves with them as length terms.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <cstring>
#include <set>

#include "nonmanifold_meshes.h"
#include "reproduce.h"
#include "shell_checks.h"
#include "shellik/asset.h"
#include "shellik/asset_schema.h"
#include "shellik/baker/bake.h"
#include "shellik/baker/glue.h"
#include "shellik/baker/manifold_shell.h"
#include "shellik/baker/weld.h"
#include "shellik/frame_job.h"
#include "shellik/instance.h"
#include "shellik/rigid_fit.h"
#include "shellik/shell_model.h"
#include "asset_patch.h"
#include "test_files.h"

namespace shellik {
namespace {

using testing::BadMeshCase;

baker::BakeDescription two_handles(const BadMeshCase& c, std::vector<std::int32_t> levels) {
  baker::BakeDescription d;
  d.levels = std::move(levels);
  for (std::size_t h = 0; h < c.handles.size(); ++h) {
    baker::HandleSpec spec;
    spec.name = "h" + std::to_string(h);
    spec.vertices = {c.handles[h]};
    d.handles.push_back(spec);
  }
  return d;
}

// The pieces of a triangle list (union-find over the triangles' vertices).
std::int32_t pieces_of(std::size_t vertex_count, const std::vector<Triangle>& triangles) {
  baker::GlueResult glue;
  const std::vector<std::int32_t> groups = [&] {
    std::vector<std::int32_t> g(vertex_count);
    for (std::size_t v = 0; v < vertex_count; ++v) g[v] = static_cast<std::int32_t>(v);
    return g;
  }();
  std::vector<Vec3> rest(vertex_count, Vec3::Zero());
  for (std::size_t v = 0; v < vertex_count; ++v) rest[v] = Vec3(static_cast<double>(v), 0, 0);
  EXPECT_TRUE(baker::build_glue(rest, triangles, groups, {}, {}, &glue).ok());
  return glue.components;
}

TEST(ManifoldShell, EachBadCaseBecomesAManifoldWithItsPiecesAndCopiesInPlace) {
  for (const BadMeshCase& c : testing::bad_mesh_cases()) {
    SCOPED_TRACE(c.name);
    baker::WeldedMesh welded;
    ASSERT_TRUE(baker::weld_bit_identical(c.poses, &welded).ok());
    MeshTopology before;
    const bool was_manifold = MeshTopology::build(static_cast<std::int32_t>(welded.shell.rest.size()),
                                                  welded.shell.triangles, &before).ok();
    EXPECT_EQ(was_manifold, c.expected_cut_edges == 0 && c.name.find("vertex") == std::string::npos);
    const std::size_t welded_count = welded.shell.rest.size();
    std::vector<std::int32_t> source;
    baker::ManifoldReport report;
    ASSERT_TRUE(baker::make_manifold(c.poses, &welded, &source, &report).ok());
    EXPECT_EQ(report.cut_edges, c.expected_cut_edges);
    MeshTopology after;
    EXPECT_TRUE(MeshTopology::build(static_cast<std::int32_t>(welded.shell.rest.size()), welded.shell.triangles, &after).ok());
    EXPECT_EQ(pieces_of(welded.shell.rest.size(), welded.shell.triangles), c.expected_components);
    // Only copies were added; each sits where its source does, in every pose.
    ASSERT_EQ(source.size(), welded.shell.rest.size());
    EXPECT_EQ(static_cast<std::int32_t>(welded.shell.rest.size() - welded_count), report.added_vertices);
    EXPECT_EQ(report.added_vertices > 0, report.split_vertices > 0);
    for (std::size_t v = 0; v < source.size(); ++v) {
      ASSERT_LT(static_cast<std::size_t>(source[v]), welded_count);
      if (v < welded_count) {
        EXPECT_EQ(source[v], static_cast<std::int32_t>(v));
      }
      EXPECT_EQ(welded.shell.rest[v], welded.shell.rest[static_cast<std::size_t>(source[v])]);
      for (const auto& example : welded.shell.examples) EXPECT_EQ(example[v], example[static_cast<std::size_t>(source[v])]);
    }
    // Every render vertex still names a shell vertex at its own position.
    for (std::size_t r = 0; r < c.poses.rest.size(); ++r)
      EXPECT_EQ(welded.shell.rest[welded.render_to_shell[r]], c.poses.rest[r]);
    // The triangles are the same ones, corners renumbered to copies of themselves.
    ASSERT_EQ(welded.shell.triangles.size(), c.poses.triangles.size());
    for (std::size_t t = 0; t < c.poses.triangles.size(); ++t)
      for (int k = 0; k < 3; ++k)
        EXPECT_EQ(source[static_cast<std::size_t>(welded.shell.triangles[t][static_cast<std::size_t>(k)])],
                  c.poses.triangles[t][static_cast<std::size_t>(k)]);
  }
}

TEST(ManifoldShell, AManifoldMeshComesBackUnchanged) {
  const BadMeshCase hole = testing::bad_mesh_cases()[4];
  ASSERT_EQ(hole.name, "a box with a hole");
  baker::WeldedMesh welded;
  ASSERT_TRUE(baker::weld_bit_identical(hole.poses, &welded).ok());
  const baker::WeldedMesh before = welded;
  std::vector<std::int32_t> source;
  baker::ManifoldReport report;
  ASSERT_TRUE(baker::make_manifold(hole.poses, &welded, &source, &report).ok());
  EXPECT_EQ(report.added_vertices, 0);
  EXPECT_EQ(report.passes, 1);
  EXPECT_EQ(welded.shell.triangles, before.shell.triangles);
  EXPECT_EQ(welded.shell.rest, before.shell.rest);
  EXPECT_EQ(welded.render_to_shell, before.render_to_shell);
  EXPECT_EQ(welded.shell_to_render, before.shell_to_render);
}

// The fin's pairing: the box's two faces along the line stay one hinge (the
// box keeps its bending there), the fin is cut off.
TEST(ManifoldShell, AtAFinTheBodyKeepsItsHingeAndTheFinIsCut) {
  const BadMeshCase fin = testing::bad_mesh_cases()[2];
  ASSERT_EQ(fin.name, "a box with a fin");
  baker::WeldedMesh welded;
  ASSERT_TRUE(baker::weld_bit_identical(fin.poses, &welded).ok());
  std::vector<std::int32_t> source;
  ASSERT_TRUE(baker::make_manifold(fin.poses, &welded, &source, nullptr).ok());
  MeshTopology topology;
  ASSERT_TRUE(MeshTopology::build(static_cast<std::int32_t>(welded.shell.rest.size()), welded.shell.triangles, &topology).ok());
  // The box's top-face edges on the fin's line are interior; the fin's copies of them are boundary.
  std::int32_t box_hinges = 0, fin_borders = 0;
  for (const EdgeStencil& e : topology.edges()) {
    const Vec3 a = welded.shell.rest[static_cast<std::size_t>(e.p1)], b = welded.shell.rest[static_cast<std::size_t>(e.p2)];
    const bool on_line = std::abs(a.x() - 0.3) < 1e-9 && std::abs(b.x() - 0.3) < 1e-9 && std::abs(a.z() - 0.4) < 1e-9 &&
                         std::abs(b.z() - 0.4) < 1e-9;
    if (!on_line) continue;
    const Vec3 opposite = welded.shell.rest[static_cast<std::size_t>(e.p0)];
    if (e.interior() && std::abs(opposite.z() - 0.4) < 1e-9) ++box_hinges;
    if (!e.interior() && opposite.z() > 0.4) ++fin_borders;
  }
  EXPECT_EQ(box_hinges, 4);
  EXPECT_EQ(fin_borders, 4);
}

TEST(Glue, FreePartsAreGluedToTheHeldBodyAndHeldOnesAreLeftAlone) {
  const BadMeshCase two = testing::bad_mesh_cases()[0];  // two boxes sharing an edge: split into two pieces
  baker::WeldedMesh welded;
  ASSERT_TRUE(baker::weld_bit_identical(two.poses, &welded).ok());
  std::vector<std::int32_t> source;
  ASSERT_TRUE(baker::make_manifold(two.poses, &welded, &source, nullptr).ok());
  const PoseSet& shell = welded.shell;
  // Without copy groups (each vertex its own): the second box is a free part.
  std::vector<std::int32_t> alone(shell.rest.size());
  for (std::size_t v = 0; v < alone.size(); ++v) alone[v] = static_cast<std::int32_t>(v);
  const std::int32_t in_first = welded.render_to_shell[static_cast<std::size_t>(two.handles[0])];
  const std::int32_t in_second = welded.render_to_shell[static_cast<std::size_t>(two.handles[1])];
  baker::GlueResult glue;
  ASSERT_TRUE(baker::build_glue(shell.rest, shell.triangles, alone, std::vector<std::int32_t>{in_first}, {}, &glue).ok());
  EXPECT_EQ(glue.components, 2);
  EXPECT_EQ(glue.glued_parts, 1);
  EXPECT_EQ(glue.copy_edges, 0);
  EXPECT_GE(glue.edges.size(), 9u);  // at least three anchors at three partners
  EXPECT_LE(glue.edges.size(), 24u);
  std::set<std::int32_t> anchors;
  for (const VertexPair& e : glue.edges) {
    EXPECT_LT(e[0], e[1]);
    EXPECT_GT((shell.rest[static_cast<std::size_t>(e[0])] - shell.rest[static_cast<std::size_t>(e[1])]).norm(), 1e-9);
  }
  // Both held: nothing to glue.
  ASSERT_TRUE(baker::build_glue(shell.rest, shell.triangles, alone, std::vector<std::int32_t>{in_first, in_second}, {}, &glue).ok());
  EXPECT_EQ(glue.glued_parts, 0);
  EXPECT_TRUE(glue.edges.empty());
  // With the copy groups the split's copies tie the boxes: no part glue needed.
  ASSERT_TRUE(baker::build_glue(shell.rest, shell.triangles, source, std::vector<std::int32_t>{in_first}, {}, &glue).ok());
  EXPECT_EQ(glue.glued_parts, 0);
  EXPECT_GT(glue.copy_edges, 0);
  EXPECT_EQ(static_cast<std::size_t>(glue.copy_edges), glue.edges.size());
  // Deterministic.
  baker::GlueResult again;
  ASSERT_TRUE(baker::build_glue(shell.rest, shell.triangles, source, std::vector<std::int32_t>{in_first}, {}, &again).ok());
  EXPECT_EQ(again.edges, glue.edges);
}

TEST(GlueEdges, TheTopologyRefusesBadOnesAndKeepsThemAfterTheMeshEdges) {
  // Two separate triangles.
  const std::vector<Triangle> triangles = {{0, 1, 2}, {3, 4, 5}};
  MeshTopology topology;
  const std::vector<VertexPair> glue = {{5, 0}, {1, 4}};
  ASSERT_TRUE(MeshTopology::build(6, triangles, glue, &topology).ok());
  EXPECT_EQ(topology.mesh_edge_count(), 6);
  EXPECT_EQ(topology.glue_edge_count(), 2);
  ASSERT_EQ(topology.edges().size(), 8u);
  EXPECT_EQ(topology.glue_edges()[0].p1, 0);
  EXPECT_EQ(topology.glue_edges()[0].p2, 5);
  EXPECT_EQ(topology.glue_edges()[0].p0, kNoVertex);
  EXPECT_FALSE(topology.glue_edges()[1].interior());
  EXPECT_EQ(topology.boundary_edge_count(), 6);
  for (const std::vector<VertexPair>& bad : {std::vector<VertexPair>{{0, 6}}, std::vector<VertexPair>{{-1, 2}},
                                             std::vector<VertexPair>{{3, 3}}, std::vector<VertexPair>{{1, 0}},
                                             std::vector<VertexPair>{{0, 4}, {4, 0}}}) {
    const Status s = MeshTopology::build(6, triangles, bad, &topology);
    EXPECT_FALSE(s.ok());
    EXPECT_NE(std::string(s.message()).find("glue edge"), std::string::npos) << s.message();
  }
}

// The glue edges' length terms: the Jacobian against central differences,
// and zero energy at every example (their example lengths are blended too).
TEST(GlueEdges, TheirTermsHaveExactDerivativesAndVanishAtEveryExample) {
  const BadMeshCase two = testing::bad_mesh_cases()[0];
  baker::WeldedMesh welded;
  ASSERT_TRUE(baker::weld_bit_identical(two.poses, &welded).ok());
  std::vector<std::int32_t> source;
  ASSERT_TRUE(baker::make_manifold(two.poses, &welded, &source, nullptr).ok());
  baker::GlueResult glue;
  ASSERT_TRUE(baker::build_glue(welded.shell.rest, welded.shell.triangles, source, {}, {}, &glue).ok());
  ASSERT_FALSE(glue.edges.empty());
  ShellModelDesc desc;
  desc.rest = welded.shell.rest;
  desc.triangles = welded.shell.triangles;
  desc.examples = welded.shell.examples;
  desc.glue_edges = glue.edges;
  desc.glue_stiffness = 2.0;
  ShellModel model;
  ASSERT_TRUE(ShellModel::build(desc, &model).ok());
  EXPECT_EQ(model.edge_count(), model.topology().mesh_edge_count() + static_cast<std::int32_t>(glue.edges.size()));
  EXPECT_EQ(model.glue_edges().size(), glue.edges.size());
  // A glue edge's weight is glue_stiffness / L².
  const auto first_glue = static_cast<std::size_t>(model.topology().mesh_edge_count());
  EXPECT_NEAR(model.stretch_weight()[first_glue] * model.rest_length()[first_glue] * model.rest_length()[first_glue], 2.0, 1e-12);
  std::vector<Vec3> x = welded.shell.examples[1];
  for (std::size_t v = 0; v < x.size(); ++v) {
    const double t = static_cast<double>(v);
    x[v] += 0.01 * Vec3(std::sin(3.0 * t), std::cos(5.0 * t), std::sin(7.0 * t));
  }
  testing::expect_jacobian_matches_finite_differences(model, x, {0.2, 0.5, 0.3}, 1.0, 1.0, {}, 1e-6, 1e-4);
  // Every edge, glue included, at its interpolated length in each example.
  for (int i = 0; i < 3; ++i) {
    std::vector<double> alpha(3, 0.0);
    alpha[static_cast<std::size_t>(i)] = 1.0;
    EXPECT_DOUBLE_EQ(testing::fraction_of_edges_at_interpolated_length(model, welded.shell.examples[static_cast<std::size_t>(i)], alpha, 1e-9), 1.0);
  }
  // The tables round trip keeps them.
  ShellModel copy;
  ASSERT_TRUE(ShellModel::build_from_tables(model.tables(), &copy).ok());
  EXPECT_EQ(copy.edge_count(), model.edge_count());
  EXPECT_EQ(copy.topology().glue_edge_count(), model.topology().glue_edge_count());
}

// Item 3: each generated case bakes, says what it did, and reproduces its
// examples at every level within 0.5% of the diagonal (through the binding
// and the detail, from a coarse level too).
TEST(NonManifoldBake, EachCaseBakesReportsItsRepairAndReproducesItsExamples) {
  for (const BadMeshCase& c : testing::bad_mesh_cases()) {
    SCOPED_TRACE(c.name);
    std::vector<std::byte> bytes;
    baker::BakeReport report;
    const auto n = static_cast<std::int32_t>(c.poses.rest.size());
    const Status s = baker::bake(c.poses, {}, two_handles(c, {100000, n / 2}), &bytes, &report);
    ASSERT_TRUE(s.ok()) << s.message();
    EXPECT_EQ(report.shell_repair.cut_edges, c.expected_cut_edges);
    EXPECT_EQ(report.shell_repair.components, c.expected_components);
    const bool split = report.shell_repair.added_vertices > 0;
    EXPECT_EQ(split, c.expected_cut_edges > 0 || c.name.find("vertex") != std::string::npos);
    EXPECT_EQ(report.shell_repair.path.find("split") != std::string::npos, split);
    if (!split) {
      EXPECT_EQ(report.shell_repair.path, "as given");
    }
    Asset asset;
    const Status opened = Asset::open(bytes, &asset);
    ASSERT_TRUE(opened.ok()) << opened.message();
    ASSERT_EQ(asset.level_count(), 2u);
    for (std::uint32_t level = 0; level < asset.level_count(); ++level) {
      EXPECT_EQ(asset.level(level).model.topology().glue_edge_count(), report.levels[level].glue_edges);
      if (split) {
        EXPECT_GT(report.levels[level].glue_edges, 0) << "level " << level;
      }
      double worst = 0;
      for (std::size_t i = 0; i < c.poses.examples.size(); ++i) {
        const testing::RenderError e = testing::reproduce_example(asset, c.poses.examples, level, i);
        worst = std::max(worst, e.max);
        EXPECT_LT(e.max, 0.005) << "level " << level << " example " << i;
      }
      std::printf("[ reproduce ] %s, level %u (%d vertices, %d glue edges): max %.5f%% of the diagonal\n", c.name.c_str(),
                  level, asset.level(level).model.vertex_count(), report.levels[level].glue_edges, 100 * worst);
    }
  }
}

// The fast CPU upsampler (the default) against the reference on every case:
// the normals' triangles name bound copies (bake_output.cpp), so the fast
// path, which reads corner positions from the render mesh, sees the same
// faces as the reference.
TEST(NonManifoldBake, TheFastUpsamplerMatchesTheReferenceOnEveryCase) {
  for (const BadMeshCase& c : testing::bad_mesh_cases()) {
    SCOPED_TRACE(c.name);
    std::vector<std::byte> bytes;
    ASSERT_TRUE(baker::bake(c.poses, {}, two_handles(c, {static_cast<std::int32_t>(c.poses.rest.size() / 2)}), &bytes, nullptr).ok());
    Asset asset;
    ASSERT_TRUE(Asset::open(bytes, &asset).ok());
    std::vector<HandleTarget> targets = testing::handle_targets_at(asset, c.poses.examples[1]);
    targets[1].point += Vec3(0.02, 0.05, 0.0);
    std::vector<std::vector<Float3>> positions(2, std::vector<Float3>(asset.render_vertex_count()));
    std::vector<std::vector<Float3>> normals = positions;
    for (int k = 0; k < 2; ++k) {
      InstanceConfig config;
      config.upsampler = k == 0 ? CpuUpsampler::kFast : CpuUpsampler::kReference;
      std::unique_ptr<Instance> instance;
      ASSERT_TRUE(Instance::create(asset, config, &instance).ok());
      FrameJob job;
      job.instance = instance.get();
      job.settings = SolveSettings{};
      job.targets = targets;
      job.positions = positions[static_cast<std::size_t>(k)];
      job.normals = normals[static_cast<std::size_t>(k)];
      ASSERT_TRUE(job.run().ok()) << job.result.status.message();
    }
    double position = 0, angle = 0;
    for (std::size_t r = 0; r < asset.render_vertex_count(); ++r) {
      const Vec3 a(positions[0][r].x, positions[0][r].y, positions[0][r].z), b(positions[1][r].x, positions[1][r].y, positions[1][r].z);
      position = std::max(position, (a - b).norm() / asset.bbox_diagonal());
      const Vec3 na(normals[0][r].x, normals[0][r].y, normals[0][r].z), nb(normals[1][r].x, normals[1][r].y, normals[1][r].z);
      angle = std::max(angle, std::acos(std::clamp(na.normalized().dot(nb.normalized()), -1.0, 1.0)) * 180.0 / M_PI);
    }
    EXPECT_LE(position, 1e-5);
    EXPECT_LE(angle, 0.25);
  }
}

// Without its glue the split shell falls apart under a pull: the glue is what
// keeps a cut shut (the test above would pass for a mesh that never moves).
TEST(NonManifoldBake, TheGlueKeepsACutShutWhenAHandlePulls) {
  const BadMeshCase two = testing::bad_mesh_cases()[1];  // two boxes sharing a vertex
  ASSERT_EQ(two.name, "two boxes sharing a vertex");
  std::vector<std::byte> bytes;
  ASSERT_TRUE(baker::bake(two.poses, {}, two_handles(two, {100000}), &bytes, nullptr).ok());
  Asset asset;
  ASSERT_TRUE(Asset::open(bytes, &asset).ok());
  InstanceConfig config;
  std::unique_ptr<Instance> instance;
  ASSERT_TRUE(Instance::create(asset, config, &instance).ok());
  // Pull the second box's handle away by a fifth of the diagonal.
  std::vector<HandleTarget> targets = testing::handle_targets_at(asset, two.poses.rest);
  targets[1].point += Vec3(0.2, 0.1, -0.1) * asset.bbox_diagonal();
  std::vector<Float3> positions(asset.render_vertex_count()), normals(asset.render_vertex_count());
  FrameJob job;
  job.instance = instance.get();
  job.settings = SolveSettings{};
  job.targets = targets;
  job.positions = positions;
  job.normals = normals;
  ASSERT_TRUE(job.run().ok()) << job.result.status.message();
  // The shared corner's copies: every shell vertex at the corner's rest position.
  const Vec3 corner(0.4, 0.4, 0.4);
  std::vector<Vec3> copies;
  const AssetLevel& level = asset.level(0);
  const std::span<const Vec3> x = instance->coarse_positions();
  for (std::int32_t j = 0; j < level.model.vertex_count(); ++j)
    if ((level.model.rest_positions()[static_cast<std::size_t>(j)] - corner).norm() < 1e-9) copies.push_back(x[static_cast<std::size_t>(j)]);
  ASSERT_EQ(copies.size(), 2u);
  const double gap = (copies[0] - copies[1]).norm() / asset.bbox_diagonal();
  std::printf("[ glue ] the shared corner's copies are %.4f%% of the diagonal apart under the pull\n", 100 * gap);
  EXPECT_LT(gap, 0.005);  // 1.3% with glue as stiff as the skin (glue_stiffness 1), 0.25% at the default 10
}

TEST(NonManifoldBake, ACorruptGlueSectionIsRefusedAtOpen) {
  const BadMeshCase fin = testing::bad_mesh_cases()[2];
  std::vector<std::byte> bytes;
  ASSERT_TRUE(baker::bake(fin.poses, {}, two_handles(fin, {100000}), &bytes, nullptr).ok());
  Asset asset;
  ASSERT_TRUE(Asset::open(bytes, &asset).ok());
  const std::uint32_t glue = asset::level_section(0, asset::kLevelGlueEdges);
  for (const auto& [offset, value] : std::vector<std::pair<std::size_t, std::int32_t>>{{0, -1}, {0, 1 << 20}, {4, 0}}) {
    // Out of range, far out of range, or a vertex joined to itself (the first entry's vertex written into its second slot).
    std::vector<std::byte> bad;
    if (offset == 4) {
      asset::Container c;
      ASSERT_TRUE(asset::Container::open(bytes, &c).ok());
      std::int32_t first;
      std::memcpy(&first, c.find(glue).bytes.data(), 4);
      bad = testing::patched_section(bytes, glue, 4, first);
    } else {
      bad = testing::patched_section(bytes, glue, offset, value);
    }
    Asset broken;
    const Status s = Asset::open(bad, &broken);
    EXPECT_EQ(s.code(), ErrorCode::kCorruptAsset) << s.message();
    EXPECT_NE(std::string(s.message()).find("glue edge"), std::string::npos) << s.message();
  }
}

// A many-part character (issue 16, item 3): the creature with two eyes inside
// its head and a hat above it, three separate pieces without handles. Through
// three cycles of the gallop, example-driven from the four paws, the pieces
// stay with the head (as close to their true place as the head is to its
// own) and do not drift from cycle to cycle.
TEST(PartedCharacter, ThePartsFollowTheBodyThroughAGallopWithoutDrift) {
  const testing::PartedCreature c = testing::parted_creature();
  baker::BakeDescription d;
  for (int f = 0; f < 4; ++f) {
    baker::HandleSpec h;
    h.name = "foot" + std::to_string(f);
    h.vertices = {c.feet[static_cast<std::size_t>(f)]};
    d.handles.push_back(h);
  }
  d.levels = {300};
  std::vector<std::byte> bytes;
  baker::BakeReport report;
  const Status s = baker::bake(c.poses, {}, d, &bytes, &report);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(report.shell_repair.path, "glued");
  EXPECT_EQ(report.shell_repair.components, 4);
  EXPECT_EQ(report.shell_repair.glued_parts, 3);
  ASSERT_EQ(report.render_parts.size(), 3u);
  Asset asset;
  ASSERT_TRUE(Asset::open(bytes, &asset).ok());
  for (std::size_t i = 0; i < c.poses.examples.size(); ++i)
    EXPECT_LT(testing::reproduce_example(asset, c.poses.examples, 0, i).max, 0.005) << "example " << i;

  // Measured on the head as solved (its rigid motion from rest), so that what
  // is checked is the pieces following the body, not the body's own fidelity.
  // Without glue (glue_stiffness 1e-6) the worst frame was 0.83%: the
  // placement anchor alone pulls them only towards the examples' blend.
  {
    const double anchor = SolveSettings{}.placement_anchor;
    std::unique_ptr<Instance> instance;
    ASSERT_TRUE(Instance::create(asset, InstanceConfig{}, &instance).ok());
    const std::size_t nr = asset.render_vertex_count(), nb = static_cast<std::size_t>(c.body_vertices);
    std::vector<Float3> positions(nr), normals(nr);
    const double diagonal = asset.bbox_diagonal();
    const std::size_t frames = c.gallop.size();
    std::vector<double> part_error(3, 0.0), head_error(3, 0.0), relative_error(3, 0.0);
    double worst_part = 0, worst_head = 0, worst_relative = 0;
    std::vector<Vec3> head_rest;
    for (const std::int32_t v : c.head) head_rest.push_back(c.poses.rest[static_cast<std::size_t>(v)]);
    for (std::size_t cycle = 0; cycle < 3; ++cycle)
      for (std::size_t f = 0; f < frames; ++f) {
        const std::vector<Vec3>& truth = c.gallop[f];
        const std::vector<HandleTarget> targets = testing::handle_targets_at(asset, truth);
        FrameJob job;
        job.instance = instance.get();
        job.settings = frame_settings(2);
        job.settings.placement_anchor = anchor;
        job.targets = targets;
        job.positions = positions;
        job.normals = normals;
        ASSERT_TRUE(job.run().ok()) << job.result.status.message();
        double part = 0, head = 0, relative = 0;
        std::vector<Vec3> head_now;
        for (const std::int32_t v : c.head) {
          const Float3& p = positions[static_cast<std::size_t>(v)];
          head_now.emplace_back(p.x, p.y, p.z);
          head += (head_now.back() - truth[static_cast<std::size_t>(v)]).norm();
        }
        // Where the pieces belong on the head as it was solved: its rigid motion from rest.
        const Eigen::Isometry3d on_head = best_rigid_motion(head_rest, head_now);
        for (std::size_t v = nb; v < nr; ++v) {
          const Vec3 got(positions[v].x, positions[v].y, positions[v].z);
          part += (got - truth[v]).norm();
          relative += (got - on_head * c.poses.rest[v]).norm();
        }
        part /= static_cast<double>(nr - nb) * diagonal;
        relative /= static_cast<double>(nr - nb) * diagonal;
        head /= static_cast<double>(c.head.size()) * diagonal;
        part_error[cycle] += part / static_cast<double>(frames);
        head_error[cycle] += head / static_cast<double>(frames);
        relative_error[cycle] += relative / static_cast<double>(frames);
        worst_part = std::max(worst_part, part);
        worst_head = std::max(worst_head, head);
        worst_relative = std::max(worst_relative, relative);
      }
    std::printf("[ parts ] anchor %g: mean error per cycle, parts on the solved head %.3f%% %.3f%% %.3f%% (worst frame "
                "%.3f%%); against the truth, parts %.3f%% %.3f%% %.3f%%, head %.3f%% %.3f%% %.3f%% (worst %.3f%%, %.3f%%) "
                "of the diagonal\n",
                anchor, 100 * relative_error[0], 100 * relative_error[1], 100 * relative_error[2], 100 * worst_relative,
                100 * part_error[0], 100 * part_error[1], 100 * part_error[2], 100 * head_error[0], 100 * head_error[1],
                100 * head_error[2], 100 * worst_part, 100 * worst_head);
    // They sit on the head as solved, within 0.5% of the diagonal in every frame ...
    EXPECT_LT(worst_relative, 0.005);
    // ... no farther from their truth than the head from its own, plus 1% ...
    EXPECT_LT(worst_part, worst_head + 0.01);
    // ... and do not drift: the third cycle is as good as the first.
    EXPECT_LT(relative_error[2], relative_error[0] + 0.001);
    EXPECT_LT(part_error[2], part_error[0] + 0.001);
  }
}

}  // namespace
}  // namespace shellik

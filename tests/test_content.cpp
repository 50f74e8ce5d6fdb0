// The project's own content: closed, outward-oriented test shapes and the
// bend / twist / stretch pose generators.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <set>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "shellik/content/deformers.h"
#include "shellik/content/selection.h"
#include "shellik/content/shapes.h"
#include "shellik/topology.h"

namespace shellik::content {
namespace {

constexpr double kPi = std::numbers::pi;

// Signed volume by the divergence theorem: positive iff the closed surface's
// triangles face outward.
double signed_volume(std::span<const Vec3> p, std::span<const Triangle> tris) {
  double v = 0.0;
  for (const Triangle& t : tris) v += p[t[0]].dot(p[t[1]].cross(p[t[2]]));
  return v / 6.0;
}

double polygon_area(double radius, int segments) {
  return 0.5 * segments * radius * radius * std::sin(2.0 * kPi / segments);
}

// Smallest interior angle (radians) over all triangles.
double min_angle(std::span<const Vec3> p, std::span<const Triangle> tris) {
  double best = kPi;
  for (const Triangle& t : tris) {
    for (int k = 0; k < 3; ++k) {
      const Vec3 a = p[t[(k + 1) % 3]] - p[t[k]];
      const Vec3 b = p[t[(k + 2) % 3]] - p[t[k]];
      best = std::min(best, std::atan2(a.cross(b).norm(), a.dot(b)));
    }
  }
  return best;
}

void expect_closed_manifold(const PoseSet& set, const char* what) {
  MeshTopology topo;
  const Status s = MeshTopology::build(static_cast<std::int32_t>(set.rest.size()), set.triangles, &topo);
  ASSERT_TRUE(s.ok()) << what << ": " << to_string(s.code()) << " " << s.message();
  EXPECT_EQ(topo.boundary_edge_count(), 0) << what;
  // Closed genus-0 surface: V - E + F = 2 and every edge has two faces.
  EXPECT_EQ(2 * topo.edges().size(), 3 * set.triangles.size()) << what;
  EXPECT_EQ(static_cast<std::int64_t>(set.rest.size()) - static_cast<std::int64_t>(topo.edges().size()) +
                static_cast<std::int64_t>(set.triangles.size()),
            2)
      << what;
}

Vec3 ring_centroid(const std::vector<Vec3>& p, int ring, int segments) {
  Vec3 c = Vec3::Zero();
  for (int j = 0; j < segments; ++j) c += p[ring * segments + j];
  return c / segments;
}

double angle_between(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// ---------------------------------------------------------------- shapes

TEST(Bar, CountsAndLayout) {
  const BarParams params;
  const PoseSet bar = make_bar(params);
  ASSERT_EQ(bar.rest.size(), 33u * 12u);
  // Sides 2 * segments * (rings - 1), each cap segments - 2 (no centre vertex).
  EXPECT_EQ(bar.triangles.size(), 2u * 12u * 32u + 2u * 10u);
  EXPECT_TRUE(bar.examples.empty());
  for (int k = 0; k < params.rings; ++k) {
    for (int j = 0; j < params.segments; ++j) {
      const Vec3& p = bar.rest[k * params.segments + j];
      EXPECT_NEAR(p.z(), params.length * k / (params.rings - 1), 1e-12);
      EXPECT_NEAR(std::hypot(p.x(), p.y()), params.radius, 1e-12);
    }
  }
  EXPECT_NEAR(bar.rest[0].x(), params.radius, 1e-12);  // segment 0 at +x
  EXPECT_NEAR(bar.rest[3].y(), params.radius, 1e-12);  // segment 3 at +y (counter-clockwise)
}

TEST(Bar, ClosedManifold) {
  expect_closed_manifold(make_bar(), "default bar");
  expect_closed_manifold(make_bar({.length = 1.0, .radius = 0.2, .segments = 3, .rings = 2}),
                         "minimal bar");
  expect_closed_manifold(make_bar({.length = 2.0, .radius = 0.3, .segments = 7, .rings = 5}),
                         "odd bar");
}

TEST(Bar, EveryTriangleFacesOutward) {
  const BarParams params;
  const PoseSet bar = make_bar(params);
  for (const Triangle& t : bar.triangles) {
    const Vec3& a = bar.rest[t[0]];
    const Vec3& b = bar.rest[t[1]];
    const Vec3& c = bar.rest[t[2]];
    const Vec3 n = (b - a).cross(c - a);
    ASSERT_GT(n.norm(), 1e-6) << "degenerate triangle";
    const Vec3 centre = (a + b + c) / 3.0;
    Vec3 outward(centre.x(), centre.y(), 0.0);  // side: radial
    if (a.z() == 0.0 && b.z() == 0.0 && c.z() == 0.0) outward = -Vec3::UnitZ();
    if (a.z() == params.length && b.z() == params.length && c.z() == params.length) {
      outward = Vec3::UnitZ();
    }
    EXPECT_GT(n.normalized().dot(outward.normalized()), 0.2)
        << "triangle " << t[0] << " " << t[1] << " " << t[2];
  }
}

TEST(Bar, VolumeIsPolygonAreaTimesLength) {
  const BarParams params;
  const PoseSet bar = make_bar(params);
  const double volume = signed_volume(bar.rest, bar.triangles);
  const double exact = polygon_area(params.radius, params.segments) * params.length;
  EXPECT_NEAR(volume, exact, 1e-9 * exact);
  const double cylinder = kPi * params.radius * params.radius * params.length;
  EXPECT_NEAR(volume, cylinder, 0.05 * cylinder);
}

TEST(Bar, CapTrianglesAreNotNeedles) {
  const PoseSet bar = make_bar();
  // A 12-gon's zig-zag strip has its smallest angle at 15 degrees; a fan has
  // the same, but nothing may be close to degenerate.
  EXPECT_GT(min_angle(bar.rest, bar.triangles), 10.0 * kPi / 180.0);
}

TEST(Bar, InvalidParametersGiveEmptySet) {
  EXPECT_TRUE(make_bar({.length = 1.0, .radius = 0.5, .segments = 2, .rings = 5}).rest.empty());
  EXPECT_TRUE(make_bar({.length = 1.0, .radius = 0.5, .segments = 8, .rings = 1}).rest.empty());
  EXPECT_TRUE(make_bar({.length = -1.0, .radius = 0.5, .segments = 8, .rings = 4}).rest.empty());
  EXPECT_TRUE(make_bar({.length = 1.0, .radius = NAN, .segments = 8, .rings = 4}).rest.empty());
}

TEST(Helix, Has612Vertices) {
  const PoseSet helix = make_helix();
  EXPECT_EQ(helix.rest.size(), 612u);
  EXPECT_EQ(helix.triangles.size(), 2u * 12u * 50u + 2u * 10u);
  EXPECT_TRUE(helix.examples.empty());
}

TEST(Helix, ClosedManifoldAndOutward) {
  const HelixParams params;
  const PoseSet helix = make_helix(params);
  expect_closed_manifold(helix, "helix");
  // Consistent orientation (checked by MeshTopology) plus a positive volume
  // means every triangle faces outward. The volume of the swept polygon is
  // its area times the centreline length, up to the chords' shortening.
  const double c = params.pitch / (2.0 * kPi);
  const double centreline =
      2.0 * kPi * params.turns * std::sqrt(params.helix_radius * params.helix_radius + c * c);
  const double expected = polygon_area(params.tube_radius, params.segments) * centreline;
  const double volume = signed_volume(helix.rest, helix.triangles);
  EXPECT_GT(volume, 0.0);
  EXPECT_NEAR(volume, expected, 0.02 * expected);
  EXPECT_GT(min_angle(helix.rest, helix.triangles), 10.0 * kPi / 180.0);
}

TEST(Helix, RingsLieOnTheTubeAndTurnsDoNotTouch) {
  const HelixParams params;
  const PoseSet helix = make_helix(params);
  const int rings = params.rings;
  const int segs = params.segments;
  const double c = params.pitch / (2.0 * kPi);
  const double u_end = 2.0 * kPi * params.turns;
  for (int k = 0; k < rings; ++k) {
    const double u = u_end * k / (rings - 1);
    const Vec3 centre(params.helix_radius * std::cos(u), params.helix_radius * std::sin(u), c * u);
    const Vec3 tangent =
        Vec3(-params.helix_radius * std::sin(u), params.helix_radius * std::cos(u), c).normalized();
    for (int j = 0; j < segs; ++j) {
      const Vec3 d = helix.rest[k * segs + j] - centre;
      EXPECT_NEAR(d.norm(), params.tube_radius, 1e-12);
      EXPECT_NEAR(d.dot(tangent), 0.0, 1e-12);  // the ring is a true cross-section
    }
  }
  // Vertices half a turn or more apart along the tube stay well apart: the
  // gap between neighbouring turns is pitch - 2 r.
  const int half_turn = static_cast<int>(std::ceil((rings - 1) / params.turns / 2.0));
  double closest = 1e9;
  for (int k1 = 0; k1 < rings; ++k1) {
    for (int k2 = k1 + half_turn; k2 < rings; ++k2) {
      for (int j1 = 0; j1 < segs; ++j1) {
        for (int j2 = 0; j2 < segs; ++j2) {
          closest = std::min(closest, (helix.rest[k1 * segs + j1] - helix.rest[k2 * segs + j2]).norm());
        }
      }
    }
  }
  EXPECT_GT(closest, 0.5 * (params.pitch - 2.0 * params.tube_radius));
}

TEST(Helix, SelfIntersectingParametersAreRejected) {
  HelixParams params;
  params.tube_radius = 0.7;  // more than half the pitch: turns would overlap
  EXPECT_TRUE(make_helix(params).rest.empty());
}

// ---------------------------------------------------------------- bend

class BarBend : public ::testing::Test {
 protected:
  BarParams params;
  PoseSet bar = make_bar(params);
  double spacing() const { return params.length / (params.rings - 1); }
  int seg() const { return params.segments; }
};

TEST_F(BarBend, BelowTheRangeIsUntouched) {
  const auto bent = bend(bar.rest, Vec3::Zero(), Vec3::UnitZ(), Vec3::UnitX(), kPi / 2, 1.0, 3.0);
  ASSERT_EQ(bent.size(), bar.rest.size());
  for (std::size_t i = 0; i < bar.rest.size(); ++i) {
    if (bar.rest[i].z() <= 1.0) {
      EXPECT_EQ(bent[i], bar.rest[i]) << i;
    }
  }
}

TEST_F(BarBend, NeutralFibreAndRingsKeepTheirLengths) {
  const double angle = kPi / 2;
  const double t_min = 1.0;
  const double t_max = 3.0;
  const double radius = (t_max - t_min) / angle;
  const auto bent = bend(bar.rest, Vec3::Zero(), Vec3::UnitZ(), Vec3::UnitX(), angle, t_min, t_max);
  const double h = spacing();
  // A chord of the arc is shorter than the arc by h^2 / (24 R^2): that is the
  // discretisation's whole error on the neutral fibre.
  const double chord_error = h * h / (24.0 * radius * radius);
  for (int k = 0; k + 1 < params.rings; ++k) {
    for (int j = 0; j < seg(); ++j) {
      const int a = k * seg() + j;
      const int b = (k + 1) * seg() + j;
      const double rest_len = (bar.rest[b] - bar.rest[a]).norm();
      const double bent_len = (bent[b] - bent[a]).norm();
      // Axial edge at bend-direction offset u is scaled by (R - u) / R inside
      // the arc (u = 0 is the neutral fibre); outside it is rigid.
      const double u = bar.rest[a].x();
      const double z_mid = 0.5 * (bar.rest[a].z() + bar.rest[b].z());
      const double expected = (z_mid > t_min && z_mid < t_max) ? rest_len * (radius - u) / radius
                                                               : rest_len;
      EXPECT_NEAR(bent_len, expected, 2.0 * chord_error * rest_len + 1e-12) << "edge " << a << "-" << b;
      if (std::abs(u) < 1e-12) {
        EXPECT_NEAR(bent_len / rest_len, 1.0, 2.0 * chord_error);
      }
    }
    // Each cross-section moves rigidly: ring edges keep their lengths exactly.
    for (int j = 0; j < seg(); ++j) {
      const int a = k * seg() + j;
      const int b = k * seg() + (j + 1) % seg();
      EXPECT_NEAR((bent[b] - bent[a]).norm(), (bar.rest[b] - bar.rest[a]).norm(), 1e-12);
    }
  }
}

TEST_F(BarBend, EndTangentTurnsByTheRequestedAngle) {
  const int last = params.rings - 1;
  for (const double angle : {kPi / 4, kPi / 2, kPi, -kPi / 3}) {
    const auto bent = bend(bar.rest, Vec3::Zero(), Vec3::UnitZ(), Vec3::UnitX(), angle, 1.0, 3.0);
    // The last two rings lie beyond t_max, where the bar is rigid: the line
    // through their centres is the end's axis.
    const Vec3 tangent = ring_centroid(bent, last, seg()) - ring_centroid(bent, last - 1, seg());
    EXPECT_NEAR(tangent.norm(), spacing(), 1e-12);
    EXPECT_NEAR(angle_between(Vec3::UnitZ(), tangent), std::abs(angle), 1e-9) << angle;
    EXPECT_NEAR(tangent.y(), 0.0, 1e-12);                                      // in the x-z plane
    if (std::abs(angle) < 3.0) {
      EXPECT_GT(tangent.x() * angle, 0.0) << "curls towards +bend_dir for positive angles";
    }
    // The end of the neutral fibre: arc end plus the rigid remainder.
    const double r = 2.0 / angle;
    const Vec3 arc_end(r * (1.0 - std::cos(angle)), 0.0, 1.0 + r * std::sin(angle));
    const Vec3 top = arc_end + 1.0 * Vec3(std::sin(angle), 0.0, std::cos(angle));
    EXPECT_LT((ring_centroid(bent, last, seg()) - top).norm(), 1e-9) << angle;
  }
}

TEST_F(BarBend, ContinuousAtTheRangeEnds) {
  // Sample the neutral fibre just inside and outside each end of the range:
  // neighbours stay neighbours (no jump), and stay 2e-6 apart (no kink in
  // the speed along the fibre).
  const std::vector<Vec3> pts = {Vec3(0, 0, 1.0 - 1e-6), Vec3(0, 0, 1.0 + 1e-6),
                                 Vec3(0, 0, 3.0 - 1e-6), Vec3(0, 0, 3.0 + 1e-6)};
  const auto b = bend(pts, Vec3::Zero(), Vec3::UnitZ(), Vec3::UnitX(), 1.0, 1.0, 3.0);
  EXPECT_NEAR((b[1] - b[0]).norm(), 2e-6, 1e-9);
  EXPECT_NEAR((b[3] - b[2]).norm(), 2e-6, 1e-9);
}

TEST_F(BarBend, DegenerateInputIsACopy) {
  const auto same = [&](const std::vector<Vec3>& p) {
    return std::equal(p.begin(), p.end(), bar.rest.begin(), bar.rest.end());
  };
  EXPECT_TRUE(same(bend(bar.rest, Vec3::Zero(), Vec3::Zero(), Vec3::UnitX(), 1.0, 1.0, 3.0)));
  EXPECT_TRUE(same(bend(bar.rest, Vec3::Zero(), Vec3::UnitZ(), Vec3::UnitZ(), 1.0, 1.0, 3.0)));
  EXPECT_TRUE(same(bend(bar.rest, Vec3::Zero(), Vec3::UnitZ(), Vec3::UnitX(), 1.0, 3.0, 1.0)));
  EXPECT_TRUE(same(bend(bar.rest, Vec3::Zero(), Vec3::UnitZ(), Vec3::UnitX(), 0.0, 1.0, 3.0)));
  EXPECT_TRUE(same(twist(bar.rest, Vec3::Zero(), Vec3::UnitZ(), NAN, 0.0, 4.0)));
  EXPECT_TRUE(same(stretch(bar.rest, Vec3::Zero(), Vec3::UnitZ(), -1.0, 0.0, 4.0)));
}

// ---------------------------------------------------------------- twist, stretch

TEST(Twist, PreservesAxisDistanceAndRotatesLinearly) {
  const BarParams params;
  const PoseSet bar = make_bar(params);
  const double angle = 2.0;
  const auto twisted = twist(bar.rest, Vec3::Zero(), Vec3(0, 0, 3.0), angle, 1.0, 3.0);
  for (std::size_t i = 0; i < bar.rest.size(); ++i) {
    const Vec3& p = bar.rest[i];
    const Vec3& q = twisted[i];
    EXPECT_NEAR(std::hypot(q.x(), q.y()), std::hypot(p.x(), p.y()), 1e-12);
    EXPECT_NEAR(q.z(), p.z(), 1e-12);
    const double expected = angle * std::clamp((p.z() - 1.0) / 2.0, 0.0, 1.0);
    const double turned = std::atan2(p.x() * q.y() - p.y() * q.x(), p.x() * q.x() + p.y() * q.y());
    EXPECT_NEAR(turned, expected, 1e-12) << "vertex " << i << " at z " << p.z();
  }
}

TEST(Twist, OffsetAxis) {
  // The axis passes through origin, not through (0, 0, 0).
  const std::vector<Vec3> pts = {Vec3(2, 0, 5), Vec3(1, 1, 5)};
  const auto q = twist(pts, Vec3(1, 0, 0), Vec3::UnitZ(), kPi / 2, 0.0, 5.0);
  EXPECT_LT((q[0] - Vec3(1, 1, 5)).norm(), 1e-12);
  EXPECT_LT((q[1] - Vec3(0, 0, 5)).norm(), 1e-12);
}

TEST(Stretch, ScalesTheRangeAndShiftsBeyond) {
  const PoseSet bar = make_bar();
  const auto s = stretch(bar.rest, Vec3::Zero(), Vec3::UnitZ(), 1.5, 1.0, 3.0);
  for (std::size_t i = 0; i < bar.rest.size(); ++i) {
    const Vec3& p = bar.rest[i];
    const double t = p.z();
    const double expected = t <= 1.0 ? t : (t >= 3.0 ? t + 1.0 : 1.0 + 1.5 * (t - 1.0));
    EXPECT_NEAR(s[i].z(), expected, 1e-12);
    EXPECT_EQ(s[i].x(), p.x());
    EXPECT_EQ(s[i].y(), p.y());
  }
}

// ---------------------------------------------------------------- pose sets

TEST(PoseSets, BarExamples) {
  const BarParams params;
  const PoseSet set = make_bar_pose_set(params);
  const std::vector<std::string> names = {"bend_90", "bend_180", "twist_90", "stretch_1.3"};
  EXPECT_EQ(set.names, names);
  ASSERT_EQ(set.examples.size(), names.size());
  const double rest_volume = signed_volume(set.rest, set.triangles);
  for (std::size_t e = 0; e < set.examples.size(); ++e) {
    ASSERT_EQ(set.examples[e].size(), set.rest.size());
    double moved = 0.0;
    for (std::size_t i = 0; i < set.rest.size(); ++i) {
      moved = std::max(moved, (set.examples[e][i] - set.rest[i]).norm());
    }
    EXPECT_GT(moved, 0.1) << set.names[e];
    // Bend and twist keep the volume (a bend's stretch and squash cancel
    // across the section); the stretch scales half the bar's length by 1.3.
    const double factor = set.names[e] == "stretch_1.3" ? 1.15 : 1.0;
    EXPECT_NEAR(signed_volume(set.examples[e], set.triangles), factor * rest_volume,
                0.01 * rest_volume)
        << set.names[e];
  }
  // bend_180 ends pointing down.
  const int last = params.rings - 1;
  const Vec3 tangent = ring_centroid(set.examples[1], last, params.segments) -
                       ring_centroid(set.examples[1], last - 1, params.segments);
  EXPECT_LT((tangent.normalized() + Vec3::UnitZ()).norm(), 1e-9);
}

TEST(PoseSets, HelixExamples) {
  const PoseSet set = make_helix_pose_set();
  const std::vector<std::string> names = {"stretch_1.3", "compress_0.7", "twist_90"};
  EXPECT_EQ(set.names, names);
  ASSERT_EQ(set.examples.size(), 3u);
  auto z_extent = [](const std::vector<Vec3>& p) {
    double lo = 1e9, hi = -1e9;
    for (const Vec3& v : p) {
      lo = std::min(lo, v.z());
      hi = std::max(hi, v.z());
    }
    return hi - lo;
  };
  const double rest_height = z_extent(set.rest);
  EXPECT_NEAR(z_extent(set.examples[0]), 1.3 * rest_height, 1e-9);
  EXPECT_NEAR(z_extent(set.examples[1]), 0.7 * rest_height, 1e-9);
  EXPECT_NEAR(z_extent(set.examples[2]), rest_height, 1e-9);
  for (const auto& pose : set.examples) {
    ASSERT_EQ(pose.size(), 612u);
    EXPECT_GT(signed_volume(pose, set.triangles), 0.0);
  }
}

// ---------------------------------------------------------------- selection

TEST(Selection, BarRingsAndCaps) {
  const BarParams params;
  const PoseSet bar = make_bar(params);
  const double h = params.length / (params.rings - 1);
  const auto bottom = vertices_with_axis_coord_below(bar.rest, Vec3::UnitZ(), 0.5 * h);
  ASSERT_EQ(bottom.size(), 12u);
  for (int j = 0; j < 12; ++j) EXPECT_EQ(bottom[j], j);
  const auto top = vertices_with_axis_coord_above(bar.rest, Vec3(0, 0, 2), params.length - 0.5 * h);
  ASSERT_EQ(top.size(), 12u);
  for (int j = 0; j < 12; ++j) EXPECT_EQ(top[j], 32 * 12 + j);
  EXPECT_NEAR(centroid(bar.rest, top).z(), params.length, 1e-12);
  EXPECT_TRUE(vertices_with_axis_coord_below(bar.rest, Vec3::Zero(), 10.0).empty());

  const auto plus_x = select_vertices(bar.rest, [](const Vec3& p) { return p.x() > 0.49; });
  EXPECT_EQ(plus_x.size(), 33u);  // segment 0 of every ring
  EXPECT_EQ(nearest_vertex(bar.rest, Vec3(0.0, 0.6, 4.1)), 32 * 12 + 3);
  EXPECT_EQ(nearest_vertex({}, Vec3::Zero()), kNoVertex);
}

TEST(Selection, LowestVertexPerQuadrantFindsFourFeet) {
  // A "table": four bar legs (y up) under a slab; the legs' soles are flat
  // rings at y = 0, the right-front leg slightly lower.
  std::vector<Vec3> pts;
  const PoseSet leg = make_bar({.length = 1.0, .radius = 0.1, .segments = 8, .rings = 5});
  const double xs[2] = {1.0, -1.0};   // +x is left when facing +z with y up
  const double zs[2] = {2.0, -2.0};   // front, back
  std::array<std::size_t, 4> leg_start{};
  for (int f = 0; f < 2; ++f) {
    for (int s = 0; s < 2; ++s) {
      leg_start[f * 2 + s] = pts.size();
      for (const Vec3& p : leg.rest) {
        const double drop = (f == 0 && s == 1) ? 0.001 : 0.0;
        pts.emplace_back(xs[s] + p.x(), p.z() - drop, zs[f] + p.y());
      }
    }
  }
  for (int i = 0; i < 200; ++i) pts.emplace_back(0.01 * i - 1.0, 1.2, 0.02 * i - 2.0);  // slab
  const auto feet = lowest_vertex_per_quadrant(pts, Vec3::UnitY(), Vec3::UnitZ());
  for (int q = 0; q < 4; ++q) {
    ASSERT_NE(feet[q], kNoVertex);
    const std::size_t v = static_cast<std::size_t>(feet[q]);
    EXPECT_GE(v, leg_start[q]) << "quadrant " << q;
    EXPECT_LT(v, leg_start[q] + leg.rest.size()) << "quadrant " << q;
    EXPECT_LT(v, leg_start[q] + 8) << "a sole (bottom ring) vertex";
  }
  EXPECT_EQ(lowest_vertex_per_quadrant(pts, Vec3::UnitY(), Vec3::UnitY())[0], kNoVertex);
}

}  // namespace
}  // namespace shellik::content

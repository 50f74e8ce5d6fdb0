#include "nonmanifold_meshes.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <Eigen/Geometry>

#include "shellik/content/creature.h"
#include "shellik/rigid_fit.h"

namespace shellik::testing {
namespace {

using Point = std::array<int, 3>;

// Triangles on an integer lattice (`unit` apart), one vertex per lattice
// point: pieces that touch share vertices, as a modeller's snapped mesh does.
class Lattice {
 public:
  explicit Lattice(double unit) : unit_(unit) {}

  std::int32_t vertex(const Point& p) {
    const auto [it, added] = index_.emplace(p, static_cast<std::int32_t>(mesh_.rest.size()));
    if (added) mesh_.rest.push_back(unit_ * Vec3(p[0], p[1], p[2]));
    return it->second;
  }
  // Two triangles, turned so that their normal faces `facing`.
  void quad(const Point& a, const Point& b, const Point& c, const Point& d, const Vec3& facing) {
    triangle(a, b, c, facing);
    triangle(a, c, d, facing);
  }
  void triangle(const Point& a, const Point& b, const Point& c, const Vec3& facing) {
    Triangle t = {vertex(a), vertex(b), vertex(c)};
    const Vec3 n = (at(t[1]) - at(t[0])).cross(at(t[2]) - at(t[0]));
    if (n.dot(facing) < 0) std::swap(t[1], t[2]);
    mesh_.triangles.push_back(t);
  }
  // The surface of the box [lo, hi] (lattice units), outward; `hole` skips the
  // top face's first cell.
  void box(const Point& lo, const Point& hi, bool hole = false) {
    for (int axis = 0; axis < 3; ++axis)
      for (int side = 0; side < 2; ++side) {
        const int b = (axis + 1) % 3, c = (axis + 2) % 3;
        Vec3 facing = Vec3::Zero();
        facing[axis] = side ? 1.0 : -1.0;
        for (int i = lo[static_cast<std::size_t>(b)]; i < hi[static_cast<std::size_t>(b)]; ++i)
          for (int j = lo[static_cast<std::size_t>(c)]; j < hi[static_cast<std::size_t>(c)]; ++j) {
            if (hole && axis == 2 && side == 1 && i == lo[static_cast<std::size_t>(b)] && j == lo[static_cast<std::size_t>(c)])
              continue;
            auto p = [&](int u, int v) {
              Point q{};
              q[static_cast<std::size_t>(axis)] = side ? hi[static_cast<std::size_t>(axis)] : lo[static_cast<std::size_t>(axis)];
              q[static_cast<std::size_t>(b)] = u;
              q[static_cast<std::size_t>(c)] = v;
              return q;
            };
            quad(p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1), facing);
          }
      }
  }
  // A one-sided sheet in the plane `axis` = value over [u0, u1] × [v0, v1] of
  // the two other axes (in order), facing +axis.
  void sheet(int axis, int value, int u0, int u1, int v0, int v1) {
    const int b = (axis + 1) % 3, c = (axis + 2) % 3;
    Vec3 facing = Vec3::Zero();
    facing[axis] = 1.0;
    for (int i = u0; i < u1; ++i)
      for (int j = v0; j < v1; ++j) {
        auto p = [&](int u, int v) {
          Point q{};
          q[static_cast<std::size_t>(axis)] = value;
          q[static_cast<std::size_t>(b)] = u;
          q[static_cast<std::size_t>(c)] = v;
          return q;
        };
        quad(p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1), facing);
      }
  }
  PoseSet& mesh() { return mesh_; }

 private:
  const Vec3& at(std::int32_t v) const { return mesh_.rest[static_cast<std::size_t>(v)]; }
  double unit_;
  std::map<Point, std::int32_t> index_;
  PoseSet mesh_;
};

BadMeshCase finish(std::string name, Lattice& lattice, std::int32_t cut_edges, std::int32_t components) {
  BadMeshCase c;
  c.name = std::move(name);
  c.poses = lattice.mesh();
  for (int i = 0; i < 3; ++i) c.poses.examples.push_back(deform(c.poses.rest, i));
  c.poses.names = {"bend", "twist", "taper"};
  // Handles at the two ends of the longest diagonal.
  auto score = [&](std::int32_t v) { const Vec3& p = c.poses.rest[static_cast<std::size_t>(v)]; return p.x() + 2 * p.y() + 3 * p.z(); };
  std::int32_t lo = 0, hi = 0;
  for (std::int32_t v = 0; v < static_cast<std::int32_t>(c.poses.rest.size()); ++v) {
    if (score(v) < score(lo)) lo = v;
    if (score(v) > score(hi)) hi = v;
  }
  c.handles = {lo, hi};
  c.expected_cut_edges = cut_edges;
  c.expected_components = components;
  return c;
}

// A closed UV sphere, outward.
void add_sphere(PoseSet* mesh, const Vec3& centre, double radius, int rings = 5, int segments = 8) {
  const auto base = static_cast<std::int32_t>(mesh->rest.size());
  mesh->rest.push_back(centre + Vec3(0, radius, 0));
  for (int k = 1; k < rings; ++k)
    for (int j = 0; j < segments; ++j) {
      const double polar = M_PI * k / rings, azimuth = 2 * M_PI * j / segments;
      mesh->rest.push_back(centre + radius * Vec3(std::sin(polar) * std::cos(azimuth), std::cos(polar),
                                                  std::sin(polar) * std::sin(azimuth)));
    }
  mesh->rest.push_back(centre - Vec3(0, radius, 0));
  const std::int32_t south = static_cast<std::int32_t>(mesh->rest.size()) - 1;
  auto ring = [&](int k, int j) { return base + 1 + (k - 1) * segments + (j % segments); };
  auto facing = [&](Triangle t) {
    const Vec3& a = mesh->rest[static_cast<std::size_t>(t[0])];
    const Vec3& b = mesh->rest[static_cast<std::size_t>(t[1])];
    const Vec3& c = mesh->rest[static_cast<std::size_t>(t[2])];
    if ((b - a).cross(c - a).dot((a + b + c) / 3 - centre) < 0) std::swap(t[1], t[2]);
    mesh->triangles.push_back(t);
  };
  for (int j = 0; j < segments; ++j) {
    facing({base, ring(1, j), ring(1, j + 1)});
    facing({south, ring(rings - 1, j), ring(rings - 1, j + 1)});
    for (int k = 1; k + 1 < rings; ++k) {
      facing({ring(k, j), ring(k + 1, j), ring(k + 1, j + 1)});
      facing({ring(k, j), ring(k + 1, j + 1), ring(k, j + 1)});
    }
  }
}

}  // namespace

std::vector<Vec3> deform(const std::vector<Vec3>& rest, int example) {
  Vec3 centre = Vec3::Zero();
  for (const Vec3& p : rest) centre += p;
  centre /= static_cast<double>(rest.size());
  std::vector<Vec3> out;
  for (const Vec3& p : rest) {
    const Vec3 q = p - centre;
    Vec3 r = q;
    if (example == 0) {
      r.z() += 0.8 * q.x() * q.x();  // bend
    } else if (example == 1) {
      r = Eigen::AngleAxisd(1.2 * q.x(), Vec3::UnitX()) * q;  // twist
    } else {
      const double s = 1.0 + 0.6 * q.x();  // taper
      r.y() *= s;
      r.z() *= s;
    }
    out.push_back(centre + r);
  }
  return out;
}

std::vector<BadMeshCase> bad_mesh_cases() {
  std::vector<BadMeshCase> cases;
  {
    Lattice l(0.1);
    l.box({0, 0, 0}, {4, 4, 4});
    l.box({4, 4, 0}, {8, 8, 4});
    cases.push_back(finish("two boxes sharing an edge", l, 4, 2));
  }
  {
    Lattice l(0.1);
    l.box({0, 0, 0}, {4, 4, 4});
    l.box({4, 4, 4}, {8, 8, 8});
    cases.push_back(finish("two boxes sharing a vertex", l, 0, 2));
  }
  {
    Lattice l(0.1);
    l.box({0, 0, 0}, {6, 4, 4});
    l.sheet(0, 3, 0, 4, 4, 7);  // plane x = 3, y in [0, 4], z in [4, 7]: a fin on the top face
    cases.push_back(finish("a box with a fin", l, 4, 2));
  }
  {
    Lattice l(0.1);
    l.sheet(2, 0, 0, 6, 0, 4);  // the floor z = 0
    l.sheet(0, 3, 0, 4, 0, 3);  // a wall x = 3 standing on it
    cases.push_back(finish("a T-junction", l, 4, 2));
  }
  {
    Lattice l(0.1);
    l.box({0, 0, 0}, {6, 4, 4}, /*hole=*/true);
    cases.push_back(finish("a box with a hole", l, 0, 1));
  }
  {
    Lattice l(0.1);
    l.box({0, 0, 0}, {6, 4, 4});
    // One triangle of the top face turned over: its three edges are wrongly oriented.
    PoseSet& m = l.mesh();
    for (Triangle& t : m.triangles) {
      const double z = m.rest[static_cast<std::size_t>(t[0])].z() + m.rest[static_cast<std::size_t>(t[1])].z() +
                       m.rest[static_cast<std::size_t>(t[2])].z();
      if (std::abs(z - 1.2) < 1e-9) {
        std::swap(t[1], t[2]);
        break;
      }
    }
    cases.push_back(finish("a box with one triangle flipped", l, 3, 2));
  }
  return cases;
}

PartedCreature parted_creature() {
  content::CreatureParams params;
  params.edge_length = 0.08;
  params.gallop_frames = 24;
  const content::Creature creature = content::make_creature(params);
  PartedCreature out;
  out.poses = creature.poses;
  out.gallop = creature.gallop;
  out.feet = creature.feet;
  out.body_vertices = static_cast<std::int32_t>(creature.poses.rest.size());
  const std::vector<Vec3>& rest = creature.poses.rest;
  // The head: the vertices near the nose (the creature faces +z).
  const auto nose = std::max_element(rest.begin(), rest.end(), [](const Vec3& a, const Vec3& b) { return a.z() < b.z(); });
  for (std::int32_t v = 0; v < out.body_vertices; ++v)
    if ((rest[static_cast<std::size_t>(v)] - *nose).norm() < 0.3) out.head.push_back(v);
  Eigen::AlignedBox3d head_box;
  Vec3 centre = Vec3::Zero();
  for (const std::int32_t v : out.head) head_box.extend(rest[static_cast<std::size_t>(v)]), centre += rest[static_cast<std::size_t>(v)];
  centre /= static_cast<double>(out.head.size());
  const double half_width = 0.5 * head_box.sizes().x();

  PoseSet parts;
  add_sphere(&parts, centre + Vec3(0.4 * half_width, 0.05 * half_width, 0), 0.15 * half_width);
  add_sphere(&parts, centre - Vec3(0.4 * half_width, -0.05 * half_width, 0), 0.15 * half_width);
  const auto eye_vertices = static_cast<std::uint32_t>(parts.rest.size());
  const auto eye_triangles = static_cast<std::uint32_t>(parts.triangles.size());
  {
    // A hat: a flat box just above the top of the head.
    Lattice hat(0.5 * half_width / 2);
    hat.box({-2, 0, -2}, {2, 1, 2});
    const Vec3 lift(centre.x(), head_box.max().y() + 0.02, centre.z());
    const auto base = static_cast<std::int32_t>(parts.rest.size());
    for (const Vec3& p : hat.mesh().rest) parts.rest.push_back(p + lift);
    for (const Triangle& t : hat.mesh().triangles) parts.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  }
  // Each piece's truth: the head's rigid motion, rest to pose.
  std::vector<Vec3> head_rest;
  for (const std::int32_t v : out.head) head_rest.push_back(rest[static_cast<std::size_t>(v)]);
  auto carry = [&](std::vector<Vec3>* pose) {
    std::vector<Vec3> head_pose;
    for (const std::int32_t v : out.head) head_pose.push_back((*pose)[static_cast<std::size_t>(v)]);
    const Eigen::Isometry3d motion = best_rigid_motion(head_rest, head_pose);
    for (const Vec3& p : parts.rest) pose->push_back(motion * p);
  };
  for (auto& example : out.poses.examples) carry(&example);
  for (auto& frame : out.gallop) carry(&frame);
  const auto body_triangles = static_cast<std::uint32_t>(out.poses.triangles.size());
  const auto nb = static_cast<std::uint32_t>(out.body_vertices);
  out.poses.rest.insert(out.poses.rest.end(), parts.rest.begin(), parts.rest.end());
  for (const Triangle& t : parts.triangles)
    out.poses.triangles.push_back({t[0] + out.body_vertices, t[1] + out.body_vertices, t[2] + out.body_vertices});
  const auto np = static_cast<std::uint32_t>(parts.rest.size()), tp = static_cast<std::uint32_t>(parts.triangles.size());
  out.poses.parts = {{"body", 0, nb, 0, body_triangles, -1},
                     {"eyes", nb, eye_vertices, body_triangles, eye_triangles, -1},
                     {"hat", nb + eye_vertices, np - eye_vertices, body_triangles + eye_triangles, tp - eye_triangles, -1}};
  return out;
}

}  // namespace shellik::testing

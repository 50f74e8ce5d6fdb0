#include "shellik/content/creature.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

#include <Eigen/Geometry>

#include "implicit_surface.h"
#include "shellik/content/selection.h"

namespace shellik::content {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// ---------------------------------------------------------------------------
// Shape: primitives, each attached to a bone of the internal rig.

enum Bone : int {
  kRoot = 0,
  kNeck,
  kHead,
  kTail1,
  kTail2,
  kTail3,
  kLegs,  // then upper, lower, foot for each leg in Creature::feet order
  kBoneCount = kLegs + 12,
};
constexpr int leg_bone(int leg, int segment) { return kLegs + 3 * leg + segment; }

struct Primitive {
  bool ellipsoid = false;
  Vec3 a, b;          // capsule axis, or (ellipsoid) centre and radii
  double ra = 0, rb = 0;
  int bone = kRoot;
};

// A capsule whose radius varies linearly along its axis (not an exact
// distance, but a smooth field with a gradient of about unit length).
double capsule_distance(const Primitive& c, const Vec3& p) {
  const Vec3 axis = c.b - c.a;
  const double t = std::clamp((p - c.a).dot(axis) / axis.squaredNorm(), 0.0, 1.0);
  return (p - (c.a + t * axis)).norm() - (c.ra + t * (c.rb - c.ra));
}

// The usual first-order distance estimate of an ellipsoid: k0 (k0 - 1) / k1
// with k0 = |q / r| and k1 = |q / r²|.
double ellipsoid_distance(const Primitive& e, const Vec3& p) {
  const Vec3 q = p - e.a;
  const double k0 = q.cwiseQuotient(e.b).norm();
  const double k1 = q.cwiseQuotient(e.b.cwiseProduct(e.b)).norm();
  if (!(k1 > 1e-12)) return -e.b.minCoeff();
  return k0 * (k0 - 1.0) / k1;
}

double distance(const Primitive& prim, const Vec3& p) {
  return prim.ellipsoid ? ellipsoid_distance(prim, p) : capsule_distance(prim, p);
}

// Polynomial smooth minimum: equal to min(a, b) when |a - b| >= k.
double smin(double a, double b, double k) {
  const double h = std::max(k - std::abs(a - b), 0.0) / k;
  return std::min(a, b) - 0.25 * k * h * h;
}
double smax(double a, double b, double k) { return -smin(-a, -b, k); }

struct Joint {
  int parent;
  Vec3 pivot;
};

struct Rig {
  std::vector<Primitive> primitives;
  std::array<Joint, kBoneCount> joints{};
  // Index ranges of the primitive groups that the field blends.
  int body_end = 0, head_end = 0, tail_end = 0;  // then 4 per leg
  double shoulder_height = 0;
};

Primitive capsule(Vec3 a, double ra, Vec3 b, double rb, int bone) {
  Primitive p;
  p.a = a;
  p.b = b;
  p.ra = ra;
  p.rb = rb;
  p.bone = bone;
  return p;
}
Primitive ellipsoid(Vec3 centre, Vec3 radii, int bone) {
  Primitive p;
  p.ellipsoid = true;
  p.a = centre;
  p.b = radii;
  p.bone = bone;
  return p;
}

Rig make_rig() {
  Rig rig;
  auto& P = rig.primitives;
  // Body.
  P.push_back(ellipsoid({0, 1.02, 0.0}, {0.28, 0.30, 0.78}, kRoot));
  P.push_back(ellipsoid({0, 1.02, 0.40}, {0.30, 0.36, 0.40}, kRoot));
  P.push_back(ellipsoid({0, 1.04, -0.50}, {0.28, 0.32, 0.36}, kRoot));
  rig.body_end = static_cast<int>(P.size());
  // Neck and head.
  P.push_back(capsule({0, 1.18, 0.62}, 0.19, {0, 1.55, 0.98}, 0.13, kNeck));
  P.push_back(ellipsoid({0, 1.66, 1.10}, {0.17, 0.17, 0.23}, kHead));
  P.push_back(capsule({0, 1.62, 1.22}, 0.11, {0, 1.56, 1.40}, 0.08, kHead));
  for (double side : {1.0, -1.0})
    P.push_back(capsule({0.09 * side, 1.76, 1.04}, 0.06, {0.12 * side, 1.88, 1.00}, 0.045, kHead));
  rig.head_end = static_cast<int>(P.size());
  // Tail.
  const Vec3 t0(0, 1.14, -0.82), t1(0, 1.02, -1.15), t2(0, 0.85, -1.42), t3(0, 0.66, -1.60);
  P.push_back(capsule(t0, 0.08, t1, 0.07, kTail1));
  P.push_back(capsule(t1, 0.07, t2, 0.065, kTail2));
  P.push_back(capsule(t2, 0.065, t3, 0.055, kTail3));
  rig.tail_end = static_cast<int>(P.size());
  // Legs: front-left, front-right, back-left, back-right (left = +x).
  const double xs[4] = {0.19, -0.19, 0.19, -0.19};
  for (int leg = 0; leg < 4; ++leg) {
    const double x = xs[leg];
    const bool front = leg < 2;
    Vec3 top, knee, ankle, toe_back, toe_front;
    double r_top, r_knee, r_ankle;
    if (front) {
      top = {x, 1.00, 0.50}, knee = {x, 0.58, 0.56}, ankle = {x, 0.20, 0.53};
      toe_back = {x, 0.05, 0.53}, toe_front = {x, 0.05, 0.62};
      r_top = 0.13, r_knee = 0.08, r_ankle = 0.06;
    } else {
      top = {x, 1.00, -0.52}, knee = {x, 0.60, -0.38}, ankle = {x, 0.30, -0.60};
      toe_back = {x, 0.05, -0.60}, toe_front = {x, 0.05, -0.51};
      r_top = 0.15, r_knee = 0.085, r_ankle = 0.06;
    }
    P.push_back(capsule(top, r_top, knee, r_knee + 0.005, leg_bone(leg, 0)));
    P.push_back(capsule(knee, r_knee, ankle, r_ankle, leg_bone(leg, 1)));
    P.push_back(capsule(ankle, r_ankle, {x, 0.08, 0.5 * (toe_back.z() + toe_front.z())}, 0.065, leg_bone(leg, 2)));
    P.push_back(capsule(toe_back, 0.1, toe_front, 0.1, leg_bone(leg, 2)));
    rig.joints[static_cast<std::size_t>(leg_bone(leg, 0))] = {kRoot, top};
    rig.joints[static_cast<std::size_t>(leg_bone(leg, 1))] = {leg_bone(leg, 0), knee};
    rig.joints[static_cast<std::size_t>(leg_bone(leg, 2))] = {leg_bone(leg, 1), ankle};
    rig.shoulder_height = top.y();
  }
  rig.joints[kRoot] = {-1, Vec3::Zero()};
  rig.joints[kNeck] = {kRoot, {0, 1.18, 0.62}};
  rig.joints[kHead] = {kNeck, {0, 1.55, 0.98}};
  rig.joints[kTail1] = {kRoot, t0};
  rig.joints[kTail2] = {kTail1, t1};
  rig.joints[kTail3] = {kTail2, t2};
  return rig;
}

double creature_field(const Rig& rig, const Vec3& p) {
  const auto& P = rig.primitives;
  auto d = [&](int i) { return distance(P[static_cast<std::size_t>(i)], p); };
  double body = smin(smin(d(0), d(1), 0.2), d(2), 0.2);
  double head = smin(d(4), d(5), 0.06);
  head = smin(head, smin(d(6), d(7), 0.01), 0.05);
  body = smin(body, smin(d(3), head, 0.08), 0.12);
  const double tail = smin(smin(d(8), d(9), 0.03), d(10), 0.03);
  body = smin(body, tail, 0.08);
  for (int leg = 0; leg < 4; ++leg) {
    const int i = rig.tail_end + 4 * leg;
    const double foot = smin(d(i + 2), d(i + 3), 0.05);
    const double limb = smin(smin(d(i), d(i + 1), 0.05), foot, 0.04);
    body = smin(body, limb, 0.1);
  }
  return smax(body, -p.y(), 0.03);  // flat soles on the ground
}

// ---------------------------------------------------------------------------
// Skinning.

using Rotations = std::array<Vec3, kBoneCount>;  // rotation vectors (axis * angle), per bone

std::array<Eigen::Isometry3d, kBoneCount> bone_transforms(const Rig& rig, const Rotations& rotation) {
  std::array<Eigen::Isometry3d, kBoneCount> global;
  for (int b = 0; b < kBoneCount; ++b) {  // parents come first
    const Joint& j = rig.joints[static_cast<std::size_t>(b)];
    const Vec3& r = rotation[static_cast<std::size_t>(b)];
    Eigen::Isometry3d local = Eigen::Isometry3d::Identity();
    if (r.norm() > 0) {
      local.translate(j.pivot);
      local.rotate(Eigen::AngleAxisd(r.norm(), r.normalized()));
      local.translate(-j.pivot);
    }
    global[static_cast<std::size_t>(b)] =
        j.parent < 0 ? local : global[static_cast<std::size_t>(j.parent)] * local;
  }
  return global;
}

// Per vertex, its bone weights: a soft minimum over the primitives' signed
// distances (temperature tau), small weights cut off smoothly.
std::vector<std::array<double, kBoneCount>> skin_weights(const Rig& rig, const std::vector<Vec3>& rest) {
  const double tau = 0.05, cutoff = 0.02;
  std::vector<std::array<double, kBoneCount>> weights(rest.size());
  std::vector<double> d(rig.primitives.size());
  for (std::size_t v = 0; v < rest.size(); ++v) {
    double dmin = 1e300;
    for (std::size_t i = 0; i < d.size(); ++i) {
      d[i] = distance(rig.primitives[i], rest[v]);
      dmin = std::min(dmin, d[i]);
    }
    auto& w = weights[v];
    w.fill(0.0);
    for (std::size_t i = 0; i < d.size(); ++i)
      w[static_cast<std::size_t>(rig.primitives[i].bone)] += std::max(0.0, std::exp(-(d[i] - dmin) / tau) - cutoff);
    double sum = 0;
    for (double x : w) sum += x;
    for (double& x : w) x /= sum;  // the nearest primitive always has weight 1 - cutoff > 0
  }
  return weights;
}

std::vector<Vec3> skin(const Rig& rig, const std::vector<Vec3>& rest,
                       const std::vector<std::array<double, kBoneCount>>& weights, const Rotations& rotation) {
  const auto global = bone_transforms(rig, rotation);
  std::vector<Vec3> out(rest.size());
  for (std::size_t v = 0; v < rest.size(); ++v) {
    Vec3 p = Vec3::Zero();
    for (std::size_t b = 0; b < static_cast<std::size_t>(kBoneCount); ++b)
      if (weights[v][b] > 0) p += weights[v][b] * (global[b] * rest[v]);
    out[v] = p;
  }
  return out;
}

struct PoseSpec {
  const char* name;
  std::vector<std::pair<int, double>> pitch;  // (bone, degrees about +x; + swings a hanging limb backwards)
};

// Both legs of a pair move together (the gallop's examples are symmetric;
// the solver separates left from right).
void legs(std::vector<std::pair<int, double>>* out, bool front, double upper, double lower, double foot) {
  for (int leg : front ? std::array<int, 2>{0, 1} : std::array<int, 2>{2, 3}) {
    out->emplace_back(leg_bone(leg, 0), upper);
    out->emplace_back(leg_bone(leg, 1), lower);
    out->emplace_back(leg_bone(leg, 2), foot);
  }
}

std::vector<PoseSpec> pose_specs() {
  std::vector<PoseSpec> specs;
  PoseSpec extend{"gallop_extend", {}};
  legs(&extend.pitch, true, -40, 10, 25);
  legs(&extend.pitch, false, 35, 5, -15);
  specs.push_back(extend);
  PoseSpec gather{"gallop_gather", {}};
  legs(&gather.pitch, true, 14, 14, 10);
  legs(&gather.pitch, false, -16, -6, 20);
  specs.push_back(gather);
  specs.push_back({"neck_raised", {{kNeck, -35}, {kHead, 28}}});
  specs.push_back({"tail_curled", {{kTail1, 30}, {kTail2, 45}, {kTail3, 50}}});
  PoseSpec front_lift{"front_lift", {}};
  legs(&front_lift.pitch, true, -12, 80, 25);
  specs.push_back(front_lift);
  PoseSpec hind_lift{"hind_lift", {}};
  legs(&hind_lift.pitch, false, -8, 22, -45);
  specs.push_back(hind_lift);
  return specs;
}

}  // namespace

Creature make_creature(const CreatureParams& params) {
  Creature creature;
  if (!(params.edge_length >= 0.02 && params.edge_length <= 0.2) || params.remesh_iterations < 1 ||
      params.remesh_iterations > 50)
    return creature;
  const Rig rig = make_rig();
  const detail::ScalarField field = [&rig](const Vec3& p) { return creature_field(rig, p); };

  detail::TriangleMesh mesh = detail::polygonize_tetrahedra(field, Vec3(-0.5, -0.1, -1.85), Vec3(0.5, 2.05, 1.65),
                                                            params.edge_length);
  detail::remesh_isotropic(field, params.edge_length, params.remesh_iterations, &mesh);
  // The soles lie on the ground exactly (the projection leaves them within
  // rounding of y = 0).
  for (Vec3& p : mesh.vertices)
    if (std::abs(p.y()) < 1e-9) p.y() = 0.0;

  PoseSet& poses = creature.poses;
  poses.rest = std::move(mesh.vertices);
  poses.triangles = std::move(mesh.triangles);
  const auto weights = skin_weights(rig, poses.rest);
  for (const PoseSpec& spec : pose_specs()) {
    Rotations rotation;
    rotation.fill(Vec3::Zero());
    for (const auto& [bone, degrees] : spec.pitch) rotation[static_cast<std::size_t>(bone)] = Vec3::UnitX() * (degrees * kDeg);
    poses.examples.push_back(skin(rig, poses.rest, weights, rotation));
    poses.names.emplace_back(spec.name);
  }

  creature.feet = lowest_vertex_per_quadrant(poses.rest, Vec3::UnitY(), Vec3::UnitZ());
  // The torso patch: vertices on the top of the back, mid-body.
  Vec3 back_top(0, 0, -0.05);
  for (const Vec3& p : poses.rest)
    if (std::abs(p.x()) < 0.05 && std::abs(p.z() - back_top.z()) < 0.1) back_top.y() = std::max(back_top.y(), p.y());
  creature.torso = select_vertices(poses.rest, [&](const Vec3& p) { return (p - back_top).norm() < 0.12; });
  double z_min = poses.rest.front().z(), z_max = z_min;
  for (const Vec3& p : poses.rest) {
    z_min = std::min(z_min, p.z());
    z_max = std::max(z_max, p.z());
  }
  creature.body_length = z_max - z_min;
  creature.leg_length = rig.shoulder_height;
  return creature;
}

}  // namespace shellik::content

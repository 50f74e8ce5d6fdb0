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

// The ears (the two capsules the head's group ends with, left then right).
const Primitive& ear(const Rig& rig, int side) {
  return rig.primitives[static_cast<std::size_t>(rig.head_end - 2 + side)];
}
// How far along the ear's axis, from its base (0) to its tip (1), p lies.
double ear_reach(const Rig& rig, int side, const Vec3& p) {
  const Primitive& e = ear(rig, side);
  const Vec3 axis = e.b - e.a;
  return (p - e.a).dot(axis) / axis.squaredNorm();
}
// An ear's inertia paint at p: 0 on the head, rising to 1 at the tip, on the
// vertices nearer the ear than the rest of the head. The base of the capsule
// sits inside the head, so the ramp starts where the ear leaves it (a third
// of the way along the axis).
double ear_paint(const Rig& rig, int side, const Vec3& p) {
  double head = 1e300;
  for (int i = rig.body_end; i < rig.head_end - 2; ++i)
    head = std::min(head, distance(rig.primitives[static_cast<std::size_t>(i)], p));
  if (!(distance(ear(rig, side), p) < head)) return 0.0;
  const double s = std::clamp((ear_reach(rig, side, p) - 1.0 / 3.0) / (2.0 / 3.0), 0.0, 1.0);
  return s * s * (3.0 - 2.0 * s);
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

// ---------------------------------------------------------------------------
// The gallop: one cycle, phase t in [0, 1). The body's placement comes first;
// the legs in stance then reach the ground by inverse kinematics (so their
// paws rest on it, flat) and the legs in the air follow key poses. Everything
// is a smooth function of t that repeats with period 1, so the frames close
// into a loop.

// Stance fraction and touchdown phases (fl, fr, bl, br): make_gallop_track's,
// so that the true gallop and the foot track are the same rotary gallop.
constexpr double kDuty = 0.4;
constexpr std::array<double, 4> kTouchdown = {0.55, 0.45, 0.0, 0.1};
// A paw's travel on the ground, each way from its rest spot (the track's is 0.22).
constexpr double kHalfStride = 0.2;

// A leg's own phase: 0 at touchdown, kDuty at lift-off.
double leg_phase(int leg, double t) {
  const double u = t - kTouchdown[static_cast<std::size_t>(leg)];
  return u - std::floor(u);
}

// 0 to 1 with zero slope at both ends: motions eased with it join smoothly.
double ease(double s) { return 0.5 * (1 - std::cos(std::numbers::pi * s)); }

const Vec3& pivot(const Rig& rig, int leg, int segment) {
  return rig.joints[static_cast<std::size_t>(leg_bone(leg, segment))].pivot;
}

// The body's vertical offsets at the shoulders and at the hips. The hips dip
// while the hind legs bear (their stance is centred at t = 0.25): the bent
// hind legs give. The nearly straight front legs vault instead: the shoulders
// rise a little over their stance (centred at t = 0.7), but stay low enough
// for the paws to reach the ground at the ends of the stride. The whole body
// is lowest while both ends bear and highest in the suspension (t = 0.95 to 1,
// no paw on the ground).
struct BodyBob {
  double front, hind;
};
BodyBob body_bob(double t) {
  const double w = 2 * std::numbers::pi;
  const double both = -0.01 * std::cos(w * (t - 0.475));
  return {both - 0.04 + 0.01 * std::cos(w * (t - 0.7)), both - 0.03 - 0.03 * std::cos(w * (t - 0.25))};
}

// The pitch (about +x; + lowers the front) that puts the shoulders at their offset.
double body_pitch(const Rig& rig, double t) {
  const BodyBob bob = body_bob(t);
  return std::asin((bob.hind - bob.front) / (pivot(rig, 0, 0).z() - pivot(rig, 2, 0).z()));
}

// The body's rigid motion: pitched about the hips, which then bob.
Eigen::Isometry3d body_transform(const Rig& rig, double t) {
  const Vec3& hip = pivot(rig, 2, 0);
  Eigen::Isometry3d body = Eigen::Isometry3d::Identity();
  body.translate(Vec3(0, hip.y() + body_bob(t).hind, hip.z()));
  body.rotate(Eigen::AngleAxisd(body_pitch(rig, t), Vec3::UnitX()));
  body.translate(Vec3(0, -hip.y(), -hip.z()));
  return body;
}

// The angle of a vector in the (y, z) plane, the way rotations about +x turn it.
double plane_angle(const Vec3& v) { return std::atan2(v.z(), v.y()); }
double wrap_angle(double a) { return std::remainder(a, 2 * std::numbers::pi); }

// Upper, lower and foot rotations (radians) that put a leg's ankle at `ankle`
// (body frame) with its paw turned by `paw`: two-link inverse kinematics in
// the leg's plane, the knee bent the way the rest pose bends it. Out of reach,
// the leg stops just short of straight.
Vec3 leg_ik(const Rig& rig, int leg, const Vec3& ankle, double paw) {
  const Vec3 upper = pivot(rig, leg, 1) - pivot(rig, leg, 0);
  const Vec3 lower = pivot(rig, leg, 2) - pivot(rig, leg, 1);
  const double l1 = upper.norm(), l2 = lower.norm();
  const double rest_bend = wrap_angle(plane_angle(lower) - plane_angle(upper));
  const Vec3 reach = ankle - pivot(rig, leg, 0);
  const double d = std::clamp(std::hypot(reach.y(), reach.z()), std::abs(l1 - l2) + 1e-6, 0.999 * (l1 + l2));
  const double bend =
      std::copysign(std::acos(std::clamp((d * d - l1 * l1 - l2 * l2) / (2 * l1 * l2), -1.0, 1.0)), rest_bend);
  const double up =
      wrap_angle(plane_angle(reach) - std::atan2(l2 * std::sin(bend), l1 + l2 * std::cos(bend)) - plane_angle(upper));
  const double low = bend - rest_bend;
  return {up, low, paw - up - low};
}

// A leg in stance at phase t, progress s in [0, 1]: its sole on the ground and
// flat, eased from kHalfStride ahead of its rest spot to kHalfStride behind it
// (eased, so that stance and swing meet without a jolt).
Vec3 stance_angles(const Rig& rig, int leg, double t, double s) {
  const Vec3 ankle = pivot(rig, leg, 2) + Vec3(0, 0, kHalfStride * (1 - 2 * ease(s)));
  return leg_ik(rig, leg, body_transform(rig, t).inverse() * ankle, -body_pitch(rig, t));
}

// Key poses of a leg in the air, at fractions of the swing, in degrees (as
// PoseSpec's). Front: folded at the wrist (about front_lift), then stretched
// forward (about gallop_extend) before it comes down. Hind: pushed back
// (about gallop_extend), folded at the hock (about hind_lift), then reaching
// under the belly (about gallop_gather).
struct SwingKey {
  double s;
  Vec3 angles;
};
std::vector<SwingKey> swing_keys(bool front) {
  if (front) return {{0.3, {8, 65, 25}}, {0.5, {-28, 70, 30}}, {0.78, {-38, 20, 15}}};
  return {{0.2, {32, 6, -22}}, {0.5, {4, 20, -40}}, {0.78, {-20, 10, 8}}};
}

// How fast a leg's stance angles change at stance progress s (0 or 1), per
// unit of swing progress: second-order one-sided differences, inside the stance.
Vec3 stance_rate(const Rig& rig, int leg, double t, double s) {
  const double h = 1e-3, into = s > 0.5 ? -1.0 : 1.0;
  auto at = [&](double k) { return stance_angles(rig, leg, t + into * k * h, s + into * k * h / kDuty); };
  return into * (-3 * at(0) + 4 * at(1) - at(2)) / (2 * h) * (1 - kDuty);
}

// A leg in the air at phase t, progress s in [0, 1]: from its lift-off pose
// through the key poses to its next touchdown pose, eased between keys. Two
// cubics that vanish at both ends give it the stance's rates at lift-off and
// touchdown, so that the joints move smoothly (C1) across them.
Vec3 swing_angles(const Rig& rig, int leg, double t, double s) {
  const double lift_off = t - s * (1 - kDuty), touchdown = lift_off + 1 - kDuty;
  std::vector<SwingKey> keys = {{0.0, stance_angles(rig, leg, lift_off, 1.0)}};
  for (const SwingKey& key : swing_keys(leg < 2)) keys.push_back({key.s, key.angles * kDeg});
  keys.push_back({1.0, stance_angles(rig, leg, touchdown, 0.0)});
  std::size_t k = 0;
  while (k + 2 < keys.size() && keys[k + 1].s <= s) ++k;
  const double e = ease((s - keys[k].s) / (keys[k + 1].s - keys[k].s));
  const double r = 1 - s;
  return (1 - e) * keys[k].angles + e * keys[k + 1].angles + stance_rate(rig, leg, lift_off, 1.0) * (s * r * r) -
         stance_rate(rig, leg, touchdown, 0.0) * (s * s * r);
}

Vec3 leg_angles(const Rig& rig, int leg, double t) {
  const double u = leg_phase(leg, t);
  return u < kDuty ? stance_angles(rig, leg, t, u / kDuty) : swing_angles(rig, leg, t, (u - kDuty) / (1 - kDuty));
}

// Every bone's rotation at phase t. The neck dips as the front legs bear and
// the head counters half of it (a steadier gaze); the tail rises and falls
// once per stride and sways sideways, each segment a little later (a wave).
Rotations gallop_rotations(const Rig& rig, double t) {
  Rotations rotation;
  rotation.fill(Vec3::Zero());
  for (int leg = 0; leg < 4; ++leg) {
    const Vec3 angles = leg_angles(rig, leg, t);
    for (int segment = 0; segment < 3; ++segment)
      rotation[static_cast<std::size_t>(leg_bone(leg, segment))] = Vec3::UnitX() * angles[segment];
  }
  const double w = 2 * std::numbers::pi;
  const double neck = 8 * std::cos(w * (t - 0.7));
  rotation[kNeck] = Vec3::UnitX() * (neck * kDeg);
  rotation[kHead] = Vec3::UnitX() * (-0.5 * neck * kDeg);
  for (int k = 0; k < 3; ++k) {
    const double lag = 0.1 * k;
    rotation[static_cast<std::size_t>(kTail1 + k)] =
        (Vec3::UnitX() * (10 * std::cos(w * (t - 0.2 - lag))) + Vec3::UnitY() * (6 * std::sin(w * (t - lag)))) * kDeg;
  }
  return rotation;
}

// The frame at phase t. The body's motion moves the root, and so every bone:
// applied after skinning, since every vertex's weights sum to 1.
std::vector<Vec3> gallop_frame(const Rig& rig, const std::vector<Vec3>& rest,
                               const std::vector<std::array<double, kBoneCount>>& weights, double t) {
  const Eigen::Isometry3d body = body_transform(rig, t);
  std::vector<Vec3> frame = skin(rig, rest, weights, gallop_rotations(rig, t));
  for (Vec3& p : frame) p = body * p;
  return frame;
}

}  // namespace

Creature make_creature(const CreatureParams& params) {
  Creature creature;
  if (!(params.edge_length >= 0.02 && params.edge_length <= 0.2) || params.remesh_iterations < 1 ||
      params.remesh_iterations > 50 || params.gallop_frames < 0 || params.gallop_frames > 1000)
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
  for (std::int32_t f = 0; f < params.gallop_frames; ++f)
    creature.gallop.push_back(gallop_frame(rig, poses.rest, weights, static_cast<double>(f) / params.gallop_frames));

  // The inertia paint: the tail by its skin weight, the ears by a ramp from
  // their base (where they leave the head, 0) to their tip (1).
  creature.inertia.resize(poses.rest.size());
  double tip_reach[2] = {-1.0, -1.0};
  for (std::size_t v = 0; v < poses.rest.size(); ++v) {
    const auto& w = weights[v];
    const double tail = w[kTail1] + w[kTail2] + w[kTail3];
    double paint = std::clamp(tail, 0.0, 1.0);
    for (int side = 0; side < 2; ++side) {
      const double ear = ear_paint(rig, side, poses.rest[v]);
      paint = std::max(paint, ear);
      if (ear <= 0.0) continue;
      if (const double reach = ear_reach(rig, side, poses.rest[v]); reach > tip_reach[side]) {
        tip_reach[side] = reach;
        creature.ear_tips[static_cast<std::size_t>(side)] = static_cast<std::int32_t>(v);
      }
    }
    creature.inertia[v] = static_cast<float>(paint);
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

// The frame fit (shellik/frames.h): the rotation of every coarse vertex's
// one-ring, fitted four vertices at a time (runtime/src/upsample/
// rotation_lanes.h). Each test asserts what a wrong lane, a lost tail or a
// wrong stopping rule would break.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <Eigen/SVD>

#include "shellik/frames.h"
#include "shellik/topology.h"
#include "test_meshes.h"

namespace shellik {
namespace {

struct Mesh {
  std::vector<Vec3> rest;
  MeshTopology topology;
  Vector<std::uint32_t> ring_offsets, ring_vertices;
};

Mesh make_mesh(const PoseSet& poses) {
  Mesh m;
  m.rest = poses.rest;
  EXPECT_TRUE(MeshTopology::build(static_cast<std::int32_t>(m.rest.size()), poses.triangles, &m.topology).ok());
  build_one_rings(m.topology, &m.ring_offsets, &m.ring_vertices);
  return m;
}

// A strip of n ≥ 3 vertices (triangles (i, i+1, i+2)), zigzagging in a
// plane: every ring is flat (its covariance of rank 2), and n runs through
// every remainder of the four lanes.
Mesh strip(int n) {
  PoseSet p;
  for (int i = 0; i < n; ++i) p.rest.push_back(Vec3(0.5 * i, (i % 2) * 0.8, 0.0));
  for (int i = 0; i + 2 < n; ++i)
    p.triangles.push_back(i % 2 == 0 ? Triangle{i, i + 1, i + 2} : Triangle{i + 1, i, i + 2});
  return make_mesh(p);
}

Eigen::Quaterniond rotation_of(const CoarseFrame& f) {
  return Eigen::Quaterniond(f.rotation[3], f.rotation[0], f.rotation[1], f.rotation[2]);
}

// Angle between two rotations, in radians.
double angle_between(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return a.normalized().angularDistance(b.normalized());
}

Status fit(const Mesh& m, std::span<const Vec3> deformed, std::span<CoarseFrame> frames, int iterations,
           bool cold = false) {
  FrameFitJob job;
  job.rest = m.rest;
  job.ring_offsets = m.ring_offsets;
  job.ring_vertices = m.ring_vertices;
  job.deformed = deformed;
  job.frames = frames;
  job.max_iterations = iterations;
  job.cold_start = cold;
  return job.run();
}

const Vec3 kAxis = Vec3(1.0, 2.0, -0.5).normalized();
constexpr double kAngle = 0.7;  // rad, about 40°

TEST(FrameFit, ARigidMotionGivesItsRotationAtEveryVertex) {
  // 162 vertices: 40 full groups of four and a tail of two.
  const Mesh m = make_mesh(testing::icosphere(2));
  const Vec3 shift(0.3, -1.0, 2.0);
  const std::vector<Vec3> moved = testing::rigid_transform(m.rest, kAxis, kAngle, shift);
  const Eigen::Quaterniond truth(Eigen::AngleAxisd(kAngle, kAxis));
  for (const bool cold : {false, true}) {
    std::vector<CoarseFrame> frames(m.rest.size());
    reset_frames(m.rest, frames);
    ASSERT_TRUE(fit(m, moved, frames, 50, cold).ok());
    for (std::size_t j = 0; j < frames.size(); ++j) {
      EXPECT_LT(angle_between(rotation_of(frames[j]), truth), 1e-6) << "vertex " << j << (cold ? " cold" : " warm");
      for (int c = 0; c < 3; ++c) EXPECT_EQ(frames[j].translation[c], static_cast<float>(moved[j][c]));
      EXPECT_EQ(frames[j].translation[3], 0.0f);
    }
  }
}

TEST(FrameFit, EveryTailOfTheFourLanesIsFitted) {
  // Flat rings (rank 2) on strips of 3 to 11 vertices: each remainder
  // modulo four, and a tail of one, two or three after full groups.
  for (int n = 3; n <= 11; ++n) {
    const Mesh m = strip(n);
    const std::vector<Vec3> moved = testing::rigid_transform(m.rest, kAxis, kAngle, Vec3(1.0, 0.0, 0.0));
    const Eigen::Quaterniond truth(Eigen::AngleAxisd(kAngle, kAxis));
    std::vector<CoarseFrame> frames(m.rest.size());
    reset_frames(m.rest, frames);
    ASSERT_TRUE(fit(m, moved, frames, 50).ok());
    for (std::size_t j = 0; j < frames.size(); ++j)
      EXPECT_LT(angle_between(rotation_of(frames[j]), truth), 1e-6) << n << " vertices, vertex " << j;
  }
}

TEST(FrameFit, AgreesWithThePolarDecompositionOfEachRing) {
  // A non-rigid pose: the rotation is the polar factor of each ring's
  // covariance, which the SVD gives exactly.
  const Mesh m = make_mesh(testing::icosphere(2));
  std::vector<Vec3> moved = testing::rigid_transform(testing::jitter(m.rest, 0.05, 7), kAxis, kAngle, Vec3::Zero());
  for (Vec3& p : moved) p.x() *= 1.3;  // and a stretch
  std::vector<CoarseFrame> frames(m.rest.size());
  reset_frames(m.rest, frames);
  ASSERT_TRUE(fit(m, moved, frames, 50).ok());
  for (std::size_t j = 0; j < frames.size(); ++j) {
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    for (std::uint32_t k = m.ring_offsets[j]; k < m.ring_offsets[j + 1]; ++k) {
      const std::uint32_t o = m.ring_vertices[k];
      A += (moved[o] - moved[j]) * (m.rest[o] - m.rest[j]).transpose();
    }
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d U = svd.matrixU();
    if ((U * svd.matrixV().transpose()).determinant() < 0.0) U.col(2) = -U.col(2);
    const Eigen::Quaterniond polar(Eigen::Matrix3d(U * svd.matrixV().transpose()));
    EXPECT_LT(angle_between(rotation_of(frames[j]), polar), 1e-5) << "vertex " << j;
  }
}

TEST(FrameFit, FrameToFrameAFewIterationsTrackTheMotion) {
  // A game's use: the previous frame's rotations as the start, 8 iterations,
  // the mesh turning 0.05 rad a frame. Every frame stays within float
  // rounding of the truth (the warm start and the stopping tests are right).
  const Mesh m = make_mesh(testing::icosphere(2));
  std::vector<CoarseFrame> frames(m.rest.size());
  reset_frames(m.rest, frames);
  for (int f = 1; f <= 40; ++f) {
    const double angle = 0.05 * f;
    const std::vector<Vec3> moved = testing::rigid_transform(m.rest, kAxis, angle, Vec3::Zero());
    ASSERT_TRUE(fit(m, moved, frames, 8).ok());
    const Eigen::Quaterniond truth(Eigen::AngleAxisd(angle, kAxis));
    double worst = 0.0;
    for (const CoarseFrame& frame : frames) worst = std::max(worst, angle_between(rotation_of(frame), truth));
    EXPECT_LT(worst, 1e-6) << "frame " << f;
  }
}

TEST(FrameFit, ACollapsedRingKeepsThePreviousRotation) {
  const Mesh m = strip(6);
  const std::vector<Vec3> collapsed(m.rest.size(), Vec3(1.0, 1.0, 1.0));
  const Eigen::Quaterniond previous(Eigen::AngleAxisd(0.4, kAxis));
  std::vector<CoarseFrame> frames(m.rest.size());
  for (CoarseFrame& f : frames)
    f = {{static_cast<float>(previous.x()), static_cast<float>(previous.y()), static_cast<float>(previous.z()),
          static_cast<float>(previous.w())},
         {0.0f, 0.0f, 0.0f, 0.0f}};
  ASSERT_TRUE(fit(m, collapsed, frames, 8).ok());
  for (const CoarseFrame& f : frames) {
    EXPECT_LT(angle_between(rotation_of(f), previous), 1e-6);
    EXPECT_EQ(f.translation[0], 1.0f);
  }
}

TEST(FrameFit, GarbageInTheStartIsACleanStartAndTheSignFollowsThePrevious) {
  const Mesh m = make_mesh(testing::icosphere(1));
  const std::vector<Vec3> moved = testing::rigid_transform(m.rest, kAxis, kAngle, Vec3::Zero());
  const Eigen::Quaterniond truth(Eigen::AngleAxisd(kAngle, kAxis));
  std::vector<CoarseFrame> frames(m.rest.size());
  for (std::size_t j = 0; j < frames.size(); ++j) {
    // Even vertices: a zero quaternion (no rotation at all); odd: −truth,
    // which is the same rotation in the other hemisphere.
    const float s = j % 2 == 0 ? 0.0f : -1.0f;
    frames[j] = {{s * static_cast<float>(truth.x()), s * static_cast<float>(truth.y()),
                  s * static_cast<float>(truth.z()), s * static_cast<float>(truth.w())},
                 {0.0f, 0.0f, 0.0f, 0.0f}};
  }
  ASSERT_TRUE(fit(m, moved, frames, 50).ok());
  for (std::size_t j = 0; j < frames.size(); ++j) {
    EXPECT_LT(angle_between(rotation_of(frames[j]), truth), 1e-6) << "vertex " << j;
    if (j % 2 == 1) {
      EXPECT_LT(frames[j].rotation[3] * truth.w(), 0.0) << "vertex " << j << " flipped hemisphere";
    }
    EXPECT_NEAR(rotation_of(frames[j]).norm(), 1.0, 1e-6);
  }
}

TEST(FrameFit, RefusesABrokenRingTableAndChangesNothing) {
  Mesh m = strip(5);
  const std::vector<Vec3> moved = m.rest;
  std::vector<CoarseFrame> frames(m.rest.size());
  reset_frames(m.rest, frames);
  const std::vector<CoarseFrame> before = frames;
  m.ring_vertices[3] = 5;  // one past the last vertex
  Status s = fit(m, moved, frames, 8);
  EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument);
  EXPECT_NE(std::string(s.message()).find("ring entry 3"), std::string::npos) << s.message();
  m = strip(5);
  std::swap(m.ring_offsets[1], m.ring_offsets[2]);
  s = fit(m, moved, frames, 8);
  EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument);
  EXPECT_NE(std::string(s.message()).find("decrease"), std::string::npos) << s.message();
  for (std::size_t j = 0; j < frames.size(); ++j)
    for (int c = 0; c < 4; ++c) EXPECT_EQ(frames[j].rotation[c], before[j].rotation[c]);
}

}  // namespace
}  // namespace shellik

#include "shellik/baker/decimate.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <queue>

#include <Eigen/Core>

#include "shellik/topology.h"

namespace shellik::baker {
namespace {

inline std::size_t at(std::int32_t i) { return static_cast<std::size_t>(i); }

// One candidate half-edge collapse u -> v; stale when a version moved on.
struct Candidate {
  double cost;
  std::int32_t u, v;
  std::int32_t version_u, version_v;
  bool operator>(const Candidate& o) const {
    if (cost != o.cost) return cost > o.cost;
    if (u != o.u) return u > o.u;
    return v > o.v;
  }
};

class Decimator {
 public:
  Decimator(const PoseSet& fine, const DecimateOptions& options) : fine_(fine), options_(options) {
    n_ = static_cast<std::int32_t>(fine.rest.size());
    pose_count_ = 1 + fine.examples.size();
    faces_ = fine.triangles;
    face_alive_.assign(faces_.size(), 1);
    vertex_faces_.assign(at(n_), {});
    for (std::size_t f = 0; f < faces_.size(); ++f)
      for (std::int32_t v : faces_[f]) vertex_faces_[at(v)].push_back(static_cast<std::int32_t>(f));
    removed_.assign(at(n_), 0);
    version_.assign(at(n_), 0);
    pinned_.assign(at(n_), 0);
    for (std::int32_t v : options.locked) pinned_[at(v)] = 1;
    quadrics_.assign(at(n_) * pose_count_, Eigen::Matrix4d::Zero());
    for (std::size_t f = 0; f < faces_.size(); ++f)
      for (std::size_t p = 0; p < pose_count_; ++p) {
        const Triangle& t = faces_[f];
        const auto& x = pose(p);
        const Vec3 n = (x[at(t[1])] - x[at(t[0])]).cross(x[at(t[2])] - x[at(t[0])]);
        const double double_area = n.norm();
        if (double_area <= 0.0) continue;
        Eigen::Vector4d plane;
        plane.head<3>() = n / double_area;
        plane[3] = -plane.head<3>().dot(x[at(t[0])]);
        const Eigen::Matrix4d k = 0.5 * double_area * plane * plane.transpose();
        for (std::int32_t v : t) quadrics_[at(v) * pose_count_ + p] += k;
      }
    pose_error_.assign(pose_count_, 0.0);
  }

  void mark_boundary(const MeshTopology& topology) {
    for (const EdgeStencil& e : topology.edges())
      if (!e.interior()) pinned_[at(e.p1)] = pinned_[at(e.p2)] = 1;
  }

  void run(std::int32_t target) {
    std::int32_t alive = n_;
    for (std::int32_t v = 0; v < n_; ++v)
      for (std::int32_t w : neighbours(v)) push(v, w);
    while (alive > target && !heap_.empty()) {
      const Candidate c = heap_.top();
      heap_.pop();
      if (removed_[at(c.u)] || removed_[at(c.v)] || version_[at(c.u)] != c.version_u ||
          version_[at(c.v)] != c.version_v || !valid(c.u, c.v))
        continue;
      collapse(c.u, c.v);
      --alive;
    }
  }

  void output(DecimatedMesh* out) const {
    out->coarse_of_fine.assign(at(n_), -1);
    out->fine_vertex.clear();
    for (std::int32_t v = 0; v < n_; ++v)
      if (!removed_[at(v)]) {
        out->coarse_of_fine[at(v)] = static_cast<std::int32_t>(out->fine_vertex.size());
        out->fine_vertex.push_back(v);
      }
    out->poses = PoseSet{};
    for (std::size_t f = 0; f < faces_.size(); ++f)
      if (face_alive_[f]) {
        const Triangle& t = faces_[f];
        out->poses.triangles.push_back({out->coarse_of_fine[at(t[0])], out->coarse_of_fine[at(t[1])],
                                        out->coarse_of_fine[at(t[2])]});
      }
    out->pose_error = pose_error_;
    auto gather = [&](const std::vector<Vec3>& x) {
      std::vector<Vec3> coarse;
      coarse.reserve(out->fine_vertex.size());
      for (std::int32_t v : out->fine_vertex) coarse.push_back(x[at(v)]);
      return coarse;
    };
    out->poses.rest = gather(fine_.rest);
    for (const auto& ex : fine_.examples) out->poses.examples.push_back(gather(ex));
    out->poses.names = fine_.names;
  }

 private:
  const std::vector<Vec3>& pose(std::size_t p) const { return p == 0 ? fine_.rest : fine_.examples[p - 1]; }

  std::vector<std::int32_t> neighbours(std::int32_t v) const {
    std::vector<std::int32_t> out;
    for (std::int32_t f : vertex_faces_[at(v)])
      for (std::int32_t w : faces_[at(f)])
        if (w != v) out.push_back(w);
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  }

  // Cost of collapsing u onto v, summed over the poses (and split per pose).
  double cost(std::int32_t u, std::int32_t v, std::vector<double>* per_pose = nullptr) const {
    double total = 0.0;
    for (std::size_t p = 0; p < pose_count_; ++p) {
      Eigen::Vector4d x;
      x.head<3>() = pose(p)[at(v)];
      x[3] = 1.0;
      const double e = std::max(0.0, x.dot((quadrics_[at(u) * pose_count_ + p] + quadrics_[at(v) * pose_count_ + p]) * x));
      if (per_pose) (*per_pose)[p] = e;
      total += e;
    }
    return total;
  }

  void push(std::int32_t u, std::int32_t v) {
    if (pinned_[at(u)]) return;
    heap_.push({cost(u, v), u, v, version_[at(u)], version_[at(v)]});
  }

  bool valid(std::int32_t u, std::int32_t v) const {
    // Link condition: u and v may share exactly the two opposite vertices of
    // the two triangles on edge uv, else the collapse pinches the surface.
    const std::vector<std::int32_t> nu = neighbours(u), nv = neighbours(v);
    std::vector<std::int32_t> common;
    std::set_intersection(nu.begin(), nu.end(), nv.begin(), nv.end(), std::back_inserter(common));
    std::int32_t shared_faces = 0;
    for (std::int32_t f : vertex_faces_[at(u)]) {
      const Triangle& t = faces_[at(f)];
      if (t[0] == v || t[1] == v || t[2] == v) ++shared_faces;
    }
    if (shared_faces != 2 || common.size() != 2) return false;
    // Each of the two opposite vertices loses an edge: none may drop below 3.
    for (std::int32_t w : common)
      if (neighbours(w).size() <= 3) return false;
    // No triangle that survives may flip or collapse in any pose.
    for (std::int32_t f : vertex_faces_[at(u)]) {
      Triangle t = faces_[at(f)];
      if (t[0] == v || t[1] == v || t[2] == v) continue;
      for (std::size_t p = 0; p < pose_count_; ++p) {
        const auto& x = pose(p);
        const Vec3 before = (x[at(t[1])] - x[at(t[0])]).cross(x[at(t[2])] - x[at(t[0])]);
        Triangle moved = t;
        for (std::int32_t& w : moved)
          if (w == u) w = v;
        const Vec3 after = (x[at(moved[1])] - x[at(moved[0])]).cross(x[at(moved[2])] - x[at(moved[0])]);
        const double nb = before.norm(), na = after.norm();
        if (!(na > options_.min_area_ratio * nb)) return false;
        if (before.dot(after) < options_.min_normal_cosine * nb * na) return false;
      }
    }
    return true;
  }

  void collapse(std::int32_t u, std::int32_t v) {
    std::vector<double> per_pose(pose_count_);
    cost(u, v, &per_pose);
    for (std::size_t p = 0; p < pose_count_; ++p) {
      pose_error_[p] += per_pose[p];
      quadrics_[at(v) * pose_count_ + p] += quadrics_[at(u) * pose_count_ + p];
    }
    for (std::int32_t f : vertex_faces_[at(u)]) {
      Triangle& t = faces_[at(f)];
      if (t[0] == v || t[1] == v || t[2] == v) {
        face_alive_[at(f)] = 0;
        for (std::int32_t w : t) {
          if (w == u) continue;
          auto& list = vertex_faces_[at(w)];
          list.erase(std::remove(list.begin(), list.end(), f), list.end());
        }
      } else {
        for (std::int32_t& w : t)
          if (w == u) w = v;
        vertex_faces_[at(v)].push_back(f);
      }
    }
    vertex_faces_[at(u)].clear();
    removed_[at(u)] = 1;
    // Costs changed for v's edges; validity may have changed around v's ring.
    const std::vector<std::int32_t> ring = neighbours(v);
    ++version_[at(v)];
    for (std::int32_t w : ring) ++version_[at(w)];
    for (std::int32_t w : ring) {
      push(v, w);
      for (std::int32_t z : neighbours(w)) {
        push(w, z);
        push(z, w);
      }
    }
  }

  const PoseSet& fine_;
  const DecimateOptions& options_;
  std::int32_t n_ = 0;
  std::size_t pose_count_ = 1;
  std::vector<Triangle> faces_;
  std::vector<std::uint8_t> face_alive_, removed_, pinned_;
  std::vector<std::vector<std::int32_t>> vertex_faces_;
  std::vector<std::int32_t> version_;
  std::vector<Eigen::Matrix4d, Eigen::aligned_allocator<Eigen::Matrix4d>> quadrics_;
  std::vector<double> pose_error_;
  std::priority_queue<Candidate, std::vector<Candidate>, std::greater<Candidate>> heap_;
};

}  // namespace

Status decimate(const PoseSet& fine, const DecimateOptions& options, DecimatedMesh* out) {
  if (out == nullptr) return Status::error(ErrorCode::kInvalidArgument, "decimate: output is null");
  const auto n = static_cast<std::int32_t>(fine.rest.size());
  MeshTopology topology;
  if (Status s = MeshTopology::build(n, fine.triangles, &topology); !s.ok()) return s;
  for (std::size_t i = 0; i < fine.examples.size(); ++i)
    if (fine.examples[i].size() != fine.rest.size())
      return Status::error(ErrorCode::kConnectivityMismatch,
                           "decimate: example %zu has %zu vertices, the base mesh %d", i,
                           fine.examples[i].size(), n);
  for (std::size_t i = 0; i < options.locked.size(); ++i)
    if (options.locked[i] < 0 || options.locked[i] >= n)
      return Status::error(ErrorCode::kIndexOutOfRange, "decimate: locked vertex %zu is %d, the mesh has %d",
                           i, options.locked[i], n);
  if (options.target_vertices < 4)
    return Status::error(ErrorCode::kInvalidArgument, "decimate: target_vertices %d is below 4",
                         options.target_vertices);
  if (!(options.min_area_ratio >= 0.0) || !(options.min_normal_cosine >= -1.0 && options.min_normal_cosine <= 1.0))
    return Status::error(ErrorCode::kInvalidArgument, "decimate: min_area_ratio %g or min_normal_cosine %g out of range",
                         options.min_area_ratio, options.min_normal_cosine);
  Decimator decimator(fine, options);
  decimator.mark_boundary(topology);
  decimator.run(options.target_vertices);
  decimator.output(out);
  return Status::ok_status();
}

}  // namespace shellik::baker

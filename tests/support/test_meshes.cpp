#include "test_meshes.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <utility>

#include <Eigen/Geometry>

#include "test_files.h"

namespace shellik::testing {

std::string shared_data_file(const std::string& relative) {
  const std::filesystem::path path = test_data_dir() / relative;
  return note_test_data(path) ? path.string() : std::string();
}

std::string pose_set_file(const std::string& name) {
  if (std::find(kOwnPoseSets.begin(), kOwnPoseSets.end(), name) != kOwnPoseSets.end()) {
#ifdef SHELLIK_CONTENT_DIR
    return (std::filesystem::path(SHELLIK_CONTENT_DIR) / name).string();
#else
    return std::string();  // a build without the baker makes no content files
#endif
  }
  return shared_data_file("poses/" + name);
}

PoseSet icosphere(int subdivisions, double radius) {
  PoseSet mesh;
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  mesh.rest = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
               {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  mesh.triangles = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                    {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                    {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                    {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int, int>, int> midpoint;
    auto mid = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = midpoint.find(key);
      if (it != midpoint.end()) return it->second;
      mesh.rest.push_back(0.5 * (mesh.rest[static_cast<std::size_t>(a)] + mesh.rest[static_cast<std::size_t>(b)]));
      const int index = static_cast<int>(mesh.rest.size()) - 1;
      midpoint.emplace(key, index);
      return index;
    };
    std::vector<Triangle> next;
    for (const Triangle& tri : mesh.triangles) {
      const int a = mid(tri[0], tri[1]), b = mid(tri[1], tri[2]), c = mid(tri[2], tri[0]);
      next.push_back({tri[0], a, c});
      next.push_back({tri[1], b, a});
      next.push_back({tri[2], c, b});
      next.push_back({a, b, c});
    }
    mesh.triangles = std::move(next);
  }
  for (Vec3& p : mesh.rest) p = radius * p.normalized();
  return mesh;
}

std::vector<Vec3> jitter(const std::vector<Vec3>& positions, double amount, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-amount, amount);
  std::vector<Vec3> out = positions;
  for (Vec3& p : out) p += Vec3(u(rng), u(rng), u(rng));
  return out;
}

std::vector<Vec3> rigid_transform(const std::vector<Vec3>& positions, const Vec3& axis,
                                  double angle, const Vec3& translation) {
  const Eigen::Matrix3d r = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  std::vector<Vec3> out(positions.size());
  for (std::size_t i = 0; i < positions.size(); ++i) out[i] = r * positions[i] + translation;
  return out;
}

}  // namespace shellik::testing

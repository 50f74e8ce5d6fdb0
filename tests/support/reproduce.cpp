#include "reproduce.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>

#include "shellik/frame_job.h"
#include "shellik/instance.h"

namespace shellik::testing {

RenderError compare(std::span<const Float3> got, std::span<const Vec3> want, double diagonal) {
  RenderError e;
  for (std::size_t v = 0; v < want.size(); ++v) {
    const double d = (Vec3(got[v].x, got[v].y, got[v].z) - want[v]).norm() / diagonal;
    e.mean += d;
    e.max = std::max(e.max, d);
  }
  e.mean /= static_cast<double>(want.size());
  return e;
}

std::vector<HandleTarget> handle_targets_at(const Asset& asset, std::span<const Vec3> pose) {
  // A render vertex of each shell vertex (a split copy may have none: it sits
  // where its original does, which has one).
  std::vector<std::int64_t> render_of_shell(asset.shell_vertex_count(), -1);
  for (std::size_t r = asset.render_to_shell().size(); r-- > 0;) render_of_shell[asset.render_to_shell()[r]] = static_cast<std::int64_t>(r);
  std::vector<HandleTarget> targets;
  for (std::uint32_t h = 0; h < asset.handle_count(); ++h) {
    if (asset.handle_kind(h) != asset::HandleKind::kTarget) continue;
    Vec3 c = Vec3::Zero();
    double count = 0;
    for (const std::uint32_t v : asset.handle_shell_vertices(h))
      if (render_of_shell[v] >= 0) c += pose[static_cast<std::size_t>(render_of_shell[v])], ++count;
    EXPECT_GT(count, 0) << "handle " << h << " has no render vertex";
    targets.push_back({static_cast<std::int32_t>(h), HandleTarget::Kind::kPoint, c / std::max(count, 1.0)});
  }
  return targets;
}

RenderError reproduce_example(const Asset& asset, const std::vector<std::vector<Vec3>>& examples, std::uint32_t level,
                              std::size_t i) {
  InstanceConfig config;
  config.level = level;
  config.solve_alpha = false;
  std::unique_ptr<Instance> instance;
  const Status created = Instance::create(asset, config, &instance);
  EXPECT_TRUE(created.ok()) << created.message();
  if (!created.ok()) return {1e9, 1e9};
  const std::vector<HandleTarget> targets = handle_targets_at(asset, examples[i]);
  std::vector<double> alpha(asset.example_count(), 0.0);
  alpha[i] = 1.0;
  std::vector<Float3> positions(asset.render_vertex_count()), normals(asset.render_vertex_count());
  FrameJob job;
  job.instance = instance.get();
  job.settings = SolveSettings{};  // a solve to convergence, not a frame's budget
  job.targets = targets;
  job.alpha = alpha;
  job.positions = positions;
  job.normals = normals;
  EXPECT_TRUE(job.run().ok()) << job.result.status.message();
  return compare(positions, examples[i], asset.bbox_diagonal());
}

}  // namespace shellik::testing

#include "scene.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>

#include "text.h"

namespace shellik::demo {
namespace {

void line(std::vector<LineVertex>* out, const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c) {
  out->push_back({{a.x(), a.y(), a.z()}, {c.x(), c.y(), c.z()}});
  out->push_back({{b.x(), b.y(), b.z()}, {c.x(), c.y(), c.z()}});
}

// Three axis-aligned strokes and an octahedron's outline around p.
void marker(std::vector<LineVertex>* out, const Eigen::Vector3f& p, float r, const Eigen::Vector3f& color,
            bool diamond) {
  const Eigen::Vector3f axes[3] = {Eigen::Vector3f::UnitX() * r, Eigen::Vector3f::UnitY() * r,
                                   Eigen::Vector3f::UnitZ() * r};
  for (const auto& a : axes) line(out, p - a, p + a, color);
  if (!diamond) return;
  for (int i = 0; i < 3; ++i)
    for (int s = -1; s <= 1; s += 2)
      for (int t = -1; t <= 1; t += 2)
        line(out, p + static_cast<float>(s) * axes[i], p + static_cast<float>(t) * axes[(i + 1) % 3], color);
}

Eigen::Vector3f to_f(const Vec3& v) { return v.cast<float>(); }

}  // namespace

Eigen::Vector3f OrbitCamera::eye() const {
  const Eigen::Vector3f dir(std::cos(pitch) * std::sin(yaw), std::sin(pitch), std::cos(pitch) * std::cos(yaw));
  return target + distance * dir;
}

Eigen::Matrix4f OrbitCamera::view_proj(float aspect) const {
  const float z_near = 0.02f * distance, z_far = 20.0f * distance;
  return perspective(40.0f * std::numbers::pi_v<float> / 180.0f, aspect, z_near, z_far) * look_at(eye(), target);
}

OrbitCamera OrbitCamera::framing(const Player& player) {
  const Vec3 lo = player.bbox_min(), hi = player.bbox_max();
  const Vec3 size = hi - lo;
  OrbitCamera c;
  c.target = to_f(0.5 * (lo + hi));
  c.distance = static_cast<float>(1.35 * size.norm());
  // Look at the long horizontal side, turned 30 degrees.
  const float side = size.x() >= size.z() ? 0.0f : 0.5f * std::numbers::pi_v<float>;
  c.yaw = side - 30.0f * std::numbers::pi_v<float> / 180.0f;
  c.pitch = 0.35f;
  return c;
}

Scene::Scene(const Player& player) {
  const Vec3 lo = player.bbox_min(), hi = player.bbox_max();
  const double diag = (hi - lo).norm();
  marker_size_ = static_cast<float>(0.02 * diag);
  // Grid on the ground under the rest pose, 2 diagonals wide, 20 cells.
  const float y = static_cast<float>(lo.y());
  const Eigen::Vector3f center = to_f(0.5 * (lo + hi));
  const float half = static_cast<float>(diag);
  const int cells = 20;
  for (int i = 0; i <= cells; ++i) {
    const float u = -half + 2 * half * static_cast<float>(i) / cells;
    const Eigen::Vector3f color = i == cells / 2 ? Eigen::Vector3f(0.45f, 0.47f, 0.52f) : Eigen::Vector3f(0.28f, 0.29f, 0.33f);
    line(&grid_, {center.x() + u, y, center.z() - half}, {center.x() + u, y, center.z() + half}, color);
    line(&grid_, {center.x() - half, y, center.z() + u}, {center.x() + half, y, center.z() + u}, color);
  }
  const auto& edges = player.asset().level(player.instance().level()).model.topology().edges();
  for (const EdgeStencil& e : edges) coarse_edges_.emplace_back(e.p1, e.p2);
}

void Scene::build(const Player& player, const ViewToggles& toggles, std::vector<LineVertex>* depth,
                  std::vector<LineVertex>* top) const {
  depth->clear();
  top->clear();
  if (toggles.grid) depth->insert(depth->end(), grid_.begin(), grid_.end());
  if (toggles.coarse) {
    const auto x = player.instance().coarse_positions();
    const Eigen::Vector3f edge_color(0.35f, 0.75f, 0.95f), vertex_color(0.85f, 0.95f, 1.0f);
    for (const auto& [a, b] : coarse_edges_) line(top, to_f(x[a]), to_f(x[b]), edge_color);
    for (const Vec3& v : x) marker(top, to_f(v), 0.25f * marker_size_, vertex_color, false);
  }
  if (toggles.handles) {
    // The handle vertices where the solver put them (red), next to their targets.
    const Asset& asset = player.asset();
    const AssetLevel& level = asset.level(player.instance().level());
    const auto x = player.instance().coarse_positions();
    for (std::uint32_t h = 0; h < asset.handle_count(); ++h) {
      const bool frozen = asset.handle_kind(h) != asset::HandleKind::kTarget;
      const std::uint32_t first = asset.handle_first_vertex(h);
      const std::size_t n = asset.handle_shell_vertices(h).size();
      for (std::size_t k = 0; k < n; ++k)
        marker(top, to_f(x[level.handle_vertices[first + k]]), 0.4f * marker_size_,
               frozen ? Eigen::Vector3f(0.6f, 0.6f, 0.7f) : Eigen::Vector3f(1.0f, 0.25f, 0.2f), false);
    }
  }
  if (toggles.targets) {
    const Eigen::Vector3f color(1.0f, 0.85f, 0.15f);
    for (const HandleTarget& t : player.targets()) {
      marker(top, to_f(player.target_point(t)), marker_size_, color, true);
    }
  }
}

std::string alpha_text(const Player& player) {
  std::string s;
  const auto alpha = player.instance().alpha();
  char buf[96];
  for (std::size_t i = 0; i < alpha.size(); ++i) {
    const std::string_view name = player.asset().example_name(static_cast<std::uint32_t>(i));
    std::snprintf(buf, sizeof(buf), "%s%.*s %.2f", i ? "  " : "", static_cast<int>(name.size()), name.data(), alpha[i]);
    s += buf;
  }
  return s;
}

std::string truth_text(const TruthFrameError& e) {
  char buf[192];
  std::snprintf(buf, sizeof(buf),
                "truth frame %d  shellik mean %.2f%% max %.2f%% aligned %.2f%%  |  linear blend mean %.2f%% max %.2f%% "
                "aligned %.2f%%",
                e.truth_frame, e.mean, e.max, e.aligned_mean, e.blend_mean, e.blend_max, e.blend_aligned_mean);
  return buf;
}

void build_hud(const Player& player, const HudInfo& info, VkExtent2D extent, std::vector<LineVertex>* overlay) {
  overlay->clear();
  const FrameStats& st = player.stats();
  const float scale = extent.width >= 1000 ? 2.0f : 1.0f;
  char line[256];
  std::snprintf(line, sizeof(line), "t %.2f s  x%.2f%s  solve %.2f ms  frames %.2f ms  %s %.3f ms  %d iterations",
                st.time, info.speed, info.paused ? "  paused" : "", st.solve_ms, st.frames_ms,
                info.cpu ? "cpu upsample" : "gpu pass", info.upsample_ms, st.iterations);
  add_text(line, 8, 8, scale, {0.95f, 0.95f, 0.9f}, extent, overlay);
  // α, wrapped at the window's width between entries.
  const std::size_t per_line = std::max<std::size_t>(20, static_cast<std::size_t>((static_cast<float>(extent.width) - 16) / (6 * scale)));
  const auto alpha = player.instance().alpha();
  std::string text = "alpha";
  float y = 8 + 10 * scale;
  for (std::size_t i = 0; i < alpha.size(); ++i) {
    const std::string_view name = player.asset().example_name(static_cast<std::uint32_t>(i));
    char entry[96];
    std::snprintf(entry, sizeof(entry), "  %.*s %.2f", static_cast<int>(name.size()), name.data(), alpha[i]);
    if (text.size() + std::strlen(entry) > per_line) {
      add_text(text, 8, y, scale, {0.95f, 0.8f, 0.45f}, extent, overlay);
      y += 10 * scale;
      text = "     ";
    }
    text += entry;
  }
  add_text(text, 8, y, scale, {0.95f, 0.8f, 0.45f}, extent, overlay);
  // With regions (issue 31), each region's weights on a line of its own.
  if (const std::int32_t regions = player.instance().region_count(); regions > 1) {
    const auto a = player.instance().region_alpha();
    const std::size_t k = alpha.size();
    for (std::int32_t r = 0; r < regions; ++r) {
      y += 10 * scale;
      text = "  region " + std::to_string(r);
      for (std::size_t i = 0; i < k; ++i) {
        char entry[24];
        std::snprintf(entry, sizeof(entry), " %5.2f", a[static_cast<std::size_t>(r) * k + i]);
        text += entry;
      }
      add_text(text, 8, y, scale, {0.85f, 0.7f, 0.4f}, extent, overlay);
    }
  }
  if (info.truth != nullptr) {
    // One line where it fits, else shellik's and the blend's on two.
    const std::string truth = truth_text(*info.truth);
    const std::size_t bar = truth.find("  |  ");
    const Eigen::Vector3f color(0.6f, 0.9f, 0.7f);
    y += 10 * scale;
    if (truth.size() <= per_line || bar == std::string::npos) {
      add_text(truth, 8, y, scale, color, extent, overlay);
    } else {
      add_text(truth.substr(0, bar), 8, y, scale, color, extent, overlay);
      add_text("     " + truth.substr(bar + 5), 8, y + 10 * scale, scale, color, extent, overlay);
    }
  }
  if (info.keys)
    add_text("space pause  right step  +/- speed  c coarse  h handles  g grid  r restart  mouse orbit/zoom/pan", 8,
             static_cast<float>(extent.height) - 8 - 7 * scale, scale, {0.6f, 0.62f, 0.7f}, extent, overlay);
}

}  // namespace shellik::demo

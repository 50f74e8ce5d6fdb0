#include "shellik/baker/weld.h"

#include <cstring>
#include <unordered_map>

namespace shellik::baker {
namespace {

std::uint64_t hash_position(const Vec3& p) {
  std::uint64_t h = 1469598103934665603ull;
  for (int c = 0; c < 3; ++c) {
    double value = p[c] == 0.0 ? 0.0 : p[c];  // +0 and −0 weld
    std::uint64_t bits;
    std::memcpy(&bits, &value, sizeof bits);
    h = (h ^ bits) * 1099511628211ull;
  }
  return h;
}

bool same_in_every_pose(const PoseSet& poses, std::size_t a, std::size_t b) {
  if (poses.rest[a] != poses.rest[b]) return false;
  for (const auto& example : poses.examples)
    if (example[a] != example[b]) return false;
  return true;
}

}  // namespace

Status weld_bit_identical(const PoseSet& render, WeldedMesh* out) {
  const std::size_t n = render.rest.size();
  for (const auto& example : render.examples)
    if (example.size() != n)
      return Status::error(ErrorCode::kConnectivityMismatch, "weld: an example has %zu vertices, the rest pose %zu",
                           example.size(), n);
  WeldedMesh result;
  result.render_to_shell.resize(n);
  result.shell.examples.resize(render.examples.size());
  result.shell.names = render.names;
  std::unordered_multimap<std::uint64_t, std::uint32_t> by_hash;
  by_hash.reserve(n);
  for (std::size_t v = 0; v < n; ++v) {
    const std::uint64_t h = hash_position(render.rest[v]);
    std::uint32_t shell = UINT32_MAX;
    for (auto [it, end] = by_hash.equal_range(h); it != end; ++it)
      if (same_in_every_pose(render, result.shell_to_render[it->second], v)) {
        shell = it->second;
        break;
      }
    if (shell == UINT32_MAX) {
      shell = static_cast<std::uint32_t>(result.shell_to_render.size());
      result.shell_to_render.push_back(static_cast<std::uint32_t>(v));
      result.shell.rest.push_back(render.rest[v]);
      for (std::size_t i = 0; i < render.examples.size(); ++i)
        result.shell.examples[i].push_back(render.examples[i][v]);
      by_hash.emplace(h, shell);
    }
    result.render_to_shell[v] = shell;
  }
  for (const Triangle& t : render.triangles) {
    for (std::int32_t c : t)
      if (c < 0 || static_cast<std::size_t>(c) >= n)
        return Status::error(ErrorCode::kIndexOutOfRange, "weld: a triangle names vertex %d of %zu", c, n);
    const Triangle s = {static_cast<std::int32_t>(result.render_to_shell[static_cast<std::size_t>(t[0])]),
                        static_cast<std::int32_t>(result.render_to_shell[static_cast<std::size_t>(t[1])]),
                        static_cast<std::int32_t>(result.render_to_shell[static_cast<std::size_t>(t[2])])};
    if (s[0] == s[1] || s[1] == s[2] || s[0] == s[2]) {
      ++result.dropped_triangles;
      result.shell_triangle.push_back(-1);
      continue;
    }
    result.shell_triangle.push_back(static_cast<std::int32_t>(result.shell.triangles.size()));
    result.shell.triangles.push_back(s);
  }
  *out = std::move(result);
  return Status::ok_status();
}

}  // namespace shellik::baker

#include "asset/asset_regions.h"

#include <cmath>

namespace shellik::detail {

using namespace asset;

Status open_level_regions(const Container& c, std::uint32_t l, AssetLevel* level) {
  auto id = [l](std::uint32_t kind) { return level_section(l, kind); };
  const bool has_info = c.find(id(kLevelRegionInfo)).element_size != 0;
  const bool has_weights = c.find(id(kLevelRegionWeights)).element_size != 0;
  const bool has_pairs = c.find(id(kLevelRegionAdjacency)).element_size != 0;
  if (!has_info && !has_weights && !has_pairs) return Status::ok_status();
  if (!has_info || !has_weights || !has_pairs)
    return Status::error(ErrorCode::kCorruptAsset,
                         "asset: level %u: the region sections come together (info %s, weights %s, adjacency %s)", l,
                         has_info ? "present" : "missing", has_weights ? "present" : "missing",
                         has_pairs ? "present" : "missing");
  std::span<const RegionInfo> info;
  std::span<const RegionInfluences> weights;
  std::span<const std::uint32_t> pairs;
  Status s = c.array(id(kLevelRegionInfo), &info);
  if (s.ok() && info.size() != 1) s = Status::error(ErrorCode::kCorruptAsset, "%zu entries, expected 1", info.size());
  if (!s.ok()) return Status::error(ErrorCode::kCorruptAsset, "asset: level %u region info: %s", l, s.message());
  if (info[0].version > kRegionSectionVersion)
    return Status::error(ErrorCode::kUnsupportedVersion,
                         "asset: level %u region section (type %u) has version %u; this runtime reads up to %u", l,
                         id(kLevelRegionInfo), info[0].version, kRegionSectionVersion);
  if (info[0].version == 0 || info[0].region_count < 2 ||
      info[0].region_count > static_cast<std::uint32_t>(ShellModel::kMaxRegions))
    return Status::error(ErrorCode::kCorruptAsset, "asset: level %u region info: version %u, %u regions (2 to %d allowed)",
                         l, info[0].version, info[0].region_count, ShellModel::kMaxRegions);
  const auto nc = static_cast<std::size_t>(level->model.vertex_count());
  if (!(s = c.array(id(kLevelRegionWeights), &weights)).ok() || weights.size() != nc)
    return Status::error(ErrorCode::kCorruptAsset, "asset: level %u region weights: %s", l,
                         s.ok() ? "one entry per coarse vertex expected" : s.message());
  if (!(s = c.array(id(kLevelRegionAdjacency), &pairs)).ok() || pairs.size() % 2 != 0)
    return Status::error(ErrorCode::kCorruptAsset, "asset: level %u region adjacency: %s", l,
                         s.ok() ? "an odd number of values" : s.message());
  const std::uint32_t R = info[0].region_count;
  // The fixed slots as the model's CSR (unused slots: weight 0).
  Vector<std::uint32_t> offsets(1, 0);
  Vector<RegionWeight> list;
  for (std::size_t v = 0; v < nc; ++v) {
    for (std::uint32_t slot = 0; slot < kMaxRegionsPerVertex; ++slot) {
      const float w = weights[v].weight[slot];
      if (!std::isfinite(w) || w < 0.0f || weights[v].region[slot] >= R)
        return Status::error(ErrorCode::kCorruptAsset,
                             "asset: level %u region weight %u of vertex %zu is invalid (region %u of %u, weight %g)", l,
                             slot, v, weights[v].region[slot], R, static_cast<double>(w));
      if (w > 0.0f) list.push_back({static_cast<std::int32_t>(weights[v].region[slot]), static_cast<double>(w)});
    }
    offsets.push_back(static_cast<std::uint32_t>(list.size()));
  }
  Vector<VertexPair> adjacency;
  for (std::size_t p = 0; p + 1 < pairs.size(); p += 2) {
    if (pairs[p] >= R || pairs[p + 1] >= R)
      return Status::error(ErrorCode::kCorruptAsset, "asset: level %u region pair %zu (%u, %u) names a region past %u", l,
                           p / 2, pairs[p], pairs[p + 1], R);
    adjacency.push_back({static_cast<std::int32_t>(pairs[p]), static_cast<std::int32_t>(pairs[p + 1])});
  }
  ShellRegionsDesc desc;
  desc.region_count = static_cast<std::int32_t>(R);
  desc.vertex_offsets = offsets;
  desc.weights = list;
  desc.adjacency = adjacency;
  if (Status m = level->model.set_regions(desc); !m.ok())
    return Status::error(ErrorCode::kCorruptAsset, "asset: level %u: %s", l, m.message());
  level->region_weights = weights;
  return Status::ok_status();
}

}  // namespace shellik::detail

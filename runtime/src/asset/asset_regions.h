// The optional region section of a level (issue 31, asset_schema.h): read,
// checked and installed on the level's shell model at Asset::open.
#pragma once

#include <cstdint>

#include "shellik/asset.h"

namespace shellik::detail {

// No section: one region, nothing changed. Otherwise the weights and the
// adjacency go to level->model (ShellModel::set_regions checks them), and
// level->region_weights views them. Refusals name the level and the vertex
// or pair; a newer section version is refused with its number.
Status open_level_regions(const asset::Container& c, std::uint32_t level_index, AssetLevel* level);

}  // namespace shellik::detail

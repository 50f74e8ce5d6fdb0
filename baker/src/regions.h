// Regions for the examples' per-region mix (issue 31): a smooth, sparse
// partition of unity over a level's coarse vertices, derived from how the
// examples move, and the regions that touch.
#pragma once

#include <cstdint>
#include <string>

#include "shellik/shell_model.h"
#include "shellik/status.h"

namespace shellik::baker {

enum class RegionMethod {
  // k-means of each vertex's rest position and its displacement in every
  // example (both standardised, the displacement weighted by motion_weight):
  // vertices that move together across the examples share a region.
  kMotion,
  // k-means of the rest positions alone (the baseline).
  kRest,
};

struct RegionOptions {
  std::int32_t count = 1;  // R requested; fewer come back where the mesh has too few vertices
  RegionMethod method = RegionMethod::kMotion;
  double motion_weight = 1.0;
  // Rounds of neighbour averaging of each region's indicator: how many rings
  // a border blends over. -1: max(2, round(sqrt(vertices / R) / 2)).
  std::int32_t blend_rings = -1;
};

// Parses "motion" or "rest"; false for anything else.
bool parse_region_method(const std::string& name, RegionMethod* out);
const char* region_method_name(RegionMethod method);

// Computes the regions of `model` (its rest pose and examples) and installs
// them (ShellModel::set_regions), the weights rounded to float as the asset
// stores them. count 1, or a model without examples, leaves one region.
// Deterministic: the same model gives the same regions on every machine.
Status assign_regions(const RegionOptions& options, ShellModel* model);

}  // namespace shellik::baker

// The project's bar as the bake tests use it: the top ring is the handle
// "top" (handle 0) and, when asked, the bottom ring is frozen as "bottom"
// (handle 1); one level of 150 vertices. Header-only: only tests that link
// the baker include it.
#pragma once

#include "shellik/baker/bake.h"
#include "shellik/content/selection.h"

namespace shellik::testing {

inline baker::BakeDescription bar_description(const PoseSet& bar, bool frozen_bottom = true) {
  baker::BakeDescription d;
  d.levels = {150};
  d.handles = {{"top", content::vertices_with_axis_coord_above(bar.rest, Vec3::UnitZ(), 3.99), "", 1, "", false}};
  if (frozen_bottom)
    d.handles.push_back({"bottom", content::vertices_with_axis_coord_below(bar.rest, Vec3::UnitZ(), 0.01), "", 1, "", true});
  return d;
}

}  // namespace shellik::testing

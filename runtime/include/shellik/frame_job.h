// One character's whole frame as a plain job (ozz-animation style): fill the
// fields, validate(), run(). The library starts no threads; an engine runs
// jobs of different instances on as many threads as it likes.
#pragma once

#include <span>

#include "shellik/export.h"
#include "shellik/instance.h"

namespace shellik {

struct SHELLIK_API FrameJob {
  Instance* instance = nullptr;
  std::span<const HandleTarget> targets;  // handles to move this frame (others stay)
  std::span<const double> alpha;          // fixed-α instances: one per example; else empty
  // The iteration budget is settings.max_iterations: one per frame by default.
  SolveSettings settings = frame_settings();
  // Optional: the render mesh (both render_vertex_count, or both empty to skip
  // the CPU upsampler, e.g. when the GPU pass does it).
  std::span<Float3> positions;
  std::span<Float3> normals;
  // With positions empty, on a kFast instance: run the fast upsampler's
  // phase 1 after the solve, so that the engine can run phases 2 and 3 over
  // ranges on its threads (Instance::upsample_positions_job, ..._normals_job).
  bool prepare_ranges = false;

  SolveResult result;  // out

  Status validate() const;
  // validate(), then the checks of set_targets and solve, all before anything
  // changes (a refused job leaves the instance bit-identical); then
  // set_targets, solve, upsample (the instance's CpuUpsampler) or phase 1.
  // Returns result.status.
  Status run();
};

}  // namespace shellik

// A crowd of characters of one asset as one job that an engine's own job
// system spreads over its threads (issue 24): fill the members, validate(),
// then run_range(r) for every r in [0, range_count()) on any threads, in any
// order, each range once. The library starts no threads and allocates
// nothing per frame.
//
// Level of detail and update rate, the policy an engine can use for far
// characters:
//   - a coarser level: create the far characters' Instances at a coarser
//     InstanceConfig::level (a CrowdJob holds one level; run one job per
//     level, or move a character between jobs when it crosses a distance);
//   - a lower rate: CrowdMember::update_interval = N solves the member on
//     every Nth frame of the crowd only (frame % N == phase % N). On the
//     others it is carried: its instance, its frames and its render buffers
//     are left exactly as the last solve left them, and it costs nothing.
//     Give the members of one interval different phases, so that each frame
//     solves an even share of them. In the dynamic mode (settings.dynamics)
//     such a member takes one step of N crowd frames (dynamics.time_step ×
//     N), so its motion keeps the crowd's time.
// Measured (BENCHMARKS.md, "Crowds: CrowdJob and update rate"): solving every
// other frame with the poses carried in between costs the in-house truth
// sets a few tenths of a percent of the diagonal, mean.
//   - the shadow at rest: settings.shadow_rest = 16 (solver.h) skips the
//     shadow's second factorisation while it has nothing to find, with every
//     recovery test unchanged: 1.46 factorisations a frame instead of 2 on a
//     galloping crowd (BENCHMARKS.md, "Crowds: frame fit in lanes, the
//     shadow at rest").
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "shellik/export.h"
#include "shellik/instance.h"

namespace shellik {

// One character of a crowd, owned by the engine (an array of them, one per
// Instance, kept from frame to frame).
struct SHELLIK_API CrowdMember {
  Instance* instance = nullptr;
  std::span<const HandleTarget> targets;  // handles to move this frame (others stay)
  // Optional: the render mesh (both render_vertex_count, or both empty).
  std::span<Float3> positions;
  std::span<Float3> normals;
  std::uint32_t update_interval = 1;  // solve every Nth crowd frame, 1 ..< kMaxUpdateInterval
  std::uint32_t phase = 0;            // on frames where frame % N == phase % N

  // Out, each run: whether this frame solved the member (false: carried),
  // and the solve's result (left as it was on a carried frame).
  bool solved = false;
  SolveResult result;

  static constexpr std::uint32_t kMaxUpdateInterval = 64;
};

struct SHELLIK_API CrowdJob {
  std::span<CrowdMember> members;
  SolveSettings settings = frame_settings();  // every member's (one per frame by default)
  std::uint64_t frame = 0;                    // the crowd's frame number: who solves (update_interval)
  std::uint32_t members_per_range = 1;        // the grain an engine's scheduler gets

  // At most this many members a job (a larger crowd is several jobs):
  // validate()'s distinctness check compares every pair, ~0.5 M pointer
  // compares at the cap, without allocating.
  static constexpr std::size_t kMaxMembers = 1024;

  // 1 ≤ members ≤ kMaxMembers; every member has an instance, distinct from
  // the others' (two ranges must never share one), of one asset and one
  // level; update intervals in [1, kMaxUpdateInterval]; span sizes;
  // members_per_range ≥ 1; the settings (as Instance::validate_solve).
  Status validate() const;
  // validate()'s checks of one member against the first (`first` may be
  // `member`): an instance of first's asset and level, the interval, the
  // spans and the settings. The pairwise distinctness check is the caller's.
  // For wrappers whose members are not CrowdMembers (the C interface).
  static Status validate_member(const CrowdMember& member, std::size_t index, const CrowdMember& first,
                                const SolveSettings& settings);
  // The settings member `index` solves with: `settings` with its shadow
  // staggered by the index (SolveSettings::shadow_phase: with an interval of
  // S, 1/S of the crowd's shadows step each frame; interval 1: unchanged).
  // For wrappers that run members one at a time (the C interface).
  static SolveSettings member_settings(const SolveSettings& settings, std::size_t index);
  std::uint32_t range_count() const;
  // The members of range r: each solved or carried, as its update interval
  // says, each with FrameJob's rule (a member whose targets or settings are
  // refused is left bit-identical and its result.status says why; the others
  // run on). Returns the first member's failure in the range, else ok.
  // Call validate() once per frame before the ranges: run_range checks only
  // what each member's FrameJob checks, and its interval.
  Status run_range(std::uint32_t range);
  // validate(), then every range on the calling thread.
  Status run();
};

}  // namespace shellik

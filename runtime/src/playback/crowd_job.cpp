#include "shellik/crowd_job.h"

#include <algorithm>

#include "shellik/frame_job.h"

namespace shellik {
namespace {

// Member `index`'s frame job, its shadow staggered (CrowdJob::member_settings).
FrameJob frame_job_of(const CrowdMember& member, std::size_t index, const SolveSettings& settings) {
  FrameJob job;
  job.instance = member.instance;
  job.targets = member.targets;
  job.settings = CrowdJob::member_settings(settings, index);
  // In the dynamic mode a member at a lower rate steps over all the crowd
  // frames since its last solve, not one: its motion keeps the crowd's time.
  if (settings.dynamics.mass > 0.0 && member.update_interval > 1)
    job.settings.dynamics.time_step = settings.dynamics.time_step * member.update_interval;
  job.positions = member.positions;
  job.normals = member.normals;
  return job;
}

}  // namespace

SolveSettings CrowdJob::member_settings(const SolveSettings& settings, std::size_t index) {
  SolveSettings staggered = settings;
  if (settings.shadow_interval > 1)
    staggered.shadow_phase = static_cast<std::int32_t>((static_cast<std::size_t>(settings.shadow_phase) + index) %
                                                       static_cast<std::size_t>(settings.shadow_interval));
  return staggered;
}

Status CrowdJob::validate_member(const CrowdMember& member, std::size_t index, const CrowdMember& first,
                                 const SolveSettings& settings) {
  if (member.instance == nullptr || first.instance == nullptr)
    return Status::error(ErrorCode::kInvalidArgument, "no instance");
  if (&member.instance->asset() != &first.instance->asset() || member.instance->level() != first.instance->level())
    return Status::error(ErrorCode::kInvalidArgument,
                         "plays another asset or level than member 0 (level %u against %u): one job per asset and "
                         "level", member.instance->level(), first.instance->level());
  if (member.update_interval == 0 || member.update_interval > CrowdMember::kMaxUpdateInterval)
    return Status::error(ErrorCode::kInvalidArgument, "update_interval %u, expected 1 to %u", member.update_interval,
                         CrowdMember::kMaxUpdateInterval);
  // The member's own spans and its settings (its own step), as its frame job checks them.
  const FrameJob job = frame_job_of(member, index, settings);
  if (Status s = job.validate(); !s.ok()) return s;
  return member.instance->validate_solve(job.settings);
}

Status CrowdJob::validate() const {
  if (members.empty()) return Status::error(ErrorCode::kInvalidArgument, "crowd job: no members");
  if (members.size() > kMaxMembers)
    return Status::error(ErrorCode::kInvalidArgument, "crowd job: %zu members; at most %zu a job (split the crowd)",
                         members.size(), kMaxMembers);
  if (members_per_range == 0) return Status::error(ErrorCode::kInvalidArgument, "crowd job: members_per_range is 0");
  for (std::size_t m = 0; m < members.size(); ++m) {
    if (Status s = validate_member(members[m], m, members[0], settings); !s.ok())
      return Status::error(s.code(), "crowd job: member %zu: %s", m, s.message());
    // Two members on one instance would race when their ranges run on two
    // threads: refused, every pair compared (kMaxMembers bounds the cost).
    for (std::size_t o = 0; o < m; ++o)
      if (members[o].instance == members[m].instance)
        return Status::error(ErrorCode::kInvalidArgument, "crowd job: members %zu and %zu share one instance", o, m);
  }
  return Status::ok_status();
}

std::uint32_t CrowdJob::range_count() const {
  if (members_per_range == 0) return 0;
  return static_cast<std::uint32_t>((members.size() + members_per_range - 1) / members_per_range);
}

Status CrowdJob::run_range(std::uint32_t range) {
  if (range >= range_count())
    return Status::error(ErrorCode::kInvalidArgument, "crowd job: range %u of %u", range, range_count());
  const std::size_t begin = static_cast<std::size_t>(range) * members_per_range;
  const std::size_t end = std::min(members.size(), begin + members_per_range);
  Status first_failure = Status::ok_status();
  for (std::size_t m = begin; m < end; ++m) {
    CrowdMember& member = members[m];
    Status s = Status::ok_status();
    if (member.update_interval == 0 || member.update_interval > CrowdMember::kMaxUpdateInterval) {
      // validate() refuses it; without it, refuse the member, not divide by 0.
      member.solved = false;
      s = Status::error(ErrorCode::kInvalidArgument, "update_interval %u, expected 1 to %u", member.update_interval,
                        CrowdMember::kMaxUpdateInterval);
      member.result = SolveResult{};
      member.result.status = s;
    } else {
      member.solved = frame % member.update_interval == member.phase % member.update_interval;
      if (!member.solved) continue;  // carried: instance, frames and buffers as the last solve left them
      FrameJob job = frame_job_of(member, m, settings);
      s = job.run();
      member.result = job.result;
    }
    if (!s.ok() && first_failure.ok())
      first_failure = Status::error(s.code(), "crowd job: member %zu: %s", m, s.message());
  }
  return first_failure;
}

Status CrowdJob::run() {
  if (Status s = validate(); !s.ok()) return s;
  Status first_failure = Status::ok_status();
  for (std::uint32_t r = 0; r < range_count(); ++r) {
    const Status s = run_range(r);
    if (!s.ok() && first_failure.ok()) first_failure = s;
  }
  return first_failure;
}

}  // namespace shellik

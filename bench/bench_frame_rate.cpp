// bench_frame_rate: is the dynamic mode's motion the same at every frame
// rate (issue 25)? The build's creature (its ears and tail painted, content/)
// gallops on its own track for a few seconds at 30, 60, 120 and 240 Hz in
// the dynamic mode; each ear tip's and the tail tip's render positions are
// compared with the 240 Hz run's at the times every rate shares (every
// 1/30 s). A deviation is given in % of the tip's amplitude at 240 Hz: the
// largest distance of its trajectory from its mean, and, stricter, of the
// secondary motion alone (the dynamic tip against the quasi-static tip at
// 240 Hz). Rows with max_step 1/240 s (a fixed internal step) and 0 (one
// implicit step a frame); with the handles on the track sampled at each
// rate (input "track": what a game gives) and on the track's 1/30 s samples,
// linear between, at every rate (input "30 Hz": the same handle path, so the
// rows measure the solver alone). Not a timing benchmark.
//
//   bench_frame_rate [--mass M] [--damping D] [--seconds S] [--level L] [--shadow N] [--iterations K]
//
// --shadow: SolveSettings::shadow_interval (default: the library's; 0 off);
// --iterations: Gauss–Newton iterations a frame (default 1, a game frame).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "shellik/asset.h"
#include "shellik/content/creature.h"
#include "shellik/content/track.h"
#include "shellik/frame_job.h"
#include "shellik/instance.h"

namespace {

using namespace shellik;

struct Tips {
  std::vector<std::vector<Vec3>> at;  // per sample (every 1/30 s), per tip
  std::int32_t shadow_takes = 0, teleports = 0, restarts = 0;
};

std::vector<unsigned char> read_file(const std::filesystem::path& path) {
  std::vector<unsigned char> bytes;
  if (FILE* f = std::fopen(path.string().c_str(), "rb")) {
    unsigned char buffer[1 << 16];
    for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, f)) > 0;) bytes.insert(bytes.end(), buffer, buffer + n);
    std::fclose(f);
  }
  return bytes;
}

// Plays `seconds` of the gallop at `rate` Hz and samples the tips every 1/30 s.
Status play(const Asset& asset, std::uint32_t level, const content::Track& track, std::span<const std::int32_t> tips,
            double rate, double mass, double damping, double max_step, double seconds, std::int32_t shadow, bool keys_30,
            std::int32_t iterations, Tips* out) {
  InstanceConfig config;
  config.level = level;
  std::unique_ptr<Instance> instance;
  if (Status s = Instance::create(asset, config, &instance); !s.ok()) return s;
  std::vector<Float3> positions(asset.render_vertex_count());
  const auto frames = static_cast<std::int32_t>(std::lround(seconds * rate));
  const auto per_sample = static_cast<std::int32_t>(std::lround(rate / 30.0));
  for (std::int32_t f = 0; f <= frames; ++f) {
    const double t = f / rate;
    std::vector<HandleTarget> targets;
    for (const content::HandleTrack& h : track.handles) {
      HandleTarget target;
      target.handle = asset.find_handle(h.handle);
      if (keys_30) {  // the track sampled every 1/30 s, linear between: the same path at every rate
        const double k = std::floor(t * 30.0 + 1e-9), u = t * 30.0 - k;
        const Vec3 a = content::evaluate_point_track(h.keys, track.loop, track.interpolation, k / 30.0);
        const Vec3 b = content::evaluate_point_track(h.keys, track.loop, track.interpolation, (k + 1.0) / 30.0);
        target.point = (1.0 - u) * a + u * b;
      } else {
        target.point = content::evaluate_point_track(h.keys, track.loop, track.interpolation, t);
      }
      targets.push_back(target);
    }
    FrameJob job;
    job.instance = instance.get();
    job.targets = targets;
    job.positions = positions;
    job.settings.max_iterations = iterations;
    if (shadow >= 0) job.settings.shadow_interval = shadow;
    // The first frame places the creature at rest on the track's start, as a
    // game spawns it: converged and quasi-static, so that no rate starts with
    // the jump from the rest pose as a velocity.
    if (f == 0) job.settings = SolveSettings{};
    if (f > 0) job.settings.dynamics.mass = mass;
    job.settings.dynamics.damping = damping;
    job.settings.dynamics.time_step = 1.0 / rate;
    job.settings.dynamics.max_step = max_step;
    if (Status s = job.run(); !s.ok()) return s;
    out->shadow_takes += job.result.took_shadow ? 1 : 0;
    out->teleports += job.result.teleported ? 1 : 0;
    out->restarts += job.result.restarted ? 1 : 0;
    if (f % per_sample != 0) continue;
    std::vector<Vec3> at;
    for (std::int32_t v : tips) {
      const Float3& p = positions[static_cast<std::size_t>(v)];
      at.emplace_back(p.x, p.y, p.z);
    }
    out->at.push_back(std::move(at));
  }
  return Status::ok_status();
}

// The largest distance of tip `k`'s trajectory from its time mean.
double amplitude(const Tips& tips, std::size_t k) {
  Vec3 mean = Vec3::Zero();
  for (const auto& s : tips.at) mean += s[k];
  mean /= static_cast<double>(tips.at.size());
  double a = 0;
  for (const auto& s : tips.at) a = std::max(a, (s[k] - mean).norm());
  return a;
}

double largest_gap(const Tips& a, const Tips& b, std::size_t k) {
  double d = 0;
  for (std::size_t i = 0; i < std::min(a.at.size(), b.at.size()); ++i) d = std::max(d, (a.at[i][k] - b.at[i][k]).norm());
  return d;
}

}  // namespace

int main(int argc, char** argv) {
  double mass = 3.0, damping = 3.0, seconds = 3.0;
  std::uint32_t level = 0;
  std::int32_t shadow = -1;  // the library's default
  std::int32_t iterations = 1;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string arg = argv[i];
    if (arg == "--mass") mass = std::atof(argv[i + 1]);
    else if (arg == "--damping") damping = std::atof(argv[i + 1]);
    else if (arg == "--seconds") seconds = std::atof(argv[i + 1]);
    else if (arg == "--level") level = static_cast<std::uint32_t>(std::atoi(argv[i + 1]));
    else if (arg == "--shadow") shadow = std::atoi(argv[i + 1]);
    else if (arg == "--iterations") iterations = std::atoi(argv[i + 1]);
    else {
      std::fprintf(stderr, "usage: bench_frame_rate [--mass M] [--damping D] [--seconds S] [--level L] [--shadow N] [--iterations K]\n");
      return 1;
    }
  }
  const std::filesystem::path path = std::filesystem::path(SHELLIK_CONTENT_DIR) / "creature.shk";
  const std::vector<unsigned char> bytes = read_file(path);
  Asset asset;
  if (Status s = Asset::open(std::as_bytes(std::span(bytes)), &asset); !s.ok()) {
    std::fprintf(stderr, "bench_frame_rate: %s: %s (build the content first)\n", path.string().c_str(), s.message());
    return 1;
  }
  if (level >= asset.level_count()) {
    std::fprintf(stderr, "bench_frame_rate: level %u of %u\n", level, asset.level_count());
    return 1;
  }
  // The same creature the build made (deterministic): its track and its tips.
  const content::Creature creature = content::make_creature();
  const content::Track track = content::make_gallop_track(creature);
  std::int32_t tail_tip = 0;
  for (std::size_t v = 0; v < creature.poses.rest.size(); ++v)
    if (creature.poses.rest[v].z() < creature.poses.rest[static_cast<std::size_t>(tail_tip)].z())
      tail_tip = static_cast<std::int32_t>(v);
  const std::vector<std::int32_t> tips = {creature.ear_tips[0], creature.ear_tips[1], tail_tip};
  const char* names[] = {"left ear tip", "right ear tip", "tail tip"};

  std::printf("creature level %u (%d shell vertices), mass %g, damping %g /s, %g s of the gallop, samples every 1/30 s\n",
              level, asset.level(level).model.vertex_count(), mass, damping, seconds);
  Tips quasi_static;
  if (Status s = play(asset, level, track, tips, 240.0, 0.0, damping, 0.0, seconds, shadow, false, iterations, &quasi_static); !s.ok()) {
    std::fprintf(stderr, "bench_frame_rate: %s\n", s.message());
    return 1;
  }
  std::printf("%-14s %-8s %-9s %6s %10s %10s %10s %12s %6s\n", "tip", "input", "max_step", "rate", "gap", "% of ampl.", "% of swing",
              "ampl./swing", "takes");
  for (const bool keys_30 : {false, true})
  for (const double max_step : {1.0 / 240.0, 0.0}) {
    Tips reference;
    if (Status s = play(asset, level, track, tips, 240.0, mass, damping, max_step, seconds, shadow, keys_30, iterations, &reference); !s.ok()) {
      std::fprintf(stderr, "bench_frame_rate: %s\n", s.message());
      return 1;
    }
    for (const double rate : {30.0, 60.0, 120.0}) {
      Tips run;
      if (Status s = play(asset, level, track, tips, rate, mass, damping, max_step, seconds, shadow, keys_30, iterations, &run); !s.ok()) {
        std::fprintf(stderr, "bench_frame_rate: %s\n", s.message());
        return 1;
      }
      for (std::size_t k = 0; k < tips.size(); ++k) {
        const double a = amplitude(reference, k), swing = largest_gap(reference, quasi_static, k);
        const double gap = largest_gap(run, reference, k);
        std::printf("%-14s %-8s %-9s %6.0f %10.2e %10.2f %10.2f %5.3f/%5.3f %3d/%-3d\n", names[k],
                    keys_30 ? "30 Hz" : "track", max_step > 0 ? "1/240" : "0",
                    rate, gap, 100.0 * gap / a, 100.0 * gap / swing, a, swing, run.shadow_takes + run.restarts + run.teleports, reference.shadow_takes + reference.restarts + reference.teleports);
      }
    }
  }
  return 0;
}

// Fidelity against ground truth (issue 12): how close does example-driven
// posing land to the true pose, on real motion where every frame is known?
//
//   truth clip (every frame of a skinned clip or morph cycle)
//     → a few evenly spaced frames become the examples (baked in memory)
//     → per frame: the true foot positions drive the runtime (Instance)
//     → the upsampled render mesh is compared with the true frame
//
// beside two references measured on the same frames:
//   linear blend   the examples blended with weights fitted to the feet by
//                  least squares: the plainest thing a user could do instead;
//   oracle         the weights that best fit the true frame's edge lengths and
//                  dihedral angles, then the shell solved with those weights
//                  fixed: what the representation can do with a perfect α.
//
// Errors are vertex distances on the render mesh in % of the rest pose's
// bounding-box diagonal, unaligned and after the best rigid motion onto the
// true frame ("aligned": the shape alone). Unaligned minus aligned is the
// placement. A hard handle is met by construction, so foot error is no
// measure of quality and is not reported.
//
// Offline code (it bakes): allocates freely, deterministic.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "shellik/baker/bake.h"
#include "shellik/instance.h"
#include "shellik/pose_set.h"
#include "shellik/solver.h"
#include "shellik/status.h"

namespace shellik::baker {

// A motion with its truth: mesh.rest and mesh.triangles are the render mesh,
// mesh.examples[f] the true pose of frame f (render vertices), in order.
struct TruthClip {
  std::string name;
  PoseSet mesh;
  double fps = 24.0;
};

// Every frame of a skinned clip at `fps` over [start, end): a cycle's last
// key repeats its first, so the end is left out. Rest: the scene pose.
Status load_truth_skinned(const std::string& path, const std::string& clip, double fps, TruthClip* out);
// A glTF pose set (morph targets) whose targets are the frames, in order.
Status load_truth_morph(const std::string& path, TruthClip* out);

// Frames round(i · n / count), i = 0 .. count − 1: evenly spaced over a cycle.
std::vector<std::int32_t> evenly_spaced_frames(std::int32_t frame_count, std::int32_t count);

// More handles than the feet, taken from the truth (issue 22): point handles
// on render vertices (a head, hands) and/or a patch on its best rigid motion
// per frame (the hips), hard or soft.
struct ExtraHandles {
  std::string name;                      // the rows' handles column: "feet+<name>"
  std::vector<std::int32_t> points;      // render vertices, one point handle each
  std::vector<std::int32_t> rigid_patch; // render vertices of one rigid handle (empty: none)
  double weight = HandleTarget::kHard;   // kHard, or a soft weight (HandleTarget::weight) for every one
};

// A game's playback, not the clip as authored (issue 22): each played frame
// is a frame of the clip (or -1: the handles at rest), scored against its own
// true frame.
struct PlaybackScript {
  std::string name;
  std::vector<std::int32_t> frames;
  // The update rate (issue 24; CrowdMember::update_interval): solve every
  // Nth played frame only; on the others the character is carried (its last
  // solved pose, as CrowdJob leaves it) or, with extrapolate, its render
  // positions moved on along their last step, p1 + (p1 - p0) · k / N (what
  // an engine can do with two buffers). Scored against its own true frame
  // either way.
  std::int32_t solve_every = 1;
  bool extrapolate = false;
};
// rest then a jump into the clip; cuts to other phases; a reversal; 0.5x and
// 2x speed; dropped frames; the clean cycle at half the update rate, carried
// and extrapolated. Each at least two cycles long.
std::vector<PlaybackScript> stress_scripts(std::int32_t frame_count);

struct FidelitySetup {
  std::vector<std::int32_t> example_frames;  // the frames that become the examples
  std::vector<std::int32_t> feet;            // render vertices, one point handle each
  // Render vertices of a torso patch, driven by its true rigid motion (the
  // "feet + root" rows); empty: no such rows.
  std::vector<std::int32_t> root_patch;
  std::vector<std::int32_t> levels;          // bake levels (empty: the baker's default)
  std::int32_t loops = 2;                    // warm playback runs the cycle this often
  bool oracle = true;                        // measure the oracle rows (a solve per frame)
  std::vector<ExtraHandles> extra_handles;   // "feet+<name>" rows, cold and warm
  bool stress = true;                        // the stress_scripts rows (warm, feet)
  // The solver's settings: cold rows (solved to convergence) and warm rows
  // (one game frame each). Defaults: the library's.
  SolveSettings cold_settings{};
  SolveSettings warm_settings = frame_settings();
  // The dynamic mode's rows (issue 25): the clean playback again, warm, with
  // warm_settings and these dynamics, one frame a time step (time_step is
  // set to 1 / TruthClip::fps). Mass 0: no such rows.
  SolveSettings::Dynamics dynamics{};
  // Regions (issue 31): the bake's BakeDescription::regions and
  // region_method. With more than one region the oracle rows come twice:
  // "oracle" (one α for the body, every region given it) and
  // "oracle regional" (each region's α fitted to the true frame's features).
  std::int32_t regions = 1;
  std::string region_method = "motion";
  std::int32_t region_blend_rings = -1;
};

// Mean over the held-out frames of each frame's mean vertex error, and the
// largest vertex error of any held-out frame, both in % of the diagonal.
struct ErrorStats {
  double mean = 0, max = 0, aligned_mean = 0, aligned_max = 0;
  // Where `max` is: the frame and the render vertex (-1: no held-out frame).
  // A technical artist's first question: which part of the body is off.
  std::int32_t max_frame = -1, max_vertex = -1;
};

struct FidelityRow {
  std::string method;   // "shellik", "oracle", "linear blend"
  // "cold": every frame from a fresh start, converged; "warm": game playback;
  // "dynamic": game playback in the dynamic mode (FidelitySetup::dynamics);
  // a PlaybackScript's name: warm playback of that script.
  std::string start;
  std::string handles;  // "feet" or "feet+root"
  std::int32_t loop = 1;
  std::int32_t level = 0;
  std::int32_t level_vertices = 0;
  std::int32_t regions = 1;  // the level's region count (1: one global α)
  ErrorStats held_out;
  double example_max = 0;      // largest vertex error at the example frames (% of the diagonal)
  double mean_iterations = 0;  // Gauss–Newton iterations per frame (shellik, oracle)
  std::int32_t restarts = 0;   // frames that restarted from the fitted blend (shellik warm)
  std::int32_t shadow_takes = 0;  // frames that took the shadow (SolveResult::took_shadow)
  std::int32_t alarms = 0;        // frames whose warm pose was far above the shadow (far_above_reference)
  // Mean end energy over the held-out frames, without the α regulariser
  // (stretch + bend + anchor: the same function for cold and warm rows);
  // −1 for the linear blend. Lower is not nearer the truth (docs/DECISIONS.md).
  double held_out_energy = -1.0;
  std::vector<double> frame_mean;  // per frame (all frames, examples included) of this row's loop
};

struct FidelityReport {
  std::string set;
  std::int32_t frames = 0, render_vertices = 0;
  std::vector<std::int32_t> example_frames;
  std::vector<FidelityRow> rows;
};

// Bakes the examples (FidelitySetup::levels, handles "foot_0".. and "root"),
// then measures, at every level: the linear blend; shellik cold and warm
// (every loop), with the feet and (root_patch non-empty) feet + root; the
// oracle (cold, with the feet); the dynamic mode (warm, with the feet) when
// FidelitySetup::dynamics has a mass. The solver runs with its defaults.
Status measure_fidelity(const TruthClip& truth, const FidelitySetup& setup, FidelityReport* out);

// Render-mesh error of one pose against the truth, in % of `diagonal`.
struct PoseError {
  double mean = 0, max = 0;
  std::int32_t max_vertex = -1;  // the render vertex with the largest error
};
PoseError pose_error(std::span<const Vec3> pose, std::span<const Vec3> truth, double diagonal);
PoseError aligned_pose_error(std::span<const Vec3> pose, std::span<const Vec3> truth, double diagonal);
// The examples blended with weights fitted to `targets` at `vertices` (least
// squares with a 1e-3 ridge for conditioning): the baseline's pose.
std::vector<Vec3> fitted_linear_blend(const PoseSet& examples, std::span<const std::int32_t> vertices,
                                      std::span<const Vec3> targets);

// One table per report: a header line, then one line per row.
std::string fidelity_table(const FidelityReport& report);
// Every row of the reports as one JSON array of objects (bench_fidelity
// --json): set, level, level_vertices, method, start, handles, script,
// regions, loop, mean, max, aligned_mean, aligned_max, iterations, energy,
// and `default: true` where `is_default(report, row)` says so.
std::string fidelity_json(const std::vector<FidelityReport>& reports,
                          const std::function<bool(const FidelityReport&, const FidelityRow&)>& is_default);

}  // namespace shellik::baker

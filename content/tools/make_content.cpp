// shellik-make-content OUT_DIR [-q]
//
// Writes the project's own content into OUT_DIR, the way an artist's export
// would hand it to the baker: for each of creature, bar, helix, gallop and flag
//   NAME.glb         the rest mesh and one morph target per example pose
//   NAME.bake.json   the bake description (levels, handles, frozen regions)
//   NAME.track.json  a looping track of handle targets for the demo
// and creature_gallop.glb, the creature's true gallop (Creature::gallop): the
// rest mesh and one morph target per frame, named gallop_00, gallop_01, ...
// gallop is the creature again, its examples four frames of that gallop and
// its track the true feet: the content whose every frame has a truth. flag
// is the seed's flag (content/flag.h): fourteen frames of a cloth simulation
// in wind, the corners as handles, the track a walk; flag_wind.glb and
// flag_wind.track.json are every simulated frame and the corners' paths.
// The build then runs shellik-bake on each asset (content/CMakeLists.txt). Every
// file is written atomically, and the same program writes the same bytes.
// Exit codes: 0 done, 1 bad arguments, 2 a file could not be written or the
// content failed its own checks.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "shellik/baker/asset_writer.h"
#include "shellik/baker/export_gltf.h"
#include "shellik/content/creature.h"
#include "shellik/content/flag.h"
#include "shellik/content/selection.h"
#include "shellik/content/shapes.h"
#include "shellik/content/track.h"
#include "shellik/shell_model.h"

namespace {

using shellik::Status;

struct Handle {
  std::string name;
  std::vector<std::int32_t> vertices;
  bool frozen = false;
};

std::string bake_description_json(const std::vector<std::int32_t>& levels, const std::vector<Handle>& handles,
                                  const std::string& inertia_attribute) {
  std::string out = "{\n  \"levels\": [";
  for (std::size_t i = 0; i < levels.size(); ++i) out += (i ? ", " : "") + std::to_string(levels[i]);
  out += "],\n  \"handles\": [";
  for (std::size_t h = 0; h < handles.size(); ++h) {
    out += h ? ",\n    {" : "\n    {";
    out += "\"name\": \"" + handles[h].name + "\", ";
    if (handles[h].frozen) out += "\"frozen\": true, ";
    out += "\"vertices\": [";
    for (std::size_t i = 0; i < handles[h].vertices.size(); ++i)
      out += (i ? ", " : "") + std::to_string(handles[h].vertices[i]);
    out += "]}";
  }
  out += "\n  ]";
  if (!inertia_attribute.empty()) out += ",\n  \"inertia_attribute\": \"" + inertia_attribute + "\"";
  out += "\n}\n";
  return out;
}

Status write_text(const std::filesystem::path& path, const std::string& text) {
  return shellik::baker::write_file_atomically(path.string(), std::as_bytes(std::span(text.data(), text.size())));
}

// Writes NAME.glb, NAME.bake.json and NAME.track.json.
bool write_asset(const std::filesystem::path& dir, const std::string& name, const shellik::PoseSet& poses,
                 const std::vector<std::int32_t>& levels, const std::vector<Handle>& handles,
                 const shellik::content::Track& track,
                 std::span<const shellik::baker::PaintedAttribute> paint = {}) {
  shellik::ShellModel model;  // the content's own check: a valid shell with its examples
  if (Status s = shellik::ShellModel::build(poses, &model); !s.ok()) {
    std::fprintf(stderr, "shellik-make-content: %s is not a valid shell: %s\n", name.c_str(), s.message());
    return false;
  }
  Status s = shellik::baker::export_pose_set_glb(poses, paint, (dir / (name + ".glb")).string());
  // A paint named _INERTIA is the dynamic mode's (issue 25): the bake stores it.
  const bool inertia = std::any_of(paint.begin(), paint.end(), [](const auto& a) { return a.first == "_INERTIA"; });
  if (s.ok()) s = write_text(dir / (name + ".bake.json"), bake_description_json(levels, handles, inertia ? "_INERTIA" : ""));
  if (s.ok()) s = write_text(dir / (name + ".track.json"), shellik::content::track_to_json(track));
  if (!s.ok()) {
    std::fprintf(stderr, "shellik-make-content: %s\n", s.message());
    return false;
  }
  return true;
}

// A truth clip as a pose set: the rest mesh and each frame a morph target,
// named PREFIX_00, PREFIX_01, ... (at least `digits` digits).
shellik::PoseSet frames_as_pose_set(const shellik::PoseSet& mesh, const std::vector<std::vector<shellik::Vec3>>& frames,
                                    const char* prefix, int digits) {
  shellik::PoseSet out;
  out.rest = mesh.rest;
  out.triangles = mesh.triangles;
  out.examples = frames;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    char name[48];
    std::snprintf(name, sizeof name, "%s_%0*zu", prefix, digits, f);
    out.names.emplace_back(name);
  }
  return out;
}

// Writes creature_gallop.glb: the gallop's frames as morph targets of the
// rest mesh (not baked: it is the ground truth to compare a solve with).
bool write_gallop(const std::filesystem::path& dir, const shellik::content::Creature& creature) {
  const shellik::PoseSet gallop = frames_as_pose_set(creature.poses, creature.gallop, "gallop", 2);
  const std::filesystem::path path = dir / "creature_gallop.glb";
  if (Status s = shellik::baker::export_pose_set_glb(gallop, path.string()); !s.ok()) {
    std::fprintf(stderr, "shellik-make-content: %s\n", s.message());
    return false;
  }
  return true;
}

double ms_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

// Writes gallop.{glb,bake.json,track.json}: the asset whose truth is known in
// every frame. Its examples are four evenly spaced frames of the true gallop
// (0, 6, 12, 18 of 24), its handles the four feet, and its track the true
// feet at every frame (24 keys a second, Catmull–Rom through them, so at 24
// fps each frame's targets are the true frame's feet exactly). Played with
// --truth creature_gallop.glb, the demo then measures what shellik gets from
// the feet alone, beside the linear blend (README, issue 12).
bool write_gallop_asset(const std::filesystem::path& dir, const shellik::content::Creature& creature) {
  namespace content = shellik::content;
  const std::size_t frames = creature.gallop.size();
  if (frames < 4) return true;  // no gallop generated: nothing to write
  shellik::PoseSet all;
  all.rest = creature.poses.rest;
  all.triangles = creature.poses.triangles;
  all.examples = creature.gallop;
  all = shellik::baker::quantize_pose_set_for_gltf(all);  // what creature_gallop.glb holds
  shellik::PoseSet poses;
  poses.rest = all.rest;
  poses.triangles = all.triangles;
  for (std::size_t i = 0; i < 4; ++i) {
    const std::size_t f = i * frames / 4;
    char name[32];
    std::snprintf(name, sizeof name, "gallop_%02zu", f);
    poses.examples.push_back(all.examples[f]);
    poses.names.emplace_back(name);
  }
  std::vector<Handle> handles;
  content::Track track;
  track.loop = true;
  track.interpolation = content::TrackInterpolation::kCatmullRom;
  for (std::size_t foot = 0; foot < 4; ++foot) {
    const std::int32_t v = creature.feet[foot];
    handles.push_back({content::kFootHandleNames[foot], {v}, false});
    content::HandleTrack keys;
    keys.handle = content::kFootHandleNames[foot];
    for (std::size_t f = 0; f <= frames; ++f) {
      content::TrackKey key;
      key.t = static_cast<double>(f) / 24.0;
      key.p = all.examples[f % frames][static_cast<std::size_t>(v)];
      keys.keys.push_back(key);
    }
    track.handles.push_back(std::move(keys));
  }
  return write_asset(dir, "gallop", poses, {500, 150}, handles, track);
}

// Writes the seed's flag (issue 25): flag.{glb,bake.json,track.json}, the
// flag with its fourteen simulated examples, the four corners as handles and
// the walking track; and flag_wind.glb with flag_wind.track.json, every frame
// of the simulation (the truth, morph targets wind_000, ...) and the corners'
// simulated paths (30 keys a second, so at 30 fps each frame's targets are
// the true frame's corners): played with --truth flag_wind.glb, the demo
// scores the corners-only posing on frames it never saw.
bool write_flag(const std::filesystem::path& dir, const shellik::content::Flag& flag) {
  namespace content = shellik::content;
  if (flag.frames.empty()) {
    std::fprintf(stderr, "shellik-make-content: the flag simulation failed\n");
    return false;
  }
  std::vector<Handle> handles;
  for (std::size_t c = 0; c < 4; ++c) handles.push_back({content::kFlagCornerNames[c], {flag.corners[c]}, false});
  const shellik::PoseSet poses = shellik::baker::quantize_pose_set_for_gltf(flag.poses);
  if (!write_asset(dir, "flag", poses, {400, 150}, handles, content::make_flag_walk_track(flag))) return false;
  const shellik::PoseSet wind =
      shellik::baker::quantize_pose_set_for_gltf(frames_as_pose_set(flag.poses, flag.frames, "wind", 3));
  content::Track track;
  track.loop = false;
  track.interpolation = content::TrackInterpolation::kCatmullRom;
  for (std::size_t c = 0; c < 4; ++c) {
    content::HandleTrack keys;
    keys.handle = content::kFlagCornerNames[c];
    for (std::size_t f = 0; f < wind.examples.size(); ++f) {
      content::TrackKey key;
      key.t = static_cast<double>(f) / flag.fps;
      key.p = wind.examples[f][static_cast<std::size_t>(flag.corners[c])];
      keys.keys.push_back(key);
    }
    track.handles.push_back(std::move(keys));
  }
  Status s = shellik::baker::export_pose_set_glb(wind, (dir / "flag_wind.glb").string());
  if (s.ok()) s = write_text(dir / "flag_wind.track.json", content::track_to_json(track));
  if (!s.ok()) {
    std::fprintf(stderr, "shellik-make-content: %s\n", s.message());
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  std::string out_dir;
  bool quiet = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "-q" || arg == "--quiet") {
      quiet = true;
    } else if (arg == "-h" || arg == "--help") {
      std::printf("usage: shellik-make-content OUT_DIR [-q]\n");
      return 0;
    } else if (out_dir.empty() && !arg.empty() && arg[0] != '-') {
      out_dir = arg;
    } else {
      std::fprintf(stderr, "shellik-make-content: unexpected argument '%s'\nusage: shellik-make-content OUT_DIR [-q]\n",
                   arg.c_str());
      return 1;
    }
  }
  if (out_dir.empty()) {
    std::fprintf(stderr, "usage: shellik-make-content OUT_DIR [-q]\n");
    return 1;
  }
  const std::filesystem::path dir(out_dir);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (!std::filesystem::is_directory(dir)) {
    std::fprintf(stderr, "shellik-make-content: cannot create the folder '%s'\n", out_dir.c_str());
    return 2;
  }
  namespace content = shellik::content;
  using shellik::Vec3;

  // The creature: four feet driven, the back frozen.
  auto t = std::chrono::steady_clock::now();
  const content::Creature creature = content::make_creature();
  const double creature_ms = ms_since(t);
  {
    std::vector<Handle> handles;
    for (std::size_t f = 0; f < 4; ++f) handles.push_back({content::kFootHandleNames[f], {creature.feet[f]}, false});
    handles.push_back({"torso", creature.torso, true});
    const shellik::PoseSet poses = shellik::baker::quantize_pose_set_for_gltf(creature.poses);
    const std::vector<shellik::baker::PaintedAttribute> paint = {{"_INERTIA", creature.inertia}};
    if (!write_asset(dir, "creature", poses, {500, 150}, handles, content::make_gallop_track(creature), paint))
      return 2;
    if (!write_gallop(dir, creature)) return 2;
    if (!write_gallop_asset(dir, creature)) return 2;
  }
  if (!quiet)
    std::printf("shellik-make-content: creature: %zu vertices, %zu triangles, %zu examples, %zu gallop frames, "
                "generated in %.0f ms\n",
                creature.poses.rest.size(), creature.poses.triangles.size(), creature.poses.examples.size(),
                creature.gallop.size(), creature_ms);

  // The flag: its simulation, the walking asset and the truth.
  {
    t = std::chrono::steady_clock::now();
    const content::Flag flag = content::make_flag();
    const double flag_ms = ms_since(t);
    if (!write_flag(dir, flag)) return 2;
    if (!quiet)
      std::printf("shellik-make-content: flag: %zu vertices, %zu simulated frames, %zu examples, simulated in %.0f ms\n",
                  flag.poses.rest.size(), flag.frames.size(), flag.poses.examples.size(), flag_ms);
  }

  // The bar: bottom ring frozen, the top ring a region handle that bends it.
  {
    const content::BarParams params;
    const shellik::PoseSet bar = content::make_bar_pose_set(params);
    const double half_ring = 0.5 * params.length / (params.rings - 1);
    const auto bottom = content::vertices_with_axis_coord_below(bar.rest, Vec3::UnitZ(), half_ring);
    const auto top = content::vertices_with_axis_coord_above(bar.rest, Vec3::UnitZ(), params.length - half_ring);
    const content::Track track =
        content::make_rigid_reach_track("top", bar.rest, bar.examples[0], top, 1.0, 2.0, 16);  // towards bend_90
    if (!write_asset(dir, "bar", shellik::baker::quantize_pose_set_for_gltf(bar), {150},
                     {{"bottom", bottom, true}, {"top", top, false}}, track))
      return 2;
    if (!quiet) std::printf("shellik-make-content: bar: %zu vertices, %zu examples\n", bar.rest.size(), bar.examples.size());
  }

  // The helix: first ring frozen, the last ring twisted and pressed down.
  {
    const content::HelixParams params;
    const shellik::PoseSet helix = content::make_helix_pose_set(params);
    std::vector<std::int32_t> bottom, top;
    for (std::int32_t j = 0; j < params.segments; ++j) {
      bottom.push_back(j);
      top.push_back((params.rings - 1) * params.segments + j);
    }
    // Examples: stretch_1.3, compress_0.7, twist_90.
    const content::Track track =
        content::make_two_motion_track("top", helix.rest, helix.examples[2], helix.examples[1], top, 0.8, 4.0, 8);
    if (!write_asset(dir, "helix", shellik::baker::quantize_pose_set_for_gltf(helix), {150},
                     {{"bottom", bottom, true}, {"top", top, false}}, track))
      return 2;
    if (!quiet)
      std::printf("shellik-make-content: helix: %zu vertices, %zu examples\n", helix.rest.size(), helix.examples.size());
  }
  return 0;
}

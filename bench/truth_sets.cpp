#include "truth_sets.h"

#include <algorithm>
#include <filesystem>

#include "shellik/baker/import_assimp.h"
#include "shellik/content/creature.h"
#include "shellik/content/flag.h"
#include "shellik/content/selection.h"

namespace shellik::truth_sets {
namespace {

struct SharedSet {
  const char* name;
  const char* file;   // under the shared data folder
  const char* clip;
  bool quadruped;
  Vec3 up, forward_or_side;  // quadrupeds: forward; bipeds: the side axis
};

// Up and forward read off each file's rest pose (its bounding box and where
// the feet are); everything else is the same rule for every set.
const SharedSet kShared[] = {
    {"fox_run", "skinned/Fox.glb", "Run", true, Vec3::UnitY(), Vec3::UnitZ()},
    {"fox_walk", "skinned/Fox.glb", "Walk", true, Vec3::UnitY(), Vec3::UnitZ()},
    {"cesium_man_walk", "skinned/CesiumMan.glb", "animation_0", false, Vec3::UnitZ(), Vec3::UnitY()},
    {"greenman_move", "skinned/greenman.glb", "2_move", false, Vec3::UnitY(), Vec3::UnitX()},
};

// Truth sets from Assimp's own corpus (Debian's assimp-testmodels, issue 23):
// characters in the formats older pipelines hand over, read through the
// baker's Assimp path. MD2: every keyframe of one named animation; X: every
// frame of a skinned clip at 24 fps. Bipeds both: feet + hands.
constexpr const char* kAssimpModels = "/usr/share/assimp/models";
struct AssimpSet {
  const char* name;
  const char* file;   // under kAssimpModels
  const char* clip;   // an MD2 animation's name, or a clip
  bool keyframes;     // MD2: the animation's frames; else every frame at 24 fps
  Vec3 up, side;      // as the baker reads the file (glTF's frame)
};
const AssimpSet kAssimp[] = {
    {"sydney_md2_taunt", "MD2/sydney.md2", "taunt", true, Vec3::UnitY(), Vec3::UnitZ()},
    {"faerie_md2_salute", "MD2/faerie.md2", "salute", true, Vec3::UnitY(), Vec3::UnitZ()},
    {"epileptic_x", "X/BCN_Epileptic.X", "Epileptisch", false, Vec3::UnitZ(), Vec3::UnitX()},
};

const AssimpSet* find_assimp(const std::string& name) {
  for (const AssimpSet& s : kAssimp)
    if (name == s.name) return &s;
  return nullptr;
}

Status load_assimp_clip(const AssimpSet& s, baker::TruthClip* out) {
  baker::AssimpImportOptions options;
  options.samples.push_back(baker::ClipSample{s.clip, {}, s.keyframes ? 0 : 1, 24.0});
  PoseSet poses;
  const std::string path = (std::filesystem::path(kAssimpModels) / s.file).string();
  if (Status st = baker::import_pose_set_assimp(path, options, &poses, nullptr); !st.ok()) return st;
  if (!s.keyframes && poses.examples.size() > 1) poses.examples.pop_back();  // a cycle's end repeats its start
  out->name = s.name;
  out->mesh = std::move(poses);
  out->fps = 24.0;
  return Status::ok_status();
}

const SharedSet* find_shared(const std::string& name) {
  for (const SharedSet& s : kShared)
    if (name == s.name) return &s;
  return nullptr;
}

// More handles than the feet, from the truth (issue 22): the head (the
// highest vertex), the hands of a biped (the vertices farthest out on each
// side) and the hips as a soft rigid target (the torso patch, kHipsWeight).
constexpr double kHipsWeight = 1e3;

void finish_setup(TruthSet* set, const Vec3& up, const Vec3* side) {
  const auto frames = static_cast<std::int32_t>(set->clip.mesh.examples.size());
  set->setup.example_frames = baker::evenly_spaced_frames(frames, 4);
  const auto& rest = set->clip.mesh.rest;
  const auto n = static_cast<std::int32_t>(rest.size());
  set->setup.root_patch = torso_patch(rest, set->clip.mesh.triangles, std::max(6, n / 200));
  std::int32_t head = 0;
  for (std::int32_t v = 1; v < n; ++v)
    if (rest[static_cast<std::size_t>(v)].dot(up) > rest[static_cast<std::size_t>(head)].dot(up)) head = v;
  set->setup.extra_handles.push_back({"head", {head}, {}, HandleTarget::kHard});
  if (side != nullptr) {
    std::int32_t lo = 0, hi = 0;
    for (std::int32_t v = 1; v < n; ++v) {
      const double d = rest[static_cast<std::size_t>(v)].dot(*side);
      if (d < rest[static_cast<std::size_t>(lo)].dot(*side)) lo = v;
      if (d > rest[static_cast<std::size_t>(hi)].dot(*side)) hi = v;
    }
    set->setup.extra_handles.push_back({"hands", {lo, hi}, {}, HandleTarget::kHard});
  }
  set->setup.extra_handles.push_back({"hips~", {}, set->setup.root_patch, kHipsWeight});
}

// The seed's flag (issue 25): a simulated cloth flag in wind, its fourteen
// examples (Flag::example_frames) and the four corners as the handles ("feet"
// in the table), every other frame held out. One loop (the simulation is not
// a cycle), no stress scripts (they cut and reverse cycles). The dynamic
// rows' mass and damping were chosen on the validation run (seed 2,
// "flag_wind_validation"), not on the truth it is scored on
// (BENCHMARKS.md, "The flag").
constexpr double kFlagMass = 3e-5;
constexpr double kFlagDamping = 0.0;

Status load_flag(const std::string& name, std::uint32_t seed, TruthSet* set) {
  content::FlagParams params;
  params.seed = seed;
  content::Flag flag = content::make_flag(params);
  if (flag.frames.empty())
    return Status::error(ErrorCode::kInvalidArgument, "truth set %s: the flag simulation failed", name.c_str());
  set->clip.name = name;
  set->clip.fps = flag.fps;
  set->clip.mesh.rest = flag.poses.rest;
  set->clip.mesh.triangles = flag.poses.triangles;
  set->clip.mesh.examples = std::move(flag.frames);
  set->setup.example_frames = flag.example_frames;
  set->setup.feet.assign(flag.corners.begin(), flag.corners.end());
  set->setup.levels = {400, 150};  // the finest and the coarsest of the goal
  set->setup.loops = 1;
  set->setup.stress = false;
  set->setup.dynamics.mass = kFlagMass;
  set->setup.dynamics.damping = kFlagDamping;
  set->setup.dynamics.max_step = 1.0 / 240.0;
  return Status::ok_status();
}

}  // namespace

std::vector<std::string> names() {
  std::vector<std::string> out;
  for (const SharedSet& s : kShared) out.emplace_back(s.name);
  out.emplace_back("creature_gallop");
  for (const AssimpSet& s : kAssimp) out.emplace_back(s.name);
  out.emplace_back("flag_wind");
  out.emplace_back("flag_wind_validation");
  return out;
}

bool available(const std::string& name, const std::string& shared_data_dir) {
  if (name == "creature_gallop" || name == "flag_wind" || name == "flag_wind_validation") return true;
  if (const AssimpSet* a = find_assimp(name))
    return baker::is_assimp_input(a->file) && std::filesystem::exists(std::filesystem::path(kAssimpModels) / a->file);
  const SharedSet* s = find_shared(name);
  return s != nullptr && std::filesystem::exists(std::filesystem::path(shared_data_dir) / s->file);
}

Status load(const std::string& name, const std::string& shared_data_dir, TruthSet* out) {
  TruthSet set;
  if (name == "flag_wind" || name == "flag_wind_validation") {
    if (Status st = load_flag(name, name == "flag_wind" ? 1u : 2u, &set); !st.ok()) return st;
  } else if (name == "creature_gallop") {
    content::CreatureParams params;
    params.edge_length = 0.08;  // ~1,100 vertices: a game's coarse creature, quick to bake
    const content::Creature creature = content::make_creature(params);
    if (creature.poses.rest.empty())
      return Status::error(ErrorCode::kInvalidArgument, "truth set creature_gallop: the creature is empty");
    set.clip.name = name;
    set.clip.mesh.rest = creature.poses.rest;
    set.clip.mesh.triangles = creature.poses.triangles;
    set.clip.mesh.examples = creature.gallop;
    set.setup.feet.assign(creature.feet.begin(), creature.feet.end());
    finish_setup(&set, Vec3::UnitY(), nullptr);
  } else if (const AssimpSet* a = find_assimp(name)) {
    if (Status st = load_assimp_clip(*a, &set.clip); !st.ok()) return st;
    set.setup.feet = biped_feet(set.clip.mesh.rest, a->up, a->side);
    finish_setup(&set, a->up, &a->side);
  } else {
    const SharedSet* s = find_shared(name);
    if (s == nullptr) return Status::error(ErrorCode::kInvalidArgument, "no truth set '%s'", name.c_str());
    const std::string path = (std::filesystem::path(shared_data_dir) / s->file).string();
    if (Status st = baker::load_truth_skinned(path, s->clip, 24.0, &set.clip); !st.ok()) return st;
    set.clip.name = name;
    if (s->quadruped) {
      const auto feet = content::lowest_vertex_per_quadrant(set.clip.mesh.rest, s->up, s->forward_or_side);
      set.setup.feet.assign(feet.begin(), feet.end());
    } else {
      set.setup.feet = biped_feet(set.clip.mesh.rest, s->up, s->forward_or_side);
    }
    finish_setup(&set, s->up, s->quadruped ? nullptr : &s->forward_or_side);
  }
  *out = std::move(set);
  return Status::ok_status();
}

std::vector<std::int32_t> biped_feet(std::span<const Vec3> rest, const Vec3& up, const Vec3& side) {
  // The lowest vertex on each side of the body's midplane (ties: the lowest index).
  double lo = 1e300, hi = -1e300;
  for (const Vec3& p : rest) {
    lo = std::min(lo, p.dot(side));
    hi = std::max(hi, p.dot(side));
  }
  const double mid = 0.5 * (lo + hi);
  std::int32_t best[2] = {-1, -1};
  for (std::size_t v = 0; v < rest.size(); ++v) {
    const int s = rest[v].dot(side) < mid ? 0 : 1;
    if (best[s] < 0 || rest[v].dot(up) < rest[static_cast<std::size_t>(best[s])].dot(up))
      best[s] = static_cast<std::int32_t>(v);
  }
  return {best[0], best[1]};
}

std::vector<std::int32_t> torso_patch(std::span<const Vec3> rest, std::span<const Triangle> triangles,
                                      std::int32_t count) {
  // Grown over the surface from the vertex nearest the centroid, so that it
  // is one connected piece of the torso (the nearest vertices by distance
  // alone can include a hand resting on the hip). Seam copies (bit-identical
  // positions) join together.
  Vec3 c = Vec3::Zero();
  for (const Vec3& p : rest) c += p;
  c /= static_cast<double>(std::max<std::size_t>(rest.size(), 1));
  const std::int32_t seed = content::nearest_vertex(rest, c);
  std::vector<std::vector<std::int32_t>> neighbours(rest.size());
  for (const Triangle& t : triangles)
    for (int a = 0; a < 3; ++a) {
      neighbours[static_cast<std::size_t>(t[a])].push_back(t[(a + 1) % 3]);
      neighbours[static_cast<std::size_t>(t[(a + 1) % 3])].push_back(t[a]);
    }
  std::vector<std::uint8_t> taken(rest.size(), 0);
  std::vector<std::int32_t> patch{seed};
  taken[static_cast<std::size_t>(seed)] = 1;
  for (std::size_t next = 0; next < patch.size() && static_cast<std::int32_t>(patch.size()) < count; ++next) {
    const std::int32_t v = patch[next];
    std::vector<std::int32_t> around = neighbours[static_cast<std::size_t>(v)];
    for (std::size_t u = 0; u < rest.size(); ++u)
      if (rest[u] == rest[static_cast<std::size_t>(v)]) around.push_back(static_cast<std::int32_t>(u));
    for (std::int32_t u : around)
      if (!taken[static_cast<std::size_t>(u)] && static_cast<std::int32_t>(patch.size()) < count) {
        taken[static_cast<std::size_t>(u)] = 1;
        patch.push_back(u);
      }
  }
  std::sort(patch.begin(), patch.end());
  return patch;
}

}  // namespace shellik::truth_sets

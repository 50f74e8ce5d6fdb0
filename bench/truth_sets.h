// The in-house truth sets of the fidelity harness (issue 12): real motion
// where every frame is known, each with its examples (four evenly spaced
// frames), its foot handles and a torso patch. Shared by bench_fidelity and
// the fidelity tests, so that both measure the same thing.
#pragma once

#include <string>
#include <vector>

#include "shellik/baker/fidelity.h"

namespace shellik::truth_sets {

struct TruthSet {
  baker::TruthClip clip;
  baker::FidelitySetup setup;
};

// The names load() knows: "fox_run", "fox_walk", "cesium_man_walk",
// "greenman_move" (from ../shared/data), "creature_gallop" (the project's
// own creature and the true gallop of its rig), and from Assimp's corpus
// (/usr/share/assimp/models, through the baker's Assimp path):
// "sydney_md2_taunt", "faerie_md2_salute" (MD2 keyframes) and "epileptic_x"
// (a skinned DirectX X character), and the project's simulated flag in wind
// (issue 25): "flag_wind" (the truth) and "flag_wind_validation" (another
// run of the same flag, to tune on).
std::vector<std::string> names();
// Whether the set's data is there (the shared sets need ../shared/data).
bool available(const std::string& name, const std::string& shared_data_dir);
Status load(const std::string& name, const std::string& shared_data_dir, TruthSet* out);

// One vertex per foot by position alone: the lowest vertex of each quadrant
// (four feet) or of each side (two feet), up and forward given per set.
std::vector<std::int32_t> biped_feet(std::span<const Vec3> rest, const Vec3& up, const Vec3& side);
// A connected patch of `count` render vertices around the surface point
// nearest the rest pose's centroid: the torso patch of the feet + root rows.
std::vector<std::int32_t> torso_patch(std::span<const Vec3> rest, std::span<const Triangle> triangles,
                                      std::int32_t count);

}  // namespace shellik::truth_sets

// Seeds the fuzzers' corpora from the project's own content (fuzz/CMakeLists.txt):
//   make_seeds OUT_DIR
// writes OUT_DIR/obj/bar*.obj (the bar's rest, "#POSE", its first example, as
// fuzz_obj splits its input) and OUT_DIR/shk/bar_small*.shk, small bars baked
// with two handles and two levels (the second with a render-parts section),
// and bars_glued.shk, two bars of which one is a free piece (glue edges):
// the build's own assets are 165 kB and more, too slow for the asset fuzzers
// to mutate. OUT_DIR/glb/bar_small*.glb
// are the small bars as morph-target files (12 and 20 vertices, 1–2 KB): the
// content's .glb files (35–480 KB) alone held fuzz_gltf_poses to ~140
// executions a second. The other corpora are copies of the build's content
// (.glb, .bake.json, .track.json).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "shellik/baker/bake.h"
#include "shellik/baker/export_gltf.h"
#include "shellik/content/shapes.h"

namespace {

void write_obj(std::ostream& out, const shellik::PoseSet& set, const std::vector<shellik::Vec3>& pose) {
  for (const shellik::Vec3& p : pose) out << "v " << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
  for (const shellik::Triangle& t : set.triangles) out << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_seeds OUT_DIR\n");
    return 2;
  }
  const std::filesystem::path dir = std::filesystem::path(argv[1]) / "obj";
  std::filesystem::create_directories(dir);
  shellik::content::BarParams small;
  small.segments = 4;
  small.rings = 3;
  int index = 0;
  for (const shellik::content::BarParams& params : {shellik::content::BarParams{}, small}) {
    const shellik::PoseSet set = shellik::content::make_bar_pose_set(params);
    std::ofstream out(dir / ("bar" + std::to_string(index++) + ".obj"));
    write_obj(out, set, set.rest);
    out << "#POSE\n";
    write_obj(out, set, set.examples.empty() ? set.rest : set.examples[0]);
    if (!out) return 1;
  }

  const std::filesystem::path shk = std::filesystem::path(argv[1]) / "shk";
  const std::filesystem::path glb = std::filesystem::path(argv[1]) / "glb";
  std::filesystem::create_directories(shk);
  std::filesystem::create_directories(glb);
  index = 0;
  for (const std::int32_t rings : {3, 5}) {
    shellik::content::BarParams params;
    params.segments = 4;
    params.rings = rings;
    shellik::PoseSet set = shellik::content::make_bar_pose_set(params);
    if (const shellik::Status s = shellik::baker::export_pose_set_glb(
            set, (glb / ("bar_small" + std::to_string(index) + ".glb")).string());
        !s.ok()) {
      std::fprintf(stderr, "make_seeds: glb: %s\n", s.message());
      return 1;
    }
    // The second asset carries the render-parts section (one part, the
    // whole bar), so that the asset fuzzers reach its checks.
    if (rings == 5)
      set.parts = {{"bar", 0, static_cast<std::uint32_t>(set.rest.size()), 0,
                    static_cast<std::uint32_t>(set.triangles.size()), 0}};
    shellik::baker::BakeDescription description;
    description.levels = {static_cast<std::int32_t>(set.rest.size()), 8};
    description.threads = 1;
    for (int end = 0; end < 2; ++end) {
      shellik::baker::HandleSpec handle;
      handle.name = end == 0 ? "bottom" : "top";
      for (std::int32_t k = 0; k < params.segments; ++k)
        handle.vertices.push_back(end == 0 ? k : static_cast<std::int32_t>(set.rest.size()) - 1 - k);
      handle.frozen = end == 0 && rings == 5;
      description.handles.push_back(handle);
    }
    std::vector<std::byte> asset;
    const shellik::Status s = shellik::baker::bake(set, {}, description, &asset);
    if (!s.ok()) {
      std::fprintf(stderr, "make_seeds: bake: %s\n", s.message());
      return 1;
    }
    std::ofstream out(shk / ("bar_small" + std::to_string(index++) + ".shk"), std::ios::binary);
    out.write(reinterpret_cast<const char*>(asset.data()), static_cast<std::streamsize>(asset.size()));
    if (!out) return 1;
    if (rings != 3) continue;
    // Two bars side by side, handles on the first only: the second is a free
    // piece, glued (glue.h), so the asset carries glue-edge sections.
    shellik::PoseSet two = set;
    const auto n = static_cast<std::int32_t>(set.rest.size());
    auto twice = [](std::vector<shellik::Vec3>* pose) {
      const std::vector<shellik::Vec3> first = *pose;
      for (const shellik::Vec3& p : first) pose->push_back(p + shellik::Vec3(2.0, 0.0, 0.0));
    };
    twice(&two.rest);
    for (auto& example : two.examples) twice(&example);
    for (const shellik::Triangle& t : set.triangles) two.triangles.push_back({t[0] + n, t[1] + n, t[2] + n});
    two.parts.clear();
    description.levels = {2 * n, 16};
    std::vector<std::byte> glued;
    if (const shellik::Status g = shellik::baker::bake(two, {}, description, &glued); !g.ok()) {
      std::fprintf(stderr, "make_seeds: bake (two pieces): %s\n", g.message());
      return 1;
    }
    std::ofstream glued_out(shk / "bars_glued.shk", std::ios::binary);
    glued_out.write(reinterpret_cast<const char*>(glued.data()), static_cast<std::streamsize>(glued.size()));
    if (!glued_out) return 1;
  }
  return 0;
}

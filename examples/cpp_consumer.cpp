// The C++ API from an engine's side, on any asset: open it, make an instance
// at its coarsest level, lift the first target handle a little for a few
// frames, and upsample to the render mesh. Without an argument it only checks
// that the headers and the library agree. Exit 0 on success.
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <memory>
#include <vector>

#include "shellik/asset.h"
#include "shellik/frame_job.h"
#include "shellik/instance.h"
#include "shellik/version.h"

namespace {

int fail(const char* what, const shellik::Status& s) {
  std::fprintf(stderr, "cpp_consumer: %s: %s (%s)\n", what, s.message(), shellik::to_string(s.code()));
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  std::printf("shellik %s (headers %s)\n", shellik::version(), SHELLIK_VERSION_STRING);
  if (std::strcmp(shellik::version(), SHELLIK_VERSION_STRING) != 0) return 1;
  if (argc < 2) return 0;

  std::ifstream in(argv[1], std::ios::binary);
  const std::vector<char> file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (file.empty()) {
    std::fprintf(stderr, "cpp_consumer: cannot read %s\n", argv[1]);
    return 1;
  }
  // operator new's memory is 16-byte aligned, as Asset::open needs.
  std::vector<std::byte> bytes(file.size());
  std::memcpy(bytes.data(), file.data(), file.size());
  shellik::Asset asset;
  if (shellik::Status s = shellik::Asset::open(bytes, &asset); !s.ok()) return fail("open", s);

  shellik::InstanceConfig config;
  config.level = asset.level_count() - 1;  // the coarsest: what a game runs per character
  std::unique_ptr<shellik::Instance> character;
  if (shellik::Status s = shellik::Instance::create(asset, config, &character); !s.ok()) return fail("create", s);

  std::int32_t handle = -1;
  for (std::uint32_t h = 0; h < asset.handle_count() && handle < 0; ++h)
    if (asset.handle_kind(h) == shellik::asset::HandleKind::kTarget) handle = static_cast<std::int32_t>(h);
  std::vector<shellik::HandleTarget> targets;
  shellik::Vec3 rest = shellik::Vec3::Zero();
  if (handle >= 0) {
    const auto h = static_cast<std::uint32_t>(handle);
    const shellik::AssetLevel& level = asset.level(config.level);
    const std::size_t first = asset.handle_first_vertex(h), count = asset.handle_shell_vertices(h).size();
    for (std::size_t e = first; e < first + count; ++e)
      rest += level.model.rest_positions()[level.handle_vertices[e]];
    rest /= static_cast<double>(count);
    shellik::HandleTarget t;
    t.handle = handle;
    targets.push_back(t);
  }

  std::vector<shellik::Float3> positions(asset.render_vertex_count()), normals(asset.render_vertex_count());
  shellik::FrameJob job;
  job.instance = character.get();
  job.positions = positions;
  job.normals = normals;
  for (int frame = 1; frame <= 5; ++frame) {
    if (!targets.empty()) {
      targets[0].point = rest + shellik::Vec3(0.0, 0.01 * frame * asset.bbox_diagonal(), 0.0);
      job.targets = targets;
    }
    if (shellik::Status s = job.run(); !s.ok()) return fail("frame", s);
  }
  for (const shellik::Float3& p : positions)
    if (!(p.x == p.x && p.y == p.y && p.z == p.z)) return 1;
  std::printf("%s: %u levels, %u handles, level %u, moved handle %d, handle error %.3g\n", argv[1],
              asset.level_count(), asset.handle_count(), config.level, handle, job.result.max_handle_error);
  return 0;
}

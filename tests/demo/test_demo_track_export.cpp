// The demo's tracks (parsing against an asset, interpolation, looping) and
// the --export round trip: the glb holds one morph target per frame whose
// positions are those the runtime produces for the same track.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include <tiny_gltf.h>

#include "demo_test_support.h"
#include "player.h"
#include "track.h"

namespace shellik::testing {
namespace {

using demo::Player;
using demo::PlayerOptions;
using demo::Track;

std::string quote(const std::string& s) { return "'" + s + "'"; }

std::unique_ptr<Player> open_player(const DemoAsset& a) {
  std::unique_ptr<Player> p;
  const std::string e = Player::open(a.asset, PlayerOptions{}, &p);
  EXPECT_EQ(e, "");
  return p;
}

std::string first_handle(const Asset& asset) {
  for (std::uint32_t h = 0; h < asset.handle_count(); ++h)
    if (asset.handle_kind(h) == asset::HandleKind::kTarget) return std::string(asset.handle_name(h));
  return "";
}

TEST(DemoTrack, LinearAndCatmullRomPassThroughKeysAndLoop) {
  const DemoAsset& a = demo_asset();
  if (!a.skip_reason.empty()) GTEST_SKIP() << a.skip_reason;
  auto player = open_player(a);
  ASSERT_TRUE(player);
  const std::string h = first_handle(player->asset());
  const std::string keys = R"([{"t": 0, "p": [0, 0, 0]}, {"t": 1, "p": [1, 0, 0]}, {"t": 2, "p": [1, 2, 0]}, {"t": 4, "p": [0, 0, 0]}])";
  for (const char* interpolation : {"linear", "catmull_rom"}) {
    Track track;
    ASSERT_EQ(Track::parse(std::string(R"({"loop": true, "interpolation": ")") + interpolation + R"(", "handles": {")" + h +
                               "\": " + keys + "}}",
                           player->asset(), &track),
              "");
    EXPECT_DOUBLE_EQ(track.duration(), 4.0);
    std::vector<HandleTarget> out;
    const double key_t[] = {0, 1, 2};
    const Vec3 key_p[] = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 2, 0)};
    for (int k = 0; k < 3; ++k) {
      track.evaluate(key_t[k], &out);
      ASSERT_EQ(out.size(), 1u);
      EXPECT_EQ(out[0].kind, HandleTarget::Kind::kPoint);
      EXPECT_LT((out[0].point - key_p[k]).norm(), 1e-12) << interpolation << " at key " << k;
    }
    // Looping: t and t + duration agree, and the end meets the start.
    track.evaluate(0.3, &out);
    const Vec3 p03 = out[0].point;
    track.evaluate(4.3, &out);
    EXPECT_LT((out[0].point - p03).norm(), 1e-12);
    track.evaluate(4.0 - 1e-9, &out);
    EXPECT_LT(out[0].point.norm(), 1e-6) << interpolation;
    track.evaluate(0.5, &out);
    if (std::string(interpolation) == "linear") {
      EXPECT_LT((out[0].point - Vec3(0.5, 0, 0)).norm(), 1e-12);
    } else {
      EXPECT_GT((out[0].point - Vec3(0.5, 0, 0)).norm(), 1e-3);  // a curve, not the chord
    }
  }
  // Not looping: clamped to the end key.
  Track clamped;
  ASSERT_EQ(Track::parse(R"({"loop": false, "interpolation": "linear", "handles": {")" + h + "\": " + keys + "}}",
                         player->asset(), &clamped),
            "");
  std::vector<HandleTarget> out;
  clamped.evaluate(9.0, &out);
  EXPECT_LT(out[0].point.norm(), 1e-12);
  clamped.evaluate(3.0, &out);
  EXPECT_LT((out[0].point - Vec3(0.5, 1, 0)).norm(), 1e-12);
}

TEST(DemoTrack, RigidTransformKeysInterpolateRotations) {
  const DemoAsset& a = demo_asset();
  if (!a.skip_reason.empty()) GTEST_SKIP() << a.skip_reason;
  auto player = open_player(a);
  ASSERT_TRUE(player);
  const std::string h = first_handle(player->asset());
  // Identity, then 90 degrees about y with a translation.
  const std::string text = R"({"loop": false, "interpolation": "linear", "handles": {")" + h +
                           R"(": [{"t": 0, "m": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]},
                                  {"t": 1, "m": [0,0,1,2, 0,1,0,0, -1,0,0,0, 0,0,0,1]}]}})";
  Track track;
  ASSERT_EQ(Track::parse(text, player->asset(), &track), "");
  std::vector<HandleTarget> out;
  track.evaluate(0.5, &out);
  ASSERT_EQ(out[0].kind, HandleTarget::Kind::kTransform);
  const Eigen::Matrix3d r = out[0].transform.leftCols<3>();
  EXPECT_NEAR(Eigen::AngleAxisd(r).angle(), M_PI / 4, 1e-9);
  EXPECT_LT((out[0].transform.col(3) - Vec3(1, 0, 0)).norm(), 1e-12);
}

TEST(DemoExport, GlbHasOneMorphTargetPerFrameEqualToTheRuntimePositions) {
  const DemoAsset& a = demo_asset();
  if (!a.skip_reason.empty()) GTEST_SKIP() << a.skip_reason;
  const std::string dir = scratch_dir("export");
  const std::string glb = dir + "/played.glb";
  const int frames = 24;
  const double fps = 30;
  const CommandResult r = run_command(demo_exe() + " " + quote(a.asset) + " --track " + quote(a.track) +
                                      " --headless -q --fps 30 --frames " + std::to_string(frames) + " --export " + quote(glb));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;

  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadBinaryFromFile(&model, &err, &warn, glb)) << err;
  ASSERT_EQ(model.meshes.size(), 1u);
  ASSERT_EQ(model.meshes[0].primitives.size(), 1u);
  const tinygltf::Primitive& prim = model.meshes[0].primitives[0];
  ASSERT_EQ(prim.targets.size(), static_cast<std::size_t>(frames));

  auto player = open_player(a);
  ASSERT_TRUE(player);
  const Asset& asset = player->asset();
  const std::size_t n = asset.render_vertex_count();
  auto floats = [&](int accessor_index) {
    const tinygltf::Accessor& acc = model.accessors[static_cast<std::size_t>(accessor_index)];
    const tinygltf::BufferView& view = model.bufferViews[static_cast<std::size_t>(acc.bufferView)];
    EXPECT_EQ(acc.componentType, TINYGLTF_COMPONENT_TYPE_FLOAT);
    const auto* p = reinterpret_cast<const float*>(model.buffers[static_cast<std::size_t>(view.buffer)].data.data() +
                                                   view.byteOffset + acc.byteOffset);
    return std::span<const float>(p, acc.count * static_cast<std::size_t>(tinygltf::GetNumComponentsInType(acc.type)));
  };
  const auto base = floats(prim.attributes.at("POSITION"));
  ASSERT_EQ(base.size(), 3 * n) << "the render mesh's own vertex count";
  const tinygltf::Accessor& idx = model.accessors[static_cast<std::size_t>(prim.indices)];
  EXPECT_EQ(idx.count, asset.render_triangles().size());
  // The weights animation steps through the targets.
  ASSERT_EQ(model.animations.size(), 1u);
  ASSERT_EQ(model.animations[0].channels.size(), 1u);
  EXPECT_EQ(model.animations[0].channels[0].target_path, "weights");
  EXPECT_EQ(model.animations[0].samplers[0].interpolation, "STEP");
  const auto times = floats(model.animations[0].samplers[0].input);
  const auto weights = floats(model.animations[0].samplers[0].output);
  ASSERT_EQ(times.size(), static_cast<std::size_t>(frames));
  ASSERT_EQ(weights.size(), static_cast<std::size_t>(frames * frames));
  for (int f = 0; f < frames; ++f) {
    EXPECT_NEAR(times[static_cast<std::size_t>(f)], f / fps, 1e-6);
    for (int k = 0; k < frames; ++k) EXPECT_EQ(weights[static_cast<std::size_t>(f * frames + k)], f == k ? 1.0f : 0.0f);
  }

  // The same track through the runtime in-process (CPU reference upsampler).
  Track track;
  ASSERT_EQ(Track::load(a.track, asset, &track), "");
  player->set_track(track);
  std::vector<Float3> positions(n), normals(n);
  const double tolerance = 1e-5 * asset.bbox_diagonal();
  for (int f = 0; f < frames; ++f) {
    ASSERT_EQ(player->step(f / fps), "");
    ASSERT_EQ(player->upsample_cpu(positions, normals), "");
    const auto delta = floats(prim.targets[static_cast<std::size_t>(f)].at("POSITION"));
    ASSERT_EQ(delta.size(), 3 * n);
    double worst = 0;
    for (std::size_t v = 0; v < n; ++v) {
      const float p[3] = {positions[v].x, positions[v].y, positions[v].z};
      for (std::size_t c = 0; c < 3; ++c)
        worst = std::max(worst, static_cast<double>(std::abs(base[3 * v + c] + delta[3 * v + c] - p[c])));
    }
    EXPECT_LE(worst, tolerance) << "frame " << f;
  }
}

}  // namespace
}  // namespace shellik::testing

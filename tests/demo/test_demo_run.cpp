// shellik-demo as a program: a headless run (feet on their targets every
// frame, no NaN, the pictures show the character and it moves), bad input
// (exit code 1 with a message), --truth (errors against a known pose per
// frame, the side-by-side picture, bad truth files: exit code 2), and the
// window under Xvfb.
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <vector>

#include <nlohmann/json.hpp>

#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#include <stb/stb_image.h>

#include "demo_test_support.h"
#include "nonmanifold_meshes.h"
#include "skinned_bar.h"

namespace shellik::testing {
namespace {

std::string quote(const std::string& s) { return "'" + s + "'"; }

#define REQUIRE_DEMO_ASSET()                                              \
  const DemoAsset& demo = demo_asset();                                   \
  if (!demo.skip_reason.empty()) GTEST_SKIP() << demo.skip_reason;

struct Picture {
  int width = 0, height = 0;
  std::vector<unsigned char> rgba;
};

Picture load_png(const std::string& path) {
  Picture p;
  int channels = 0;
  unsigned char* data = stbi_load(path.c_str(), &p.width, &p.height, &channels, 4);
  if (data == nullptr) return p;
  p.rgba.assign(data, data + 4 * p.width * p.height);
  stbi_image_free(data);
  return p;
}

// The character's pixels: the renderer shades it in warm colours (red well
// above blue); the background, the grid and the markers are not.
std::vector<bool> character_mask(const Picture& p) {
  std::vector<bool> mask(static_cast<std::size_t>(p.width * p.height));
  for (std::size_t i = 0; i < mask.size(); ++i) {
    const int r = p.rgba[4 * i], g = p.rgba[4 * i + 1], b = p.rgba[4 * i + 2];
    mask[i] = r > b + 40 && r > 60 && !(r > 200 && g > 170 && b < 90);  // not the yellow target markers
  }
  return mask;
}

double fraction(const std::vector<bool>& m) {
  std::size_t n = 0;
  for (bool b : m) n += b;
  return static_cast<double>(n) / static_cast<double>(m.size());
}

TEST(DemoHeadless, Plays120FramesWithFeetOnTargetsAndTheCharacterMoving) {
  REQUIRE_DEMO_ASSET();
  const std::string dir = scratch_dir("headless");
  const std::string report = dir + "/report.json";
  const CommandResult r = run_command(demo_exe() + " " + quote(demo.asset) + " --track " + quote(demo.track) +
                                      " --headless --frames 120 --no-text --validation --out " + quote(dir) +
                                      " --report " + quote(report) + " --width 320 --height 240");
  ASSERT_EQ(r.exit_code, 0) << demo.label << "\nstdout:\n" << r.out << "\nstderr:\n" << r.err;
  EXPECT_EQ(r.err.find("validation:"), std::string::npos) << r.err;

  std::ifstream in(report);
  const nlohmann::json j = nlohmann::json::parse(in);
  const double diag = j["asset_bbox_diagonal"].get<double>();
  ASSERT_GT(diag, 0);
  ASSERT_EQ(j["frames"].size(), 120u);
  EXPECT_TRUE(j["all_finite"].get<bool>());
  for (const auto& row : j["frames"]) {
    const double e = row["foot_error"].get<double>();
    EXPECT_TRUE(row["finite"].get<bool>()) << "frame " << row["frame"];
    EXPECT_GE(e, 0) << "frame " << row["frame"] << ": non-finite foot error";
    EXPECT_LE(e, 1e-3 * diag) << "frame " << row["frame"] << ": feet " << e << " from their targets";
  }

  std::vector<std::vector<bool>> masks;
  for (int f : {0, 30, 60, 90, 119}) {
    char name[32];
    std::snprintf(name, sizeof(name), "/frame_%04d.png", f);
    const Picture p = load_png(dir + name);
    ASSERT_EQ(p.width, 320) << name;
    ASSERT_EQ(p.height, 240) << name;
    masks.push_back(character_mask(p));
    const double covered = fraction(masks.back());
    EXPECT_GT(covered, 0.01) << name << ": the character covers too little of the picture";
    EXPECT_LT(covered, 0.6) << name << ": the character covers too much of the picture";
  }
  // The silhouette moves: some pair of frames differs in a visible number of pixels.
  double most = 0;
  for (std::size_t a = 0; a < masks.size(); ++a)
    for (std::size_t b = a + 1; b < masks.size(); ++b) {
      std::size_t differ = 0;
      for (std::size_t i = 0; i < masks[a].size(); ++i) differ += masks[a][i] != masks[b][i];
      most = std::max(most, static_cast<double>(differ) / static_cast<double>(masks[a].size()));
    }
  EXPECT_GT(most, 0.002) << "the silhouette does not move between frames";
}

// Meshes the baker had to repair (issue 16): non-manifold edges and vertices
// split and glued, a hole, a flipped triangle. Each is baked by shellik-bake
// from OBJ files and played headless (the Vulkan pass on the split shell),
// one handle still and one circling: every frame finite, the moving handle
// on its target.
TEST(DemoHeadless, PlaysEveryRepairedMesh) {
  for (const BadMeshCase& c : bad_mesh_cases()) {
    SCOPED_TRACE(c.name);
    const std::string dir = scratch_dir("repaired");
    auto write_obj = [&](const std::string& name, const std::vector<Vec3>& pose) {
      std::ofstream out(dir + "/" + name);
      for (const Vec3& p : pose) out << "v " << p.x() << " " << p.y() << " " << p.z() << "\n";
      for (const Triangle& t : c.poses.triangles) out << "f " << t[0] + 1 << " " << t[1] + 1 << " " << t[2] + 1 << "\n";
    };
    write_obj("rest.obj", c.poses.rest);
    std::string poses;
    for (std::size_t i = 0; i < c.poses.examples.size(); ++i) {
      write_obj("pose" + std::to_string(i) + ".obj", c.poses.examples[i]);
      poses += " --pose " + quote(dir + "/pose" + std::to_string(i) + ".obj");
    }
    const std::string asset = dir + "/case.shk";
    const CommandResult baked = run_command(quote(SHELLIK_BAKE_EXE) + " " + quote(dir + "/rest.obj") + poses +
                                            " --levels 100000 --handle h0=" + std::to_string(c.handles[0]) +
                                            " --handle h1=" + std::to_string(c.handles[1]) + " -o " + quote(asset));
    ASSERT_EQ(baked.exit_code, 0) << baked.err;
    if (c.expected_cut_edges > 0) {
      EXPECT_NE(baked.err.find("shell repaired (split"), std::string::npos) << baked.err;
    }
    // A track: h0 held, h1 on a circle a tenth of the size across.
    const Vec3 a = c.poses.rest[static_cast<std::size_t>(c.handles[0])], b = c.poses.rest[static_cast<std::size_t>(c.handles[1])];
    const double r = 0.1 * (b - a).norm();
    nlohmann::json track = {{"loop", true}, {"interpolation", "catmull_rom"}};
    track["handles"]["h0"] = nlohmann::json::array({{{"t", 0.0}, {"p", {a.x(), a.y(), a.z()}}}, {{"t", 1.0}, {"p", {a.x(), a.y(), a.z()}}}});
    nlohmann::json keys = nlohmann::json::array();
    for (int k = 0; k <= 4; ++k) {
      const double phase = 2 * M_PI * k / 4;
      keys.push_back({{"t", 0.25 * k}, {"p", {b.x() + r * std::cos(phase), b.y() + r * std::sin(phase), b.z()}}});
    }
    track["handles"]["h1"] = keys;
    const std::string track_path = dir + "/moves.json";  // not case.track.json: that one the demo would find by itself
    std::ofstream(track_path) << track.dump(1);
    const std::string report = dir + "/report.json";
    const CommandResult played = run_command(demo_exe() + " " + quote(asset) + " --track " + quote(track_path) +
                                             " --headless --frames 12 --fps 12 --no-text --quiet --out " + quote(dir) +
                                             " --report " + quote(report) + " --width 160 --height 120");
    ASSERT_EQ(played.exit_code, 0) << played.err;
    std::ifstream in(report);
    const nlohmann::json j = nlohmann::json::parse(in);
    EXPECT_TRUE(j["all_finite"].get<bool>());
    ASSERT_EQ(j["frames"].size(), 12u);
    for (const auto& row : j["frames"]) {
      EXPECT_GE(row["foot_error"].get<double>(), 0) << "frame " << row["frame"] << ": non-finite";
      EXPECT_LE(row["foot_error"].get<double>(), 1e-3 * j["asset_bbox_diagonal"].get<double>()) << "frame " << row["frame"];
    }
    // Without a track the demo walks the handles through the examples (1 s
    // each, one loop by default): 3 examples at 4 fps are 12 frames.
    const std::string preview = dir + "/preview.json";
    const CommandResult previewed = run_command(demo_exe() + " " + quote(asset) + " --headless --fps 4 --no-text --quiet" +
                                                " --out " + quote(dir) + " --report " + quote(preview) +
                                                " --width 160 --height 120");
    ASSERT_EQ(previewed.exit_code, 0) << previewed.err;
    EXPECT_NE(previewed.out.find("the handles go through the 3 examples"), std::string::npos) << previewed.out;
    std::ifstream preview_in(preview);
    const nlohmann::json p = nlohmann::json::parse(preview_in);
    EXPECT_TRUE(p["all_finite"].get<bool>());
    EXPECT_EQ(p["frames"].size(), 12u);
    for (const auto& row : p["frames"]) {
      EXPECT_GE(row["foot_error"].get<double>(), 0) << "preview frame " << row["frame"];
      EXPECT_LE(row["foot_error"].get<double>(), 1e-3 * p["asset_bbox_diagonal"].get<double>()) << "preview frame " << row["frame"];
    }
  }
}

TEST(DemoHeadless, CpuUpsamplerGivesTheSameFeet) {
  REQUIRE_DEMO_ASSET();
  const std::string dir = scratch_dir("cpu");
  const CommandResult r = run_command(demo_exe() + " " + quote(demo.asset) + " --track " + quote(demo.track) +
                                      " --headless --frames 4 --cpu-upsample --report " + quote(dir + "/r.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(dir + "/r.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["upsampler"], "cpu");
  for (const auto& row : j["frames"]) EXPECT_LE(row["foot_error"].get<double>(), 1e-3 * j["asset_bbox_diagonal"].get<double>());
}

// --mass: the dynamic mode on the creature's painted tail (issue 25).
// A --report of a dynamic run: every frame finite, the handles on their
// targets (1e-3 of the diagonal), and the mass term weighed something.
void expect_dynamic_report_on_target(const std::string& path) {
  std::ifstream in(path);
  const nlohmann::json j = nlohmann::json::parse(in);
  double inertia = 0.0;
  for (const auto& row : j["frames"]) {
    EXPECT_TRUE(row["finite"].get<bool>());
    EXPECT_LE(row["foot_error"].get<double>(), 1e-3 * j["asset_bbox_diagonal"].get<double>());
    inertia = std::max(inertia, row["inertia_energy"].get<double>());
  }
  EXPECT_GT(inertia, 0.0) << "the mass term never weighed anything";
}

TEST(DemoHeadless, TheDynamicModePlaysWithTheFeetOnTargets) {
  REQUIRE_DEMO_ASSET();
  const std::string dir = scratch_dir("dynamic");
  const CommandResult r = run_command(demo_exe() + " " + quote(demo.asset) + " --track " + quote(demo.track) +
                                      " --headless --frames 12 --mass 1000 --report " + quote(dir + "/r.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_dynamic_report_on_target(dir + "/r.json");
  EXPECT_EQ(run_command(demo_exe() + " " + quote(demo.asset) + " --headless --frames 1 --mass -1").exit_code, 1);
}

struct BadTrack {
  const char* name;
  const char* json;
  const char* message;  // expected in stderr
};

TEST(DemoErrors, BadTracksExitWithCode1AndSayWhy) {
  REQUIRE_DEMO_ASSET();
  const std::string dir = scratch_dir("bad_tracks");
  const BadTrack cases[] = {
      {"unknown_handle", R"({"handles": {"no_such_foot": [{"t": 0, "p": [0, 0, 0]}]}})", "handle 'no_such_foot' is not in the asset"},
      {"non_monotonic", R"({"handles": {"HANDLE": [{"t": 0, "p": [0, 0, 0]}, {"t": 0.5, "p": [0, 0, 0]}, {"t": 0.5, "p": [1, 0, 0]}]}})",
       "key 2: time 0.500000 does not increase"},
      {"nan", R"({"handles": {"HANDLE": [{"t": 0, "p": [0, "NaN", 0]}]}})", "key 0: p[1] is not a number"},
      {"missing_p", R"({"handles": {"HANDLE": [{"t": 0, "p": [0, 0, 0]}, {"t": 1}]}})", "key 1: has neither \"p\" nor \"m\""},
      {"not_rigid", R"({"handles": {"HANDLE": [{"t": 0, "m": [2,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]}]}})", "is not rigid"},
      {"bad_interpolation", R"({"interpolation": "cubic", "handles": {"HANDLE": [{"t": 0, "p": [0, 0, 0]}]}})", "\"interpolation\" must be"},
      {"not_json", R"({"handles": )", "not valid JSON"},
  };
  // A handle the asset really has, for the cases about keys.
  std::ifstream track_in(demo.track);
  const nlohmann::json good = nlohmann::json::parse(track_in);
  const std::string handle = good["handles"].begin().key();
  for (const BadTrack& c : cases) {
    std::string text = c.json;
    for (std::size_t at; (at = text.find("HANDLE")) != std::string::npos;) text.replace(at, 6, handle);
    const std::string path = dir + "/" + c.name + ".json";
    std::ofstream(path) << text;
    const CommandResult r = run_command(demo_exe() + " " + quote(demo.asset) + " --track " + quote(path) +
                                        " --headless --frames 2");
    EXPECT_EQ(r.exit_code, 1) << c.name << ": " << r.out << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.name << ": stderr was: " << r.err;
    if (std::string(c.name) != "unknown_handle" && std::string(c.name) != "not_json" &&
        std::string(c.name) != "bad_interpolation") {
      EXPECT_NE(r.err.find("handle '" + handle + "'"), std::string::npos) << c.name << ": " << r.err;
    }
  }
}

TEST(DemoErrors, BadAssetsExitWithCode1AndSayWhy) {
  const std::string dir = scratch_dir("bad_assets");
  std::ofstream(dir + "/garbage.shk") << "this is not a shellik asset, just some text that is long enough to look like one";
  CommandResult r = run_command(demo_exe() + " " + quote(dir + "/garbage.shk") + " --headless --frames 1");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.err.find("not a valid shellik asset"), std::string::npos) << r.err;
  r = run_command(demo_exe() + " " + quote(dir + "/missing.shk") + " --headless --frames 1");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("cannot open the asset file"), std::string::npos) << r.err;
  r = run_command(demo_exe() + " --no-such-flag");
  EXPECT_EQ(r.exit_code, 1);
  if (const DemoAsset& demo = demo_asset(); demo.skip_reason.empty()) {
    r = run_command(demo_exe() + " " + quote(demo.asset) + " --track " + quote(dir + "/missing.track.json") +
                    " --headless --frames 1");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("cannot open the track file"), std::string::npos) << r.err;
    r = run_command(demo_exe() + " " + quote(demo.asset) + " --track " + quote(demo.track) + " --level 99 --headless");
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("level 99"), std::string::npos) << r.err;
  }
}

// The quality fields of the solve are in every report row, with or without --truth.
void expect_solve_quality_fields(const nlohmann::json& row) {
  for (const char* key : {"energy", "blend_energy", "restarted", "far_above_blend", "reference_energy",
                          "far_above_reference", "took_shadow"})
    EXPECT_TRUE(row.contains(key)) << "frame " << row["frame"] << ": no \"" << key << "\"";
  EXPECT_TRUE(row["restarted"].is_boolean());
  EXPECT_TRUE(row["far_above_blend"].is_boolean());
  EXPECT_TRUE(row["took_shadow"].is_boolean());
  // The demo plays clean tracks: the warm pose is never far above the fresh solve's.
  EXPECT_FALSE(row["far_above_reference"].get<bool>()) << "frame " << row["frame"];
  EXPECT_GE(row["energy"].get<double>(), 0);
}

struct TruthLine {
  bool found = false;
  double mean = 0, max = 0, aligned = 0, blend_mean = 0, blend_max = 0, blend_aligned = 0;
  int frames = 0;
};

TruthLine parse_truth_line(const std::string& out) {
  static const std::regex line(
      R"(truth: shellik mean ([0-9.]+)% max ([0-9.]+)% \(aligned ([0-9.]+)%\) \| linear blend mean ([0-9.]+)% )"
      R"(max ([0-9.]+)% \(aligned ([0-9.]+)%\) over ([0-9]+) frames)");
  std::smatch m;
  TruthLine t;
  if (!std::regex_search(out, m, line)) return t;
  t.found = true;
  t.mean = std::stod(m[1]);
  t.max = std::stod(m[2]);
  t.aligned = std::stod(m[3]);
  t.blend_mean = std::stod(m[4]);
  t.blend_max = std::stod(m[5]);
  t.blend_aligned = std::stod(m[6]);
  t.frames = std::stoi(m[7]);
  return t;
}

// The demo's own played animation is a truth that shellik meets exactly (the
// same solve again) and that the linear blend of the examples does not.
TEST(DemoTruth, OwnExportAsTruthGivesZeroForShellikAndMoreForTheLinearBlend) {
  REQUIRE_DEMO_ASSET();
  const std::string dir = scratch_dir("truth_export");
  const std::string glb = dir + "/played.glb", plain = dir + "/plain.json", report = dir + "/truth.json";
  const std::string play = demo_exe() + " " + quote(demo.asset) + " --track " + quote(demo.track) + " --headless -q --fps 24";
  CommandResult r = run_command(play + " --frames 12 --export " + quote(glb) + " --report " + quote(plain));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(r.out.find("truth:"), std::string::npos) << "no summary without --truth";
  {
    std::ifstream in(plain);
    const nlohmann::json j = nlohmann::json::parse(in);
    EXPECT_FALSE(j.contains("truth"));
    for (const auto& row : j["frames"]) {
      expect_solve_quality_fields(row);
      EXPECT_FALSE(row.contains("truth"));
    }
  }

  // 18 frames against the 12 of the truth: frames 12.. wrap to truth frame f - 12.
  r = run_command(play + " --frames 18 --truth " + quote(glb) + " --report " + quote(report));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const TruthLine line = parse_truth_line(r.out);
  ASSERT_TRUE(line.found) << r.out;
  EXPECT_EQ(line.frames, 18);
  std::ifstream in(report);
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_EQ(j["frames"].size(), 18u);
  double sum_mean = 0, sum_blend = 0, max = 0, blend_max = 0;
  for (const auto& row : j["frames"]) {
    const int f = row["frame"].get<int>();
    expect_solve_quality_fields(row);
    ASSERT_TRUE(row.contains("truth")) << "frame " << f;
    const nlohmann::json& t = row["truth"];
    EXPECT_EQ(t["frame"].get<int>(), f % 12);
    for (const char* key : {"mean", "max", "aligned_mean", "blend_mean", "blend_max", "blend_aligned_mean"})
      EXPECT_GE(t[key].get<double>(), 0) << "frame " << f << " " << key;
    EXPECT_LE(t["mean"].get<double>(), t["max"].get<double>());
    EXPECT_LE(t["blend_mean"].get<double>(), t["blend_max"].get<double>());
    EXPECT_LE(t["aligned_mean"].get<double>(), t["mean"].get<double>() + 1e-9);
    EXPECT_LE(t["blend_aligned_mean"].get<double>(), t["blend_mean"].get<double>() + 1e-9);
    if (f < 12) {
      // The same frames again: float storage in the glb is all that differs (% of the diagonal).
      EXPECT_LT(t["mean"].get<double>(), 1e-4) << "frame " << f;
      EXPECT_LT(t["max"].get<double>(), 1e-3) << "frame " << f;
      EXPECT_LT(t["aligned_mean"].get<double>(), 1e-4) << "frame " << f;
    }
    sum_mean += t["mean"].get<double>();
    sum_blend += t["blend_mean"].get<double>();
    max = std::max(max, t["max"].get<double>());
    blend_max = std::max(blend_max, t["blend_max"].get<double>());
  }
  // The summary (JSON and stdout) is the mean of the means and the max of the maxima.
  const nlohmann::json& sum = j["truth"];
  EXPECT_EQ(sum["frames"].get<int>(), 18);
  EXPECT_EQ(sum["truth_frames"].get<int>(), 12);
  EXPECT_EQ(sum["path"].get<std::string>(), glb);
  EXPECT_NEAR(sum["mean"].get<double>(), sum_mean / 18, 1e-9);
  EXPECT_NEAR(sum["blend_mean"].get<double>(), sum_blend / 18, 1e-9);
  EXPECT_DOUBLE_EQ(sum["max"].get<double>(), max);
  EXPECT_DOUBLE_EQ(sum["blend_max"].get<double>(), blend_max);
  EXPECT_NEAR(line.mean, sum["mean"].get<double>(), 0.006);
  EXPECT_NEAR(line.blend_mean, sum["blend_mean"].get<double>(), 0.006);
  EXPECT_NEAR(line.blend_max, blend_max, 0.006);
  EXPECT_GT(sum["blend_mean"].get<double>(), 0.05) << "the linear blend cannot be exact on a gallop";
  EXPECT_GT(line.blend_mean, 0);
}

// The build's own truth-checked content (README, "Fidelity"): gallop.shk
// (four frames of the creature's true gallop as examples) played along the
// true feet against creature_gallop.glb. Over one loop shellik is nearer the
// truth than the linear blend, mean and max, and the example frames are the
// examples (1e-3 of the diagonal = 0.1%).
TEST(DemoTruth, TheGallopContentBeatsTheLinearBlendAgainstItsTruth) {
  const std::string content = SHELLIK_DEMO_CONTENT_DIR;
  const std::string asset = content + "/gallop.shk", track = content + "/gallop.track.json",
                    truth = content + "/creature_gallop.glb";
  if (!std::filesystem::exists(asset) || !std::filesystem::exists(truth))
    GTEST_SKIP() << "the build's content (" << asset << ", " << truth << ") is not there";
  const std::string dir = scratch_dir("gallop_truth");
  const std::string report = dir + "/report.json";
  const CommandResult r = run_command(demo_exe() + " " + quote(asset) + " --track " + quote(track) +
                                      " --headless --fps 24 --frames 24 --no-text --width 160 --height 120 -q"
                                      " --truth " + quote(truth) + " --report " + quote(report));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const TruthLine line = parse_truth_line(r.out);
  ASSERT_TRUE(line.found) << r.out;
  EXPECT_EQ(line.frames, 24);
  EXPECT_LT(line.mean, line.blend_mean);
  EXPECT_LT(line.aligned, line.blend_aligned);
  EXPECT_LE(line.max, line.blend_max);
  std::ifstream in(report);
  const nlohmann::json j = nlohmann::json::parse(in);
  for (const int f : {0, 6, 12, 18}) {
    const nlohmann::json& row = j["frames"][static_cast<std::size_t>(f)];
    EXPECT_LT(row["truth"]["max"].get<double>(), 0.1) << "example frame " << f;
  }
}

// The seed's flag (issue 25): flag.shk walks on its corners in the dynamic
// mode with the corners on their targets; replayed along the wind
// simulation's corners against flag_wind.glb it is nearer the truth than the
// linear blend, and its example frames are the examples.
TEST(DemoTruth, TheFlagWalksAndReplaysItsWindNearerThanTheBlend) {
  const std::string content = SHELLIK_DEMO_CONTENT_DIR;
  const std::string asset = content + "/flag.shk", wind = content + "/flag_wind.track.json",
                    truth = content + "/flag_wind.glb";
  if (!std::filesystem::exists(asset) || !std::filesystem::exists(truth))
    GTEST_SKIP() << "the build's content (" << asset << ", " << truth << ") is not there";
  const std::string dir = scratch_dir("flag");
  CommandResult r = run_command(demo_exe() + " " + quote(asset) + " --headless --frames 24 --mass 0.001 -q" +
                                " --no-text --width 160 --height 120 --report " + quote(dir + "/walk.json"));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  expect_dynamic_report_on_target(dir + "/walk.json");
  const std::string report = dir + "/wind.json";
  r = run_command(demo_exe() + " " + quote(asset) + " --track " + quote(wind) +
                  " --headless --fps 30 --frames 60 --no-text --width 160 --height 120 -q --truth " + quote(truth) +
                  " --report " + quote(report));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const TruthLine line = parse_truth_line(r.out);
  ASSERT_TRUE(line.found) << r.out;
  EXPECT_EQ(line.frames, 60);
  EXPECT_LT(line.mean, line.blend_mean);
  EXPECT_LT(line.aligned, line.blend_aligned);
  std::ifstream in(report);
  const nlohmann::json j = nlohmann::json::parse(in);
  for (const int f : {0, 13, 26, 39, 51}) {  // the examples among the first 60 frames (make_flag's)
    const nlohmann::json& row = j["frames"][static_cast<std::size_t>(f)];
    EXPECT_LT(row["truth"]["max"].get<double>(), 0.1) << "example frame " << f;
  }
}

// Writes a one-triangle glTF (3 vertices, one morph target), its buffer inline.
void write_triangle_gltf(const std::string& path) {
  std::vector<unsigned char> bytes;
  auto put = [&](const void* p, std::size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    bytes.insert(bytes.end(), c, c + n);
  };
  const float positions[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const float delta[9] = {0, 0, 0.1f, 0, 0, 0.1f, 0, 0, 0.1f};
  const std::uint16_t indices[4] = {0, 1, 2, 0};
  put(positions, sizeof(positions));
  put(delta, sizeof(delta));
  put(indices, 6);
  static const char* digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string b64;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t n = (std::uint32_t{bytes[i]} << 16) | (i + 1 < bytes.size() ? std::uint32_t{bytes[i + 1]} << 8 : 0) |
                            (i + 2 < bytes.size() ? std::uint32_t{bytes[i + 2]} : 0);
    b64 += digits[(n >> 18) & 63];
    b64 += digits[(n >> 12) & 63];
    b64 += i + 1 < bytes.size() ? digits[(n >> 6) & 63] : '=';
    b64 += i + 2 < bytes.size() ? digits[n & 63] : '=';
  }
  const nlohmann::json gltf = {
      {"asset", {{"version", "2.0"}}},
      {"scene", 0},
      {"scenes", {{{"nodes", {0}}}}},
      {"nodes", {{{"mesh", 0}}}},
      {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"indices", 2}, {"targets", {{{"POSITION", 1}}}}}}}}}},
      {"buffers", {{{"byteLength", bytes.size()}, {"uri", "data:application/octet-stream;base64," + b64}}}},
      {"bufferViews", {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 36}},
                       {{"buffer", 0}, {"byteOffset", 36}, {"byteLength", 36}},
                       {{"buffer", 0}, {"byteOffset", 72}, {"byteLength", 6}}}},
      {"accessors", {{{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"},
                      {"min", {0, 0, 0}}, {"max", {1, 1, 0}}},
                     {{"bufferView", 1}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"},
                      {"min", {0, 0, 0.1}}, {"max", {0, 0, 0.1}}},
                     {{"bufferView", 2}, {"componentType", 5123}, {"count", 3}, {"type", "SCALAR"}}}}};
  std::ofstream(path) << gltf.dump();
}

TEST(DemoTruth, BadTruthFilesExitWithCode2AndNameTheFile) {
  REQUIRE_DEMO_ASSET();
  const std::string dir = scratch_dir("truth_bad");
  const std::string play = demo_exe() + " " + quote(demo.asset) + " --track " + quote(demo.track) + " --headless -q --frames 2";
  const std::string missing = dir + "/missing.glb";
  CommandResult r = run_command(play + " --truth " + quote(missing));
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("truth '" + missing + "'"), std::string::npos) << r.err;

  const std::string triangle = dir + "/triangle.gltf";
  write_triangle_gltf(triangle);
  r = run_command(play + " --truth " + quote(triangle));
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("truth '" + triangle + "': 3 vertices per frame, the asset's render mesh has "), std::string::npos)
      << r.err;

  const std::string garbage = dir + "/garbage.glb";
  std::ofstream(garbage) << "not a glTF file";
  r = run_command(play + " --truth " + quote(garbage));
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("truth '" + garbage + "'"), std::string::npos) << r.err;

  // A morph-target file has no skinned clip.
  r = run_command(play + " --truth " + quote(triangle) + " --truth-clip Run");
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("truth '" + triangle + "'"), std::string::npos) << r.err;

  // Flags that need others are command-line errors (1), not truth errors.
  r = run_command(play + " --truth-clip Run");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("--truth-clip needs --truth"), std::string::npos) << r.err;
  r = run_command(play + " --side-by-side");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("--side-by-side needs --headless and --truth"), std::string::npos) << r.err;
}

// --side-by-side: truth (green) | shellik (warm) | linear blend (blue), left to right.
TEST(DemoTruth, SideBySideDrawsTruthShellikAndBlendLeftToRight) {
  REQUIRE_DEMO_ASSET();
  const std::string dir = scratch_dir("truth_side");
  const std::string glb = dir + "/played.glb";
  const std::string play = demo_exe() + " " + quote(demo.asset) + " --track " + quote(demo.track) + " --headless -q --fps 24";
  CommandResult r = run_command(play + " --frames 4 --export " + quote(glb));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  r = run_command(play + " --frames 4 --truth " + quote(glb) + " --side-by-side --no-text --validation --width 600 "
                  "--height 200 --out " + quote(dir));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(r.err.find("validation:"), std::string::npos) << r.err;
  const Picture p = load_png(dir + "/frame_0003.png");
  ASSERT_EQ(p.width, 600);
  ASSERT_EQ(p.height, 200);
  // Mean x of each tint's pixels, and how many there are.
  double sum_x[3] = {0, 0, 0}, count[3] = {0, 0, 0};
  for (int y = 0; y < p.height; ++y)
    for (int x = 0; x < p.width; ++x) {
      const unsigned char* c = &p.rgba[static_cast<std::size_t>(4 * (y * p.width + x))];
      const int red = c[0], green = c[1], blue = c[2];
      int k = -1;
      if (green > red + 30 && green > blue + 15) k = 0;                           // truth
      if (red > blue + 40 && red > 60 && !(red > 200 && green > 170)) k = 1;      // shellik (not the markers)
      if (blue > red + 40 && blue > green + 15) k = 2;                            // linear blend
      if (k < 0) continue;
      sum_x[k] += x;
      count[k] += 1;
    }
  const double pixels = static_cast<double>(p.width * p.height);
  for (int k = 0; k < 3; ++k) ASSERT_GT(count[k] / pixels, 0.005) << "copy " << k << " is missing";
  EXPECT_LT(sum_x[0] / count[0], sum_x[1] / count[1]);
  EXPECT_LT(sum_x[1] / count[1], sum_x[2] / count[2]);
}

// A skinned clip as the truth (--truth-clip), sampled at --fps: the clip
// against the asset baked from it (every sixth frame), at rest without a track.
void expect_skinned_clip_sampled_and_wrapped(const std::string& file, const std::string& clip,
                                             const std::string& handle, const std::string& dir) {
  const std::string asset = dir + "/skinned.shk", report = dir + "/r.json";
  CommandResult r = run_command(quote(SHELLIK_BAKE_EXE) + " " + quote(file) + " -o " + quote(asset) + " -q --clip " +
                                clip + "/6 --levels 150 --handle " + handle);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  r = run_command(demo_exe() + " " + quote(asset) + " --headless -q --fps 24 --frames 40 --truth " + quote(file) +
                  " --truth-clip " + clip + " --report " + quote(report));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const TruthLine line = parse_truth_line(r.out);
  ASSERT_TRUE(line.found) << r.out;
  EXPECT_EQ(line.frames, 40);
  std::ifstream in(report);
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["truth"]["clip"], clip);
  const int n = j["truth"]["truth_frames"].get<int>();
  ASSERT_GT(n, 1);
  ASSERT_LT(n, 40) << "the test wants the clip to wrap";
  double most = 0;
  for (const auto& row : j["frames"]) {
    EXPECT_EQ(row["truth"]["frame"].get<int>(), row["frame"].get<int>() % n);
    most = std::max(most, row["truth"]["mean"].get<double>());
  }
  EXPECT_GT(most, 0.1) << "the rest pose is not the " << clip;
}

// On the project's skinned bar (tests/support/skinned_bar.h), so that it runs
// without the shared data: its one-second Bend (24 frames at 24 fps), the
// first vertex of the bar's top ring as the handle.
TEST(DemoTruth, SkinnedClipIsSampledAtTheDemosFpsAndWraps) {
  const std::string dir = scratch_dir("truth_skinned_bar");
  const std::string bar = write_skinned_bar_glb(dir + "/skinned_bar.glb").string();
  expect_skinned_clip_sampled_and_wrapped(bar, "Bend", "top=" + std::to_string(kSkinnedBarVertices - 12), dir);
}

TEST(DemoWindow, OpensAndRendersFramesUnderXvfb) {
  REQUIRE_DEMO_ASSET();
  if (std::system("command -v xvfb-run >/dev/null 2>&1") != 0) GTEST_SKIP() << "xvfb-run is not installed (Debian xvfb)";
  const CommandResult r = run_command("xvfb-run -a -s '-screen 0 800x600x24' " + demo_exe() + " " + quote(demo.asset) +
                                      " --track " + quote(demo.track) + " --frames 5 --width 640 --height 480");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("window: 5 frames shown"), std::string::npos) << r.out;

  // With --truth the window measures every frame it steps and prints the summary.
  const std::string glb = scratch_dir("window_truth") + "/played.glb";
  const CommandResult e = run_command(demo_exe() + " " + quote(demo.asset) + " --track " + quote(demo.track) +
                                      " --headless -q --frames 5 --export " + quote(glb));
  ASSERT_EQ(e.exit_code, 0) << e.out << e.err;
  const CommandResult t = run_command("xvfb-run -a -s '-screen 0 800x600x24' " + demo_exe() + " " + quote(demo.asset) +
                                      " --track " + quote(demo.track) + " --frames 5 --width 640 --height 480 --truth " +
                                      quote(glb));
  ASSERT_EQ(t.exit_code, 0) << t.out << t.err;
  const TruthLine line = parse_truth_line(t.out);
  ASSERT_TRUE(line.found) << t.out;
  EXPECT_EQ(line.frames, 5);
  EXPECT_LT(line.max, 0.01) << "the window plays the exported frames again";
}

}  // namespace
}  // namespace shellik::testing

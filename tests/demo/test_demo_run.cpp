// shellik-demo as a program: a headless run (feet on their targets every
// frame, no NaN, the pictures show the character and it moves), bad input
// (exit code 1 with a message), and the window under Xvfb.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <vector>

#include <nlohmann/json.hpp>

#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#include <stb/stb_image.h>

#include "demo_test_support.h"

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

TEST(DemoWindow, OpensAndRendersFramesUnderXvfb) {
  REQUIRE_DEMO_ASSET();
  if (std::system("command -v xvfb-run >/dev/null 2>&1") != 0) GTEST_SKIP() << "xvfb-run is not installed (Debian xvfb)";
  const CommandResult r = run_command("xvfb-run -a -s '-screen 0 800x600x24' " + demo_exe() + " " + quote(demo.asset) +
                                      " --track " + quote(demo.track) + " --frames 5 --width 640 --height 480");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("window: 5 frames shown"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace shellik::testing

// The Assimp path of the baker on Assimp's own test corpus (Debian's
// assimp-testmodels, /usr/share/assimp/models): real characters no one here
// wrote, in the formats artists and older pipelines hand over. Each test
// skips, saying so, where the corpus is absent.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "shellik/baker/import_assimp.h"
#include "shellik/baker/import_skinned.h"

namespace shellik {
namespace {

namespace fs = std::filesystem;

const fs::path kCorpus = "/usr/share/assimp/models";

#define REQUIRE_CORPUS_FILE(relative)                                                   \
  if (!fs::exists(kCorpus / (relative))) GTEST_SKIP() << "no " << (kCorpus / (relative)) \
                                                      << " (Debian's assimp-testmodels)"

baker::AssimpImportOptions up(const std::string& axis) {
  baker::AssimpImportOptions o;
  o.up = axis;
  return o;
}

double diagonal(const std::vector<Vec3>& p) {
  Vec3 lo = p[0], hi = p[0];
  for (const Vec3& v : p) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  return (hi - lo).norm();
}

// The distinct positions (the welded shell's vertices), sorted.
std::vector<Vec3> distinct(const std::vector<Vec3>& p) {
  std::vector<Vec3> s = p;
  auto less = [](const Vec3& a, const Vec3& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  };
  std::sort(s.begin(), s.end(), less);
  s.erase(std::unique(s.begin(), s.end()), s.end());
  return s;
}

// The largest distance from a point of `a` to its nearest in `b`.
double one_sided_distance(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double worst = 0;
  for (const Vec3& p : a) {
    double best = INFINITY;
    for (const Vec3& q : b) best = std::min(best, (p - q).squaredNorm());
    worst = std::max(worst, std::sqrt(best));
  }
  return worst;
}

PoseSet read(const fs::path& file, const baker::AssimpImportOptions& options = {}) {
  PoseSet poses;
  std::vector<std::string> notes;
  const Status s = baker::import_pose_set_assimp(file.string(), options, &poses, &notes);
  EXPECT_TRUE(s.ok()) << s.message();
  return poses;
}

// Issue 23: the same Wuson, exported by its author to four formats, reads as
// one welded shell: the same distinct positions both ways, within the
// formats' precision (SMD and X are text with 6 decimals). The X file comes
// in as the others' mirror image along z, outward facing (its exporter wrote
// right-handed data, which Assimp's left- to right-handed conversion then
// mirrors), hence --mirror z; without it the test fails by 18% of the
// diagonal.
TEST(ImportAssimp, WusonRestMeshAgreesAcrossXSmdB3dMs3d) {
  REQUIRE_CORPUS_FILE("B3D/WusonBlitz.b3d");
  baker::AssimpImportOptions pose_itself;  // the static formats need an example: themselves
  pose_itself.pose_files = {(kCorpus / "B3D/WusonBlitz.b3d").string()};
  const std::vector<Vec3> reference = distinct(read(kCorpus / "B3D/WusonBlitz.b3d", pose_itself).rest);
  const double diag = diagonal(reference);
  ASSERT_GT(reference.size(), 1000u);
  struct Case {
    const char* file;
    baker::AssimpImportOptions options;
  };
  baker::AssimpImportOptions ms3d_pose;
  ms3d_pose.pose_files = {(kCorpus / "MS3D/Wuson.ms3d").string()};
  baker::AssimpImportOptions smd_pose;
  smd_pose.pose_files = {(kCorpus / "SMD/WusonSMD.smd").string()};
  baker::AssimpImportOptions x;
  x.mirror = "z";
  for (const Case& c : {Case{"X/Testwuson.X", x}, Case{"SMD/WusonSMD.smd", smd_pose}, Case{"MS3D/Wuson.ms3d", ms3d_pose}}) {
    const std::vector<Vec3> other = distinct(read(kCorpus / c.file, c.options).rest);
    const double there = one_sided_distance(other, reference) / diag, back = one_sided_distance(reference, other) / diag;
    EXPECT_LT(there, 1e-5) << c.file << ": a vertex " << there << " of the diagonal from the B3D's";
    EXPECT_LT(back, 1e-5) << c.file << ": a B3D vertex " << back << " of the diagonal from this file's";
    // X's text leaves 6 seam copies a rounding apart (not bit-identical):
    // the same shell within the precision, with a few more distinct points.
    EXPECT_NEAR(static_cast<double>(other.size()), static_cast<double>(reference.size()),
                0.005 * static_cast<double>(reference.size()))
        << c.file;
  }
}

// A static mesh says why it cannot bake alone, and bakes with --pose.
TEST(ImportAssimp, StaticMeshIsRefusedWithTheReasonOrTakesPoseFiles) {
  REQUIRE_CORPUS_FILE("B3D/WusonBlitz.b3d");
  for (const char* file : {"B3D/WusonBlitz.b3d", "MS3D/Wuson.ms3d", "FBX/spider.fbx"}) {
    PoseSet poses;
    poses.rest = {Vec3::Zero()};  // must stay as it was
    const Status s = baker::import_pose_set_assimp((kCorpus / file).string(), {}, &poses, nullptr);
    EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument) << file;
    EXPECT_NE(std::string(s.message()).find("static mesh"), std::string::npos) << s.message();
    EXPECT_NE(std::string(s.message()).find("--pose"), std::string::npos) << s.message();
    EXPECT_EQ(poses.rest.size(), 1u);
  }
  baker::AssimpImportOptions options;
  options.pose_files = {(kCorpus / "MS3D/Wuson.ms3d").string()};
  PoseSet poses;
  ASSERT_TRUE(baker::import_pose_set_assimp((kCorpus / "MS3D/Wuson.ms3d").string(), options, &poses, nullptr).ok());
  EXPECT_EQ(poses.examples.size(), 1u);
  EXPECT_EQ(poses.names[0], "Wuson");
  // --pose on a file with motion of its own is refused, saying what it has.
  baker::AssimpImportOptions animated;
  animated.pose_files = {(kCorpus / "X/Testwuson.X").string()};
  const Status has_motion = baker::import_pose_set_assimp((kCorpus / "X/Testwuson.X").string(), animated, &poses, nullptr);
  EXPECT_EQ(has_motion.code(), ErrorCode::kInvalidArgument);
  EXPECT_NE(std::string(has_motion.message()).find("this file has animations"), std::string::npos)
      << has_motion.message();
  // A pose of another connectivity is refused.
  options.pose_files = {(kCorpus / "MD2/sydney.md2").string()};
  EXPECT_EQ(baker::import_pose_set_assimp((kCorpus / "MS3D/Wuson.ms3d").string(), options, &poses, nullptr).code(),
            ErrorCode::kConnectivityMismatch);
}

// MD2: one keyframe per Assimp read; frames by index or by animation name.
TEST(ImportAssimp, Md2KeyframesByIndexAndByAnimation) {
  REQUIRE_CORPUS_FILE("MD2/sydney.md2");
  const fs::path file = kCorpus / "MD2/sydney.md2";
  const PoseSet defaults = read(file);
  // The first frame of each named animation but the first (frame 0 is rest).
  EXPECT_EQ(defaults.examples.size(), 15u);
  EXPECT_EQ(defaults.names[0], "run001");
  baker::AssimpImportOptions run;
  run.samples.push_back(baker::ClipSample{"run", {}, 0, 30});
  const PoseSet running = read(file, run);
  ASSERT_EQ(running.examples.size(), 6u);
  EXPECT_EQ(running.names[5], "run006");
  // The frames move: each differs from the rest and from the one before.
  const double diag = diagonal(running.rest);
  for (std::size_t k = 0; k < running.examples.size(); ++k) {
    double moved = 0;
    const auto& previous = k == 0 ? running.rest : running.examples[k - 1];
    for (std::size_t v = 0; v < running.rest.size(); ++v)
      moved = std::max(moved, (running.examples[k][v] - previous[v]).norm());
    EXPECT_GT(moved / diag, 1e-3) << running.names[k];
  }
  // By index: frame 40 is run001.
  baker::AssimpImportOptions index;
  index.keyframes = {40};
  const PoseSet frame40 = read(file, index);
  ASSERT_EQ(frame40.examples.size(), 1u);
  EXPECT_EQ(frame40.names[0], "run001");
  EXPECT_EQ(frame40.examples[0], running.examples[0]);
  // Out of range, unknown names, times: refused, saying what there is.
  PoseSet out;
  index.keyframes = {198};
  Status s = baker::import_pose_set_assimp(file.string(), index, &out, nullptr);
  EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument);
  EXPECT_NE(std::string(s.message()).find("frames 0 to 197"), std::string::npos) << s.message();
  run.samples = {baker::ClipSample{"fly", {}, 0, 30}};
  s = baker::import_pose_set_assimp(file.string(), run, &out, nullptr);
  EXPECT_NE(std::string(s.message()).find("\"crwalk\""), std::string::npos) << s.message();
  run.samples = {baker::ClipSample{"run", {0.5}, 0, 30}};
  EXPECT_EQ(baker::import_pose_set_assimp(file.string(), run, &out, nullptr).code(), ErrorCode::kInvalidArgument);
}

// Skinned clips (bones + aiAnimation) are sampled as --clip samples glTF's.
TEST(ImportAssimp, SkinnedClipsAreSampledLikeGltfClips) {
  REQUIRE_CORPUS_FILE("X/Testwuson.X");
  const fs::path file = kCorpus / "X/Testwuson.X";
  const PoseSet all = read(file, up("-z"));
  // Two clips that move, 8 times each; "Wuson_Bind" holds one time only.
  ASSERT_EQ(all.examples.size(), 16u);
  EXPECT_EQ(all.names[0], "Wuson_Run@0.000");
  baker::AssimpImportOptions walk = up("-z");
  walk.samples.push_back(baker::ClipSample{"Wuson_Walk", {0.5, 1.0}, 0, 30});
  const PoseSet two = read(file, walk);
  ASSERT_EQ(two.examples.size(), 2u);
  EXPECT_EQ(two.names[1], "Wuson_Walk@1.000");
  const double diag = diagonal(two.rest);
  double moved = 0;
  for (std::size_t v = 0; v < two.rest.size(); ++v) moved = std::max(moved, (two.examples[0][v] - two.examples[1][v]).norm());
  EXPECT_GT(moved / diag, 1e-2) << "two times of a walk should differ";
  PoseSet out;
  walk.samples = {baker::ClipSample{"Wuson_Fly", {}, 0, 30}};
  Status s = baker::import_pose_set_assimp(file.string(), walk, &out, nullptr);
  EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument);
  EXPECT_NE(std::string(s.message()).find("\"Wuson_Walk\""), std::string::npos) << s.message();
  walk.samples = {baker::ClipSample{"Wuson_Walk", {99.0}, 0, 30}};
  EXPECT_EQ(baker::import_pose_set_assimp(file.string(), walk, &out, nullptr).code(), ErrorCode::kInvalidArgument);
}

// An FBX that Assimp itself writes from a shared glTF character reads as
// the glTF importer reads the glTF, within 1e-5 of the diagonal: the rest
// pose and each clip's first and last keys (skinning, bones, key values).
// Three slips of Assimp 5.2's FBX writer, each measured here, shape the test:
//   - its binary FBX cannot be read back ("block offset is out of range"):
//     ASCII FBX;
//   - it declares UnitScaleFactor 1 (centimetres) for glTF's metres, so the
//     baker's poses are 1/100 of the glTF's, as the file says: scaled back;
//   - it rewrites the key times (Fox's Walk, 0.708 s, becomes 708 s), so
//     only the first and last keys can be compared, not times between.
TEST(ImportAssimp, FbxWrittenFromGltfMatchesTheGltfImport) {
  const fs::path gltf = fs::path(SHELLIK_TEST_DATA_DIR) / "skinned/Fox.glb";
  if (!fs::exists(gltf)) GTEST_SKIP() << "no " << gltf;
  if (std::system("command -v assimp > /dev/null 2>&1") != 0) GTEST_SKIP() << "no assimp CLI (assimp-utils)";
  const fs::path dir = fs::temp_directory_path() / ("shellik_assimp_fbx_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path fbx = dir / "Fox.fbx";
  ASSERT_EQ(std::system(("assimp export " + gltf.string() + " " + fbx.string() + " -ffbxa > /dev/null 2>&1").c_str()), 0);
  baker::SkinnedGltf skinned;
  ASSERT_TRUE(baker::SkinnedGltf::load(gltf.string(), -1, &skinned).ok());
  std::vector<baker::ClipInfo> fbx_clips;
  ASSERT_TRUE(baker::list_assimp_clips(fbx.string(), &fbx_clips).ok());
  ASSERT_EQ(fbx_clips.size(), skinned.clips().size());
  baker::SkinnedImportOptions from_gltf;
  baker::AssimpImportOptions from_fbx;
  for (std::size_t c = 0; c < fbx_clips.size(); ++c) {
    const baker::ClipInfo& g = skinned.clips()[c];
    ASSERT_EQ(fbx_clips[c].name, g.name);
    from_gltf.samples.push_back(baker::ClipSample{g.name, {g.start, g.end}, 0, 30});
    from_fbx.samples.push_back(baker::ClipSample{g.name, {fbx_clips[c].start, fbx_clips[c].end}, 0, 30});
  }
  PoseSet a, b;
  ASSERT_TRUE(baker::import_pose_set_skinned(gltf.string(), from_gltf, &a).ok());
  std::vector<std::string> notes;
  const Status s = baker::import_pose_set_assimp(fbx.string(), from_fbx, &b, &notes);
  fs::remove_all(dir);
  ASSERT_TRUE(s.ok()) << s.message();
  ASSERT_EQ(a.rest.size(), b.rest.size());
  ASSERT_EQ(a.triangles, b.triangles);
  ASSERT_EQ(a.examples.size(), b.examples.size());
  const bool said_units = std::any_of(notes.begin(), notes.end(),
                                      [](const std::string& n) { return n.find("to metres") != std::string::npos; });
  EXPECT_TRUE(said_units) << "the notes should say the centimetres were scaled";
  const double diag = diagonal(a.rest);
  auto worst = [&](const std::vector<Vec3>& p, const std::vector<Vec3>& q) {
    double w = 0;
    for (std::size_t v = 0; v < p.size(); ++v) w = std::max(w, (p[v] - 100.0 * q[v]).norm());
    return w / diag;
  };
  EXPECT_LT(worst(a.rest, b.rest), 1e-5);
  for (std::size_t k = 0; k < a.examples.size(); ++k)
    EXPECT_LT(worst(a.examples[k], b.examples[k]), 1e-5) << a.names[k] << " / " << b.names[k];
}

// Bad files: an error with the reason, *out untouched, never a crash.
TEST(ImportAssimp, BadFilesAreRefused) {
  REQUIRE_CORPUS_FILE("X/Testwuson.X");
  const fs::path dir = fs::temp_directory_path() / ("shellik_assimp_bad_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ifstream in(kCorpus / "X/Testwuson.X", std::ios::binary);
  const std::string x((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ifstream smd_in(kCorpus / "SMD/WusonSMD.smd", std::ios::binary);
  std::string smd((std::istreambuf_iterator<char>(smd_in)), std::istreambuf_iterator<char>());
  // NaN in the first vertex line of the triangles block.
  const std::size_t tri = smd.find("triangles");
  ASSERT_NE(tri, std::string::npos);
  const std::size_t line = smd.find('\n', smd.find('\n', tri + 10) + 1) + 1;  // past the material name
  const std::size_t first_space = smd.find(' ', line);
  smd.replace(first_space + 1, smd.find(' ', first_space + 1) - first_space - 1, "nan");
  struct Bad {
    const char* name;
    std::string bytes;
  };
  for (const Bad& bad : {Bad{"truncated.x", x.substr(0, x.size() / 3)}, Bad{"magic.md2", std::string(4096, 'Q')},
                         Bad{"empty.x", "xof 0303txt 0032\n"}, Bad{"nan.smd", smd}, Bad{"zero.fbx", ""}}) {
    const fs::path file = dir / bad.name;
    std::ofstream(file, std::ios::binary) << bad.bytes;
    PoseSet out;
    out.rest = {Vec3::Ones()};
    const Status s = baker::import_pose_set_assimp(file.string(), {}, &out, nullptr);
    EXPECT_FALSE(s.ok()) << bad.name;
    EXPECT_NE(std::string(s.message()).find(bad.name), std::string::npos) << s.message();
    EXPECT_EQ(out.rest.size(), 1u) << bad.name;
  }
  PoseSet out;
  EXPECT_FALSE(baker::import_pose_set_assimp((dir / "missing.x").string(), {}, &out, nullptr).ok());
  EXPECT_EQ(baker::import_pose_set_assimp((kCorpus / "X/Testwuson.X").string(), up("+w"), &out, nullptr).code(),
            ErrorCode::kInvalidArgument);
  fs::remove_all(dir);
}

// The CLI routes every format but glTF and OBJ here; bad input is exit 2
// and no output.
TEST(ImportAssimp, CliBakesAnXCharacterAndRefusesABadFileWithExit2) {
  REQUIRE_CORPUS_FILE("X/BCN_Epileptic.X");
  const fs::path dir = fs::temp_directory_path() / ("shellik_assimp_cli_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string bake = SHELLIK_BAKE_EXE;
  const fs::path good = dir / "epileptic.shk", bad = dir / "bad.shk", broken = dir / "broken.smd";
  std::ofstream(broken) << "version 1\nnodes\n0 \"root\" -1\nend\nskeleton\ntime 0\n0 nan 0 0 0 0 0\nend\n";
  const int ok = std::system((bake + " " + (kCorpus / "X/BCN_Epileptic.X").string() + " -o " + good.string() +
                              " --levels 150 -q > /dev/null 2>&1").c_str());
  EXPECT_TRUE(WIFEXITED(ok) && WEXITSTATUS(ok) == 0);
  EXPECT_TRUE(fs::exists(good));
  const int refused = std::system((bake + " " + broken.string() + " -o " + bad.string() + " -q > /dev/null 2>&1").c_str());
  EXPECT_TRUE(WIFEXITED(refused) && WEXITSTATUS(refused) == 2) << refused;
  EXPECT_FALSE(fs::exists(bad));
  const int usage = std::system((bake + " " + (kCorpus / "X/BCN_Epileptic.X").string() + " -o " + bad.string() +
                                 " --handle-node foot=Bip01 -q > /dev/null 2>&1").c_str());
  EXPECT_TRUE(WIFEXITED(usage) && WEXITSTATUS(usage) == 1);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace shellik

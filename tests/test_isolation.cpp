// The importer's isolation (import_assimp.h, "Isolation"): Assimp in a child
// process with memory and time limits, its scene sent back as checked bytes
// (assimp_wire.h), and the baker's own readers checking counts against the
// bytes before they allocate. The hostile files (tests/data/hostile/) are a
// few hundred bytes each whose headers claim billions of elements: the baker
// must exit with its documented code within 5 s and 300 MiB of peak resident
// memory (its own and the importer child's), and write nothing.
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "assimp_wire.h"
#include "import_isolated.h"
#include "shellik/baker/import_assimp.h"

namespace shellik {
namespace {

namespace fs = std::filesystem;

const fs::path kHostile = fs::path(SHELLIK_SOURCE_DIR) / "tests/data/hostile";

struct BakeRun {
  int exit_code = -1;
  double seconds = 0;
  long peak_kib = 0;  // the largest of the baker and its importer child
  std::string stderr_text;
};

// Runs shellik-bake with `args`, measuring the wall clock and the peak
// resident memory of it and its children (wait4's rusage includes them).
BakeRun run_baker(const std::vector<std::string>& args) {
  const fs::path err = fs::temp_directory_path() / ("shellik_isolation_" + std::to_string(::getpid()) + ".err");
  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::vector<char*> argv;
    std::string exe = SHELLIK_BAKE_EXE;
    argv.push_back(exe.data());
    std::vector<std::string> copy = args;
    for (std::string& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (std::freopen(err.c_str(), "w", stderr) == nullptr) ::_exit(120);
    ::execv(exe.c_str(), argv.data());
    ::_exit(121);
  }
  BakeRun run;
  int status = 0;
  rusage usage{};
  ::wait4(pid, &status, 0, &usage);
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  run.peak_kib = usage.ru_maxrss;
  std::FILE* f = std::fopen(err.c_str(), "r");
  if (f != nullptr) {
    char buffer[4096];
    std::size_t n = 0;
    while ((n = std::fread(buffer, 1, sizeof buffer, f)) > 0) run.stderr_text.append(buffer, n);
    std::fclose(f);
  }
  fs::remove(err);
  return run;
}

struct Hostile {
  const char* file;
  int exit_code;        // 6: the importer's process ran out of memory; 2: refused as malformed
  const char* message;  // a part of what the baker says
};

// Under a sanitizer there is no address-space limit (import_isolated.cpp):
// the child's huge allocation is the sanitizer's own out-of-memory report,
// which the child turns into its out-of-memory exit (under ASan), or the
// resident check stops it; and the shadow memory adds to the resident peak:
// the codes and messages hold, the time and memory budgets are the Release
// build's.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif
#else
constexpr bool kSanitized = false;
#endif

void PrintTo(const Hostile& h, std::ostream* os) { *os << h.file; }

class HostileFile : public ::testing::TestWithParam<Hostile> {};

TEST_P(HostileFile, TheBakerExitsWithItsCodeQuicklyInLittleMemoryAndWritesNothing) {
  const Hostile& h = GetParam();
  const fs::path input = kHostile / h.file;
  ASSERT_TRUE(fs::exists(input)) << input;
  const fs::path out = fs::temp_directory_path() / ("hostile_" + std::to_string(::getpid()) + ".shk");
  fs::remove(out);
  const BakeRun run = run_baker({input.string(), "-o", out.string(), "-q"});
  EXPECT_EQ(run.exit_code, h.exit_code) << run.stderr_text;
  EXPECT_NE(run.stderr_text.find(h.message), std::string::npos) << run.stderr_text;
  EXPECT_NE(run.stderr_text.find(h.file), std::string::npos) << "the message names the file: " << run.stderr_text;
  EXPECT_FALSE(fs::exists(out));
  for (const auto& e : fs::directory_iterator(fs::temp_directory_path()))
    EXPECT_EQ(e.path().filename().string().find(out.filename().string()), std::string::npos) << e.path();
  if (!kSanitized) {
    EXPECT_LT(run.seconds, 5.0) << h.file;
    EXPECT_LT(run.peak_kib, 300 * 1024) << h.file;
  }
  std::printf("%s: exit %d in %.2f s, peak %ld KiB\n", h.file, run.exit_code, run.seconds, run.peak_kib);
}

INSTANTIATE_TEST_SUITE_P(
    Corpus, HostileFile,
    ::testing::Values(
        // Through Assimp: the child runs out of its address space at once.
        Hostile{"vertices_2g_ascii.ply", 6, "the importer ran out of memory"},
        Hostile{"vertices_400m_binary.ply", 6, "the importer ran out of memory"},
        Hostile{"faces_2g_binary.ply", 6, "the importer ran out of memory"},
        Hostile{"mesh_2g_vertices.x", 6, "the importer ran out of memory"},
        Hostile{"mesh_2g_faces.x", 6, "the importer ran out of memory"},
        // Assimp's own size checks refuse these as malformed.
        Hostile{"triangles_4g.stl", 2, "Assimp cannot read it"},
        Hostile{"frames_huge.md2", 2, "Assimp cannot read it"},
        // The baker's own readers: counts against the bytes that hold them.
        Hostile{"accessor_2g.gltf", 2, "2000000000 elements"},
        Hostile{"indices_2g.gltf", 2, "1999999998"},
        Hostile{"sparse_2g.gltf", 2, "implausible"},
        Hostile{"buffer_4g.gltf", 2, "not a valid glTF file"},
        Hostile{"index_2g.obj", 2, "out of range"},
        Hostile{"index_negative_2g.obj", 2, "out of range"}),
    [](const ::testing::TestParamInfo<Hostile>& param) {
      std::string name = param.param.file;
      for (char& c : name)
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
      return name;
    });

TEST(Isolation, TheLimitsAreOptionsAndAFileTooBigForThemIsTheImportersFailure) {
  // A valid small X mesh passes with a tight limit; the hostile one fails
  // with the limit named, whatever the limit.
  const fs::path out = fs::temp_directory_path() / ("limits_" + std::to_string(::getpid()) + ".shk");
  const BakeRun run = run_baker({(kHostile / "mesh_2g_vertices.x").string(), "-o", out.string(), "-q",
                             "--import-memory-mib", "64", "--import-seconds", "3"});
  EXPECT_EQ(run.exit_code, 6) << run.stderr_text;
  if (!kSanitized) {
    EXPECT_NE(run.stderr_text.find("64 MiB, --import-memory-mib"), std::string::npos) << run.stderr_text;
  }
  const BakeRun bad = run_baker({(kHostile / "mesh_2g_vertices.x").string(), "-o", out.string(), "--import-seconds", "0"});
  EXPECT_EQ(bad.exit_code, 1) << "a limit out of range is a bad command line: " << bad.stderr_text;
  EXPECT_FALSE(fs::exists(out));
}

TEST(Isolation, TheChildsSceneIsBitForBitTheInProcessOne) {
  const fs::path corpus = "/usr/share/assimp/models";
  for (const char* file : {"X/Testwuson.X", "SMD/WusonSMD.smd", "MD2/faerie.md2"}) {
    if (!fs::exists(corpus / file)) GTEST_SKIP() << "no " << (corpus / file) << " (Debian's assimp-testmodels)";
    baker::AssimpImportOptions isolated, here;
    here.isolation.child_process = false;
    if (std::string(file).ends_with("md2")) isolated.keyframes = here.keyframes = {1, 5};
    PoseSet a, b;
    std::vector<std::string> notes_a, notes_b;
    const Status sa = baker::import_pose_set_assimp((corpus / file).string(), isolated, &a, &notes_a);
    const Status sb = baker::import_pose_set_assimp((corpus / file).string(), here, &b, &notes_b);
    ASSERT_EQ(sa.code(), sb.code()) << file << ": " << sa.message() << " / " << sb.message();
    EXPECT_STREQ(sa.message(), sb.message());
    if (!sa.ok()) continue;
    EXPECT_EQ(a.rest, b.rest) << file;
    EXPECT_EQ(a.examples, b.examples) << file;
    EXPECT_EQ(a.triangles, b.triangles) << file;
    EXPECT_EQ(a.names, b.names) << file;
    EXPECT_EQ(notes_a, notes_b) << file;
  }
}

// run_isolated itself: each way a child can end.
baker::ImportIsolation limits(double seconds, std::size_t mib) {
  baker::ImportIsolation l;
  l.seconds = seconds;
  l.memory_mib = mib;
  return l;
}

TEST(Isolation, AChildsBytesAndStatusComeBackAsTheyWere) {
  std::vector<unsigned char> reply;
  Status s = baker::detail::run_isolated(limits(10, 256), "f", [](std::vector<unsigned char>* out) {
    for (int i = 0; i < 300000; ++i) out->push_back(static_cast<unsigned char>(i * 7));  // more than a pipe holds
    return Status::ok_status();
  }, &reply);
  ASSERT_TRUE(s.ok()) << s.message();
  ASSERT_EQ(reply.size(), 300000u);
  for (int i = 0; i < 300000; i += 997) EXPECT_EQ(reply[static_cast<std::size_t>(i)], static_cast<unsigned char>(i * 7));
  s = baker::detail::run_isolated(limits(10, 256), "f", [](std::vector<unsigned char>*) {
    return Status::error(ErrorCode::kIndexOutOfRange, "f: mesh 3, face 7: index 9 >= 4 vertices");
  }, &reply);
  EXPECT_EQ(s.code(), ErrorCode::kIndexOutOfRange);
  EXPECT_STREQ(s.message(), "f: mesh 3, face 7: index 9 >= 4 vertices");
}

TEST(Isolation, ACrashOutOfMemoryOrTimeoutIsTheImportersFailureNamingWhich) {
  std::vector<unsigned char> reply{1, 2, 3};
  Status s = baker::detail::run_isolated(limits(10, 256), "crash.x", [](std::vector<unsigned char>*) {
    std::raise(SIGSEGV);
    return Status::ok_status();
  }, &reply);
  EXPECT_EQ(s.code(), ErrorCode::kImporterFailed);
  EXPECT_NE(std::string(s.message()).find("crash.x: the importer crashed (SIGSEGV"), std::string::npos) << s.message();
  s = baker::detail::run_isolated(limits(10, 64), "big.x", [](std::vector<unsigned char>*) {
    // Touched memory, growing past the limit: the resident check (and, in
    // a Release build, the address-space limit) stops it.
    std::vector<std::vector<char>> hog;
    for (;;) hog.emplace_back(std::size_t{8} << 20, 'x');
    return Status::ok_status();
  }, &reply);
  EXPECT_EQ(s.code(), ErrorCode::kImporterFailed);
  EXPECT_NE(std::string(s.message()).find("big.x: the importer ran out of memory (64 MiB"), std::string::npos)
      << s.message();
  const auto start = std::chrono::steady_clock::now();
  s = baker::detail::run_isolated(limits(0.3, 64), "slow.x", [](std::vector<unsigned char>*) {
    std::this_thread::sleep_for(std::chrono::seconds(30));
    return Status::ok_status();
  }, &reply);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(s.code(), ErrorCode::kImporterFailed);
  EXPECT_NE(std::string(s.message()).find("slow.x: the importer ran out of time"), std::string::npos) << s.message();
  EXPECT_LT(seconds, 3.0);
  EXPECT_EQ(reply, (std::vector<unsigned char>{1, 2, 3})) << "a failed child leaves the reply as it was";
}

// The worker serves one request after another, and a new worker takes over
// after one dies.
Status serve_test(std::span<const unsigned char> request, std::vector<unsigned char>* reply) {
  const std::string what(reinterpret_cast<const char*>(request.data()), request.size());
  if (what == "crash") std::raise(SIGSEGV);
  if (what == "hang") std::this_thread::sleep_for(std::chrono::seconds(30));
  if (what == "refuse") return Status::error(ErrorCode::kEmptyMesh, "no mesh here");
  reply->assign(request.begin(), request.end());
  const std::int32_t pid = ::getpid();
  const auto* b = reinterpret_cast<const unsigned char*>(&pid);
  reply->insert(reply->end(), b, b + 4);
  return Status::ok_status();
}

TEST(Isolation, TheWorkerServesRequestsInTurnAndIsReplacedAfterItDies) {
  auto ask = [](const std::string& what, std::vector<unsigned char>* reply, double seconds = 10) {
    return baker::detail::run_in_worker(limits(seconds, 256), "w", serve_test,
                                        std::span(reinterpret_cast<const unsigned char*>(what.data()), what.size()),
                                        reply);
  };
  std::vector<unsigned char> a, b, c;
  ASSERT_TRUE(ask("one", &a).ok());
  ASSERT_TRUE(ask("two", &b).ok());
  auto pid_of = [](const std::vector<unsigned char>& r) {
    std::int32_t pid = 0;
    std::memcpy(&pid, r.data() + r.size() - 4, 4);
    return pid;
  };
  ASSERT_EQ(a.size(), 7u);
  EXPECT_EQ(pid_of(a), pid_of(b)) << "the same worker served both";
  EXPECT_NE(pid_of(a), ::getpid()) << "not this process";
  const Status refused = ask("refuse", &c);
  EXPECT_EQ(refused.code(), ErrorCode::kEmptyMesh);
  EXPECT_STREQ(refused.message(), "no mesh here");
  const Status crashed = ask("crash", &c);
  EXPECT_EQ(crashed.code(), ErrorCode::kImporterFailed);
  EXPECT_NE(std::string(crashed.message()).find("w: the importer crashed (SIGSEGV"), std::string::npos)
      << crashed.message();
  const Status hung = ask("hang", &c, 0.3);
  EXPECT_NE(std::string(hung.message()).find("ran out of time"), std::string::npos) << hung.message();
  ASSERT_TRUE(ask("three", &c).ok()) << "a new worker after the crash and the timeout";
  EXPECT_EQ(c.size(), 9u);
  EXPECT_NE(pid_of(c), pid_of(a));
}

// The wire: a small model that has every field.
baker::detail::AssimpModel small_model() {
  baker::detail::AssimpModel m;
  m.nodes.push_back({"root", -1, Eigen::Matrix4d::Identity()});
  m.nodes.push_back({"bone", 0, Eigen::Matrix4d::Identity() * 2});
  baker::detail::AssimpPart p;
  p.name = "root/mesh";
  p.node = 0;
  p.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  p.triangles = {Triangle{0, 1, 2}};
  p.bones.push_back({1, Eigen::Matrix4d::Identity()});
  p.influence_begin = {0, 1, 2, 2};
  p.influences = {{0, 1.0}, {0, 0.5}};
  p.seam_leader = {0, 1, 2};
  p.targets = {{Vec3(0, 0, 1), Vec3(1, 0, 1), Vec3(0, 1, 1)}, {}};
  p.target_names = {"up", "none"};
  m.parts.push_back(p);
  baker::detail::AssimpAnimation a;
  a.name = "walk";
  a.last_tick = 10;
  baker::detail::AssimpChannel c;
  c.node = 1;
  c.positions = {{0, Vec3(0, 0, 0)}, {10, Vec3(1, 0, 0)}};
  c.rotations = {{5, Eigen::Quaterniond::Identity()}};
  a.channels.push_back(c);
  m.animations.push_back(a);
  m.notes = {"a note"};
  m.unit_scale = 0.01;
  m.up_axis = 2;
  return m;
}

TEST(AssimpWire, ARoundTripKeepsEveryBit) {
  const baker::detail::AssimpModel m = small_model();
  std::vector<unsigned char> bytes;
  baker::detail::write_assimp_model(m, &bytes);
  baker::detail::AssimpModel back;
  ASSERT_TRUE(baker::detail::read_assimp_model(bytes, "f", &back).ok());
  std::vector<unsigned char> again;
  baker::detail::write_assimp_model(back, &again);
  EXPECT_EQ(bytes, again);
  std::vector<Vec3> a, b;
  ASSERT_TRUE(baker::detail::pose_assimp_model(m, 0, 0.2, 0, &a).ok());
  ASSERT_TRUE(baker::detail::pose_assimp_model(back, 0, 0.2, 0, &b).ok());
  EXPECT_EQ(a, b);
}

TEST(AssimpWire, EveryTruncationAndEveryHugeCountIsRefusedBeforeAllocating) {
  std::vector<unsigned char> bytes;
  baker::detail::write_assimp_model(small_model(), &bytes);
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    baker::detail::AssimpModel back;
    const Status s = baker::detail::read_assimp_model(std::span(bytes.data(), n), "f", &back);
    ASSERT_EQ(s.code(), ErrorCode::kCorruptAsset) << n;
  }
  // Every 8-byte-aligned word set to 2^62 in turn: a count is refused
  // against the bytes left (no allocation of 2^62 elements), anything else
  // is refused or reads as some model the checks accept.
  std::size_t refused = 0;
  for (std::size_t at = 8; at + 8 <= bytes.size(); ++at) {
    std::vector<unsigned char> bad = bytes;
    const std::uint64_t huge = std::uint64_t{1} << 62;
    std::memcpy(bad.data() + at, &huge, 8);
    baker::detail::AssimpModel back;
    const Status s = baker::detail::read_assimp_model(bad, "f", &back);
    if (!s.ok()) {
      ++refused;
      EXPECT_NE(std::string(s.message()).find("the importer's scene"), std::string::npos) << s.message();
    }
  }
  EXPECT_GT(refused, 100u);  // the counts, indices and magic among the words
}

TEST(AssimpWire, IndicesOutOfRangeAreRefusedByName) {
  auto refused = [](baker::detail::AssimpModel m) {
    std::vector<unsigned char> bytes;
    baker::detail::write_assimp_model(m, &bytes);
    baker::detail::AssimpModel back;
    return std::string(baker::detail::read_assimp_model(bytes, "f", &back).message());
  };
  baker::detail::AssimpModel m = small_model();
  m.nodes[1].parent = 1;
  EXPECT_NE(refused(m).find("node 1: parent 1"), std::string::npos);
  m = small_model();
  m.parts[0].triangles[0][2] = 3;
  EXPECT_NE(refused(m).find("triangle index 3 of 3"), std::string::npos);
  m = small_model();
  m.parts[0].influences[1].first = 4;
  EXPECT_NE(refused(m).find("influence of bone 4"), std::string::npos);
  m = small_model();
  m.parts[0].seam_leader[1] = 2;
  EXPECT_NE(refused(m).find("vertex 1 leads by a later one"), std::string::npos);
  m = small_model();
  m.animations[0].channels[0].node = 7;
  EXPECT_NE(refused(m).find("channel on node 7"), std::string::npos);
  m = small_model();
  m.parts[0].influence_begin.back() = 9;
  EXPECT_NE(refused(m).find("influence offsets"), std::string::npos);
}

}  // namespace
}  // namespace shellik

// shellik-bake as a build pipeline runs it: exit codes, messages, and no
// output file (and an old one untouched) whenever something is wrong.
#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "shellik/baker/asset_writer.h"
#include "shellik/baker/import.h"
#include "shellik/content/shapes.h"
#include "shellik/version.h"
#include "test_meshes.h"

namespace shellik {
namespace {

namespace fs = std::filesystem;

class BakeCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("shellik_cli_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Runs shellik-bake with `args`; returns its exit code (-1 when a signal
  // ended it), stderr in *err. A nonzero `file_size_limit` runs it under that
  // RLIMIT_FSIZE, the way a full disk looks to a writer (SIGXFSZ left at its
  // default: the baker must ignore it itself, or be killed mid-write).
  int run(const std::string& args, std::string* err = nullptr, rlim_t file_size_limit = 0) {
    const fs::path log = dir_ / "stderr.txt";
    const std::string command = std::string(SHELLIK_BAKE_EXE) + " " + args + " > " + (dir_ / "stdout.txt").string() +
                                " 2> " + log.string();
    int status = -1;
    if (file_size_limit == 0) {
      status = std::system(command.c_str());
    } else {
      const pid_t child = ::fork();
      if (child == 0) {
        const rlimit limit{file_size_limit, file_size_limit};
        std::signal(SIGXFSZ, SIG_DFL);
        if (::setrlimit(RLIMIT_FSIZE, &limit) == 0) ::execl("/bin/sh", "sh", "-c", command.c_str(), nullptr);
        ::_exit(127);
      }
      if (child < 0 || ::waitpid(child, &status, 0) != child) return -1;
    }
    if (err != nullptr) *err = read(log);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  static std::string read(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  void write(const fs::path& p, const std::string& text) {
    std::ofstream out(p, std::ios::binary);
    out << text;
  }
  // The bar as OBJ files: reference + its example poses.
  std::string bar_obj_args() {
    const PoseSet bar = content::make_bar_pose_set();
    auto obj = [&](const std::vector<Vec3>& positions, const fs::path& path) {
      std::ostringstream s;
      s.precision(17);
      for (const Vec3& p : positions) s << "v " << p.x() << " " << p.y() << " " << p.z() << "\n";
      for (const Triangle& t : bar.triangles) s << "f " << t[0] + 1 << " " << t[1] + 1 << " " << t[2] + 1 << "\n";
      write(path, s.str());
    };
    obj(bar.rest, dir_ / "bar.obj");
    std::string args = (dir_ / "bar.obj").string();
    for (std::size_t i = 0; i < bar.examples.size(); ++i) {
      const fs::path p = dir_ / (bar.names[i] + ".obj");
      obj(bar.examples[i], p);
      args += " --pose " + p.string();
    }
    return args;
  }
  fs::path dir_;
};

TEST_F(BakeCli, HelpVersionAndBadFlags) {
  std::string err;
  EXPECT_EQ(run("--help"), 0);
  EXPECT_NE(read(dir_ / "stdout.txt").find("--report"), std::string::npos);
  EXPECT_EQ(run("--version"), 0);
  EXPECT_NE(read(dir_ / "stdout.txt").find(std::string("shellik-bake ") + SHELLIK_VERSION_STRING + " (asset format"),
            std::string::npos);
  EXPECT_EQ(run("--no-such-flag", &err), 1);
  EXPECT_EQ(run("", &err), 1);
  EXPECT_NE(err.find("-o"), std::string::npos);
}

TEST_F(BakeCli, BakesObjPosesWritesAReportAndValidates) {
  const fs::path out = dir_ / "bar.shk", report = dir_ / "report.json";
  std::string err;
  ASSERT_EQ(run(bar_obj_args() + " -o " + out.string() + " --levels 100 --handle top=390,391 --report " +
                    report.string(),
                &err),
            0)
      << err;
  EXPECT_TRUE(fs::exists(out));
  const std::string json = read(report);
  for (const char* key : {"\"levels\"", "\"timings_ms\"", "\"asset_bytes_by_section\"", "\"decimation_error_per_pose\"",
                          "\"dropped_edges\"", "bend_180"})
    EXPECT_NE(json.find(key), std::string::npos) << key;
  EXPECT_EQ(run("--validate " + out.string(), &err), 0) << err;
  EXPECT_NE(read(dir_ / "stdout.txt").find("valid shellik asset"), std::string::npos);
  // A corrupted copy: exit code 5 and the reason.
  std::string bytes = read(out);
  bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x5a);
  write(dir_ / "bad.shk", bytes);
  EXPECT_EQ(run("--validate " + (dir_ / "bad.shk").string(), &err), 5);
  EXPECT_NE(err.find("invalid asset"), std::string::npos) << err;
}

TEST_F(BakeCli, BadInputFailsWithExitCode2AndLeavesNoFile) {
  const std::string args = bar_obj_args();
  const fs::path out = dir_ / "out.shk";
  std::string err;
  struct Case {
    std::string args, needle;
  };
  // A non-manifold mesh: a fourth triangle on one edge of the reference.
  write(dir_ / "fin.obj", read(dir_ / "bar.obj") + "v 0 0 9\nf 1 2 " + std::to_string(396 + 1) + "\n");
  write(dir_ / "nan.obj", "v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n");
  write(dir_ / "short.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  write(dir_ / "bad.json", "{\"levels\": [100], \"handles\": [{\"name\": \"x\", \"vertices\": [1], \"node\": \"y\"}]}");
  const std::string lion = testing::shared_data_file("poses/sumner_lion_poses.glb");
  std::vector<Case> cases = {
      {(dir_ / "missing.glb").string(), "missing.glb"},
      {(dir_ / "fin.obj").string(), "non-manifold"},
      {(dir_ / "nan.obj").string(), "finite"},
      {(dir_ / "bar.obj").string() + " --pose " + (dir_ / "short.obj").string(), "short"},
      {args + " --handle top=99999", "top"},
      {args + " --exclude-example bend_45", "bend_45"},
      {args + " --description " + (dir_ / "bad.json").string(), "bad.json"},
      {args + " --inertia-attribute _EARS", "no vertex attribute '_EARS' for the inertia"},
  };
  if (!lion.empty()) {
    const std::string glb = read(lion);
    write(dir_ / "cut.glb", glb.substr(0, glb.size() / 3));
    cases.push_back({(dir_ / "cut.glb").string(), "cut.glb"});
  }
  for (const Case& c : cases) {
    EXPECT_EQ(run(c.args + " -o " + out.string(), &err), 2) << c.args;
    EXPECT_NE(err.find(c.needle), std::string::npos) << c.args << ": " << err;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
  // An existing asset survives a failed bake untouched, and no temp file is left.
  write(out, "previous asset");
  EXPECT_EQ(run(cases[1].args + " -o " + out.string()), 2);
  EXPECT_EQ(read(out), "previous asset");
  for (const auto& entry : fs::directory_iterator(dir_))
    EXPECT_EQ(entry.path().string().find(".tmp"), std::string::npos) << entry.path();
}

// A skinned character with handles at its joints: the clips become examples,
// the handles are the vertices nearest the named joint nodes.
TEST_F(BakeCli, SkinnedFoxWithJointHandles) {
  const std::string fox = testing::shared_data_file("skinned/Fox.glb");
  if (fox.empty()) GTEST_SKIP() << "shared data skinned/Fox.glb not found";
  const fs::path out = dir_ / "fox.shk";
  std::string err;
  ASSERT_EQ(run(fox + " -o " + out.string() + " --clip Walk@0.1,0.4,0.7 --clip Run/8" +
                    " --handle-node head=b_Head_05:6 --handle-node tail=b_Tail03_014:3 -q",
                &err),
            0)
      << err;
  ASSERT_EQ(run("--validate " + out.string(), &err), 0) << err;
  const std::string summary = read(dir_ / "stdout.txt");
  EXPECT_NE(summary.find("Walk@0.400"), std::string::npos) << summary;
  EXPECT_NE(summary.find("head[6]"), std::string::npos) << summary;
  EXPECT_NE(summary.find("tail[3]"), std::string::npos) << summary;
  EXPECT_EQ(run(fox + " -o " + out.string() + " --handle-node head=b_Nope:6 -q", &err), 2);
  EXPECT_NE(err.find("b_Nope"), std::string::npos) << err;
  EXPECT_EQ(run(fox + " -o " + out.string() + " --clip Swim -q", &err), 2);
  EXPECT_NE(err.find("Survey"), std::string::npos) << err;  // the message lists the clips that exist
}

TEST_F(BakeCli, UnwritableOutputIsExitCode4) {
  std::string err;
  EXPECT_EQ(run(bar_obj_args() + " -q -o " + (dir_ / "no_such_dir" / "out.shk").string(), &err), 4);
  EXPECT_NE(err.find("no_such_dir"), std::string::npos) << err;
}

// A full disk (issue 14): the output cannot grow past 4 KiB (RLIMIT_FSIZE,
// EFBIG; ENOSPC takes the same path). Exit code 4, a message naming the file
// and why, no temporary file beside it, and the previous asset's bytes as they
// were; a fresh output path gets no file at all.
TEST_F(BakeCli, FullDiskIsExitCode4AndKeepsTheOldFile) {
  const std::string args = bar_obj_args();
  const fs::path out = dir_ / "bar.shk", fresh = dir_ / "fresh.shk";
  std::string err;
  ASSERT_EQ(run(args + " -q -o " + out.string() + " --levels 100"), 0);
  const std::string previous = read(out);
  ASSERT_GT(previous.size(), 4096u);  // the new bake cannot fit under the limit
  // A different bake (other levels), so that a written file would differ.
  EXPECT_EQ(run(args + " -q -o " + out.string() + " --levels 60", &err, 4096), 4) << err;
  EXPECT_NE(err.find(out.string()), std::string::npos) << err;
  EXPECT_NE(err.find("File too large"), std::string::npos) << err;
  EXPECT_EQ(read(out), previous);
  EXPECT_EQ(run(args + " -q -o " + fresh.string() + " --levels 60", &err, 4096), 4) << err;
  EXPECT_NE(err.find(fresh.string()), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(fresh));
  for (const auto& entry : fs::directory_iterator(dir_))
    EXPECT_EQ(entry.path().string().find(".tmp"), std::string::npos) << entry.path();
  // The same bake without the limit is written (the failure was the limit).
  EXPECT_EQ(run(args + " -q -o " + out.string() + " --levels 60", &err), 0) << err;
  EXPECT_NE(read(out), previous);
}

}  // namespace
}  // namespace shellik

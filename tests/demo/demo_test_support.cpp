#include "demo_test_support.h"

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace shellik::testing {
namespace {

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string quote(const std::string& s) { return "'" + s + "'"; }

std::filesystem::path scratch_root() {
  static const std::filesystem::path root = [] {
    const auto p = std::filesystem::temp_directory_path() / ("shellik_demo_tests_" + std::to_string(::getpid()));
    std::filesystem::create_directories(p);
    return p;
  }();
  return root;
}

DemoAsset find_asset() {
  DemoAsset a;
  const std::string content = SHELLIK_DEMO_CONTENT_DIR;
  if (std::filesystem::exists(content + "/creature.shk") && std::filesystem::exists(content + "/creature.track.json")) {
    a.asset = content + "/creature.shk";
    a.track = content + "/creature.track.json";
    a.label = "creature gallop";
    return a;
  }
  const std::string lion = (testing::test_data_dir() / "poses/sumner_lion_poses.glb").string();
  if (!testing::note_test_data(lion)) {
    a.skip_reason = "neither the project's creature (" + content + "/creature.shk) nor " + lion + " is available";
    return a;
  }
  a.asset = (scratch_root() / "lion.shk").string();
  a.track = std::string(SHELLIK_DEMO_TEST_DATA_DIR) + "/lion_walk.track.json";
  a.label = "lion walk";
  const CommandResult r = run_command(quote(SHELLIK_BAKE_EXE) + " " + quote(lion) + " -o " + quote(a.asset) +
                                      " -q --handle foot_fl=1031 --handle foot_fr=1514 --handle foot_bl=4187"
                                      " --handle foot_br=4649");
  if (r.exit_code != 0) a.skip_reason = "baking the lion failed: " + r.err;
  return a;
}

}  // namespace

CommandResult run_command(const std::string& command) {
  static int counter = 0;
  const auto base = scratch_root() / ("cmd_" + std::to_string(counter++));
  const std::string out = base.string() + ".out", err = base.string() + ".err";
  const int status = std::system((command + " >" + quote(out) + " 2>" + quote(err)).c_str());
  CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_file(out);
  r.err = read_file(err);
  return r;
}

std::string demo_exe() { return quote(SHELLIK_DEMO_EXE); }

std::string scratch_dir(const std::string& name) {
  const auto p = scratch_root() / name;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

const DemoAsset& demo_asset() {
  static const DemoAsset asset = find_asset();
  return asset;
}

}  // namespace shellik::testing

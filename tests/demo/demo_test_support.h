// Shared by the demo's tests: runs shellik-demo as a child process, and picks
// the asset the tests play: the project's creature and its gallop where the
// build has baked them, else the lion from ../shared/data (baked once per
// test binary with shellik-bake) with tests/data/lion_walk.track.json.
#pragma once

#include <string>

#include "test_files.h"

namespace shellik::testing {

struct CommandResult {
  int exit_code = -1;
  std::string out, err;
};

// Runs `command` through the shell, capturing stdout and stderr.
CommandResult run_command(const std::string& command);
// The demo executable, quoted for the shell.
std::string demo_exe();
// A fresh, empty scratch folder for one test.
std::string scratch_dir(const std::string& name);

struct DemoAsset {
  std::string asset, track, label;
  std::string skip_reason;  // non-empty: no asset could be found or baked
};
const DemoAsset& demo_asset();

}  // namespace shellik::testing

// What the importer's isolation (import_assimp.h, "Isolation") costs: every
// file of Debian's assimp-testmodels that the baker reads through Assimp,
// imported in a child process and in the caller's, alternating, best of
// `repeats` each. Prints one line per file that imports, and the totals.
// Usage: bench_import_isolation [CORPUS_DIR (/usr/share/assimp/models)] [REPEATS (3)]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "shellik/baker/import_assimp.h"

namespace fs = std::filesystem;

namespace {

double seconds_of(const std::string& path, bool child, shellik::Status* status) {
  shellik::baker::AssimpImportOptions options;
  options.isolation.child_process = child;
  shellik::PoseSet poses;
  std::vector<std::string> notes;
  const auto start = std::chrono::steady_clock::now();
  *status = shellik::baker::import_pose_set_assimp(path, options, &poses, &notes);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

int main(int argc, char** argv) {
  const fs::path corpus = argc > 1 ? argv[1] : "/usr/share/assimp/models";
  const int repeats = argc > 2 ? std::max(1, std::atoi(argv[2])) : 3;
  std::vector<std::string> files;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(corpus, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec))
    if (it->is_regular_file() && shellik::baker::is_assimp_input(it->path().string()))
      files.push_back(it->path().string());
  std::sort(files.begin(), files.end());
  double total_child = 0, total_here = 0;
  int imported = 0, refused = 0, differ = 0;
  for (const std::string& f : files) {
    double child = 1e30, here = 1e30;
    shellik::Status sc, sh;
    for (int r = 0; r < repeats; ++r) {
      child = std::min(child, seconds_of(f, true, &sc));
      here = std::min(here, seconds_of(f, false, &sh));
    }
    if (sc.code() != sh.code()) {
      // A file the child's limits stop (Assimp's own hostile files in
      // invalid/) where the unlimited process gets further.
      std::printf("differs %s: child: %s; in process: %s\n", fs::relative(f, corpus).c_str(), sc.message(),
                  sh.message());
      ++differ;
      continue;
    }
    // Every file Assimp opens counts, imported or refused after reading
    // (a static mesh without poses is read whole before it is refused).
    total_child += child;
    total_here += here;
    (sc.ok() ? imported : refused)++;
    if (sc.ok())
      std::printf("%-60s %8.2f ms in process %8.2f ms child  %+6.1f%%\n", fs::relative(f, corpus).c_str(), here * 1e3,
                  child * 1e3, 100 * (child / here - 1));
  }
  std::printf("%zu files (%d imported, %d refused, %d stopped by the child's limits only): %.3f s in process, %.3f s "
              "in a child: %+.1f%%\n", files.size(), imported, refused, differ, total_here, total_child,
              100 * (total_child / total_here - 1));
  return 0;
}

// Runs a piece of importing in a child process with an address-space, a
// resident-memory and a wall-clock limit, and brings back its bytes
// (import_assimp.h, "Isolation"). POSIX (fork); elsewhere the work runs in
// the caller's process.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "shellik/baker/import_assimp.h"
#include "shellik/status.h"

namespace shellik::baker::detail {

// Runs `work` in a child. Its Status comes back as it was (code and
// message), and on success the bytes it wrote to its argument. A child that
// dies by a signal, runs out of memory (its new_handler, the address-space
// limit, or the parent's resident check) or out of time is killed and
// reported as kImporterFailed, naming `file` and which limit; nothing the
// child did reaches *reply then.
Status run_isolated(const ImportIsolation& limits, const std::string& file,
                    const std::function<Status(std::vector<unsigned char>*)>& work, std::vector<unsigned char>* reply);

}  // namespace shellik::baker::detail

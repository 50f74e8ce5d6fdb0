// Runs a piece of importing in a child process with an address-space, a
// resident-memory and a wall-clock limit, and brings back its bytes
// (import_assimp.h, "Isolation"). POSIX (fork); elsewhere the work runs in
// the caller's process.
#pragma once

#include <functional>
#include <span>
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

// What a worker process runs per request: a plain function, the same code
// in the worker as in the caller (the worker is a fork of the caller).
using WorkerFunction = Status (*)(std::span<const unsigned char> request, std::vector<unsigned char>* reply);

// The same limits and failures as run_isolated, in a worker process that
// serves one request after another: forked once (a fork per read costs a
// page fault per page the caller writes again after it, which dominated the
// import of small files), and forked again only after it died, ran past its
// limits, grew by a quarter of its memory budget (libassimp's leaks on its
// error paths), or for other limits or another function. The memory budget
// is the worker's over its life; the time limit is per request. Calls are
// serialised (a mutex); with limits.child_process false, `serve` runs here.
Status run_in_worker(const ImportIsolation& limits, const std::string& file, WorkerFunction serve,
                     std::span<const unsigned char> request, std::vector<unsigned char>* reply);

}  // namespace shellik::baker::detail

#include "import_isolated.h"

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <new>

#if defined(__unix__) || defined(__APPLE__)
#define SHELLIK_ISOLATE_BY_FORK 1
#include <cerrno>
#include <csignal>
#include <fcntl.h>
#include <poll.h>
#include <sys/resource.h>
#include <sys/socket.h>
#ifdef __linux__
#include <sys/prctl.h>
#endif
#include <sys/wait.h>
#include <unistd.h>
#else
#define SHELLIK_ISOLATE_BY_FORK 0
#endif

// Sanitizers reserve terabytes of shadow address space, and at an
// address-space limit their own internal mappings fail ("internal allocator
// is out of memory", "Failed to mmap"): the child then dies inside the
// sanitizer, not in the work. So only the resident limit applies.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define SHELLIK_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
#define SHELLIK_SANITIZED 1
#endif
#endif
#ifndef SHELLIK_SANITIZED
#define SHELLIK_SANITIZED 0
#endif
#if defined(__SANITIZE_ADDRESS__)
#define SHELLIK_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SHELLIK_ASAN 1
#endif
#endif
#ifndef SHELLIK_ASAN
#define SHELLIK_ASAN 0
#endif
#if SHELLIK_ASAN && (defined(__unix__) || defined(__APPLE__))
#include <sanitizer/asan_interface.h>
#include <sanitizer/common_interface_defs.h>
#endif

namespace shellik::baker::detail {

#if SHELLIK_ISOLATE_BY_FORK
namespace {

// The child's own exit statuses (besides 0, and death by a signal).
constexpr int kChildOutOfMemory = 86;  // its new_handler, or std::bad_alloc out of the work
constexpr int kChildThrew = 87;        // another exception out of the work

// The reply: [code u32][message length u32][message][payload], the payload
// present when the code is kOk.
void put32(std::vector<unsigned char>* out, std::uint32_t v) {
  const auto* b = reinterpret_cast<const unsigned char*>(&v);
  out->insert(out->end(), b, b + 4);
}

bool write_all(int fd, const unsigned char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

std::size_t page_size() { return static_cast<std::size_t>(::sysconf(_SC_PAGESIZE)); }

// Field `field` (0: size, 1: resident) of /proc/<pid>/statm, in bytes; 0
// where there is no /proc.
std::size_t statm_bytes(pid_t pid, int field) {
  char path[64];
  std::snprintf(path, sizeof path, "/proc/%d/statm", static_cast<int>(pid));
  FILE* f = std::fopen(path, "r");
  if (f == nullptr) return 0;
  unsigned long long size = 0, resident = 0;
  const int read = std::fscanf(f, "%llu %llu", &size, &resident);
  std::fclose(f);
  if (read != 2) return 0;
  return static_cast<std::size_t>(field == 0 ? size : resident) * page_size();
}

// A crash in the child is its own death, reported by the parent: not the
// caller's crash handlers (a fuzzer's would write an artifact of the wrong
// input, a sanitizer's a report of libassimp's own fault).
// And a child whose caller dies (killed mid-read) must not run on: on
// Linux it is killed with its parent.
void default_crash_signals() {
  for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) ::signal(sig, SIG_DFL);
#ifdef __linux__
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
#endif
#if SHELLIK_ASAN
  // Under ASan an allocation that fails never throws std::bad_alloc (nor
  // calls the new_handler): ASan reports it and dies. Its report stays on
  // stderr; the child then ends as out of memory, as it would without ASan
  // (its other reports still end it by SIGABRT or their exit code). This
  // also replaces a fuzzer's death callback, which would write an artifact
  // of the caller's input from the child.
  __sanitizer_set_death_callback([] {
    const char* what = __asan_get_report_description();
    if (what != nullptr && (std::strcmp(what, "out-of-memory") == 0 ||
                            std::strcmp(what, "allocation-size-too-big") == 0 ||
                            std::strcmp(what, "rss-limit-exceeded") == 0))
      ::_exit(kChildOutOfMemory);
  });
#endif
}

[[noreturn]] void child_main(int fd, const ImportIsolation& limits,
                             const std::function<Status(std::vector<unsigned char>*)>& work) {
  // No core file of a crash: a bake writes nothing but its output.
  rlimit none{0, 0};
  ::setrlimit(RLIMIT_CORE, &none);
  default_crash_signals();
  const std::size_t budget = limits.memory_mib << 20;
  if (!SHELLIK_SANITIZED) {
    const std::size_t now = statm_bytes(::getpid(), 0);
    rlimit as{static_cast<rlim_t>(now + budget), static_cast<rlim_t>(now + budget)};
    ::setrlimit(RLIMIT_AS, &as);
  }
  // CPU seconds, a backstop should the parent be gone.
  const auto cpu = static_cast<rlim_t>(std::ceil(limits.seconds)) + 1;
  rlimit cpu_limit{cpu, cpu + 1};
  ::setrlimit(RLIMIT_CPU, &cpu_limit);
  std::set_new_handler([] { ::_exit(kChildOutOfMemory); });
  std::vector<unsigned char> payload, reply;
  Status s;
  try {
    s = work(&payload);
  } catch (const std::bad_alloc&) {
    ::_exit(kChildOutOfMemory);
  } catch (...) {
    ::_exit(kChildThrew);
  }
  try {
    reply.reserve(8 + std::strlen(s.message()) + (s.ok() ? payload.size() : 0));
    put32(&reply, static_cast<std::uint32_t>(s.code()));
    const auto length = static_cast<std::uint32_t>(std::strlen(s.message()));
    put32(&reply, length);
    reply.insert(reply.end(), s.message(), s.message() + length);
    if (s.ok()) reply.insert(reply.end(), payload.begin(), payload.end());
  } catch (const std::bad_alloc&) {
    ::_exit(kChildOutOfMemory);
  }
  // _exit: no atexit handlers, no flushing of the parent's stdio buffers a
  // second time, no leak check of what libassimp left behind.
  ::_exit(write_all(fd, reply.data(), reply.size()) ? 0 : kChildThrew);
}

const char* signal_name(int sig) {
  switch (sig) {
    case SIGSEGV: return "SIGSEGV";
    case SIGABRT: return "SIGABRT";
    case SIGBUS: return "SIGBUS";
    case SIGFPE: return "SIGFPE";
    case SIGILL: return "SIGILL";
    case SIGKILL: return "SIGKILL";
    case SIGXCPU: return "SIGXCPU";
    default: return "a signal";
  }
}

// Why a child ended badly: a timeout or the resident check (the parent
// killed it), else its exit status or signal.
Status failure(const std::string& file, const ImportIsolation& limits, bool timeout, bool resident, int status,
               double seconds) {
  if (timeout)
    return Status::error(ErrorCode::kImporterFailed, "%s: the importer ran out of time (%.0f s, --import-seconds)",
                         file.c_str(), limits.seconds);
  if (resident || (WIFEXITED(status) && WEXITSTATUS(status) == kChildOutOfMemory) ||
      (WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL))
    return Status::error(ErrorCode::kImporterFailed,
                         "%s: the importer ran out of memory (%zu MiB, --import-memory-mib) after %.1f s",
                         file.c_str(), limits.memory_mib, seconds);
  if (WIFSIGNALED(status) && WTERMSIG(status) == SIGXCPU)
    return Status::error(ErrorCode::kImporterFailed, "%s: the importer ran out of CPU time (%.0f s, --import-seconds)",
                         file.c_str(), limits.seconds);
  if (WIFSIGNALED(status))
    return Status::error(ErrorCode::kImporterFailed, "%s: the importer crashed (%s, signal %d) after %.1f s",
                         file.c_str(), signal_name(WTERMSIG(status)), WTERMSIG(status), seconds);
  return Status::error(ErrorCode::kImporterFailed, "%s: the importer failed (exit status %d) after %.1f s",
                       file.c_str(), WIFEXITED(status) ? WEXITSTATUS(status) : -1, seconds);
}

}  // namespace

Status run_isolated(const ImportIsolation& limits, const std::string& file,
                    const std::function<Status(std::vector<unsigned char>*)>& work, std::vector<unsigned char>* reply) {
  if (!limits.child_process) return work(reply);
  if (!(limits.seconds > 0) || !std::isfinite(limits.seconds) || limits.memory_mib == 0 ||
      limits.memory_mib > (std::size_t{1} << 30))
    return Status::error(ErrorCode::kInvalidArgument, "import limits: %g s and %zu MiB: both must be positive",
                         limits.seconds, limits.memory_mib);
  int fds[2];
  if (::pipe(fds) != 0)
    return Status::error(ErrorCode::kImporterFailed, "%s: no pipe for the importer's process: %s", file.c_str(),
                         std::strerror(errno));
#ifdef F_SETPIPE_SZ
  // A pipe that holds a typical scene whole (Linux allows 1 MiB unprivileged):
  // the child writes it at once and exits, instead of waiting for the parent
  // to drain 64 KiB at a time.
  ::fcntl(fds[1], F_SETPIPE_SZ, 1 << 20);
#endif
  // The parent's buffered output must not be written twice by the child.
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int e = errno;
    ::close(fds[0]);
    ::close(fds[1]);
    return Status::error(ErrorCode::kImporterFailed, "%s: cannot start the importer's process: %s", file.c_str(),
                         std::strerror(e));
  }
  if (pid == 0) {
    ::close(fds[0]);
    child_main(fds[1], limits, work);
  }
  ::close(fds[1]);
  ::fcntl(fds[0], F_SETFD, FD_CLOEXEC);
  const std::size_t budget = limits.memory_mib << 20;
  // The parent's resident memory at the fork, which the child shares
  // copy-on-write and /proc counts as the child's.
  const std::size_t shared = statm_bytes(::getpid(), 1);
  const auto start = std::chrono::steady_clock::now();
  const auto deadline = start + std::chrono::duration<double>(limits.seconds);
  std::vector<unsigned char> bytes;
  enum class Ended { kEof, kTimeout, kResident, kReadError } ended = Ended::kEof;
  std::vector<unsigned char> chunk(std::size_t{1} << 20);
  for (;;) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) {
      ended = Ended::kTimeout;
      break;
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now).count();
    pollfd p{fds[0], POLLIN, 0};
    const int ready = ::poll(&p, 1, static_cast<int>(std::min<long long>(left + 1, 20)));
    if (ready < 0 && errno != EINTR) {
      ended = Ended::kReadError;
      break;
    }
    if (ready > 0) {
      const ssize_t n = ::read(fds[0], chunk.data(), chunk.size());
      if (n == 0) break;
      if (n < 0 && errno != EINTR && errno != EAGAIN) {
        ended = Ended::kReadError;
        break;
      }
      // No more than the child could hold.
      if (n > 0) {
        if (bytes.size() + static_cast<std::size_t>(n) > budget) {
          ended = Ended::kResident;
          break;
        }
        bytes.insert(bytes.end(), chunk.data(), chunk.data() + n);
      }
    }
    const std::size_t resident = statm_bytes(pid, 1);
    if (resident > shared + budget) {
      ended = Ended::kResident;
      break;
    }
  }
  ::close(fds[0]);
  if (ended != Ended::kEof) ::kill(pid, SIGKILL);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (ended != Ended::kEof || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
    return failure(file, limits, ended == Ended::kTimeout, ended == Ended::kResident, status, seconds);
  // The child's reply: its Status, then on success the payload.
  std::uint32_t code = 0, length = 0;
  if (bytes.size() < 8) return Status::error(ErrorCode::kCorruptAsset, "%s: the importer's reply is short", file.c_str());
  std::memcpy(&code, bytes.data(), 4);
  std::memcpy(&length, bytes.data() + 4, 4);
  if (length > bytes.size() - 8 || code > static_cast<std::uint32_t>(ErrorCode::kImporterFailed))
    return Status::error(ErrorCode::kCorruptAsset, "%s: the importer's reply does not read", file.c_str());
  if (code != 0) {
    const std::string message(reinterpret_cast<const char*>(bytes.data() + 8), length);
    return Status::error(static_cast<ErrorCode>(code), "%s", message.c_str());
  }
  reply->assign(bytes.begin() + 8 + length, bytes.end());
  return Status::ok_status();
}


namespace {

bool read_all(int fd, unsigned char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::read(fd, data, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

void put64(std::vector<unsigned char>* out, std::uint64_t v) {
  const auto* b = reinterpret_cast<const unsigned char*>(&v);
  out->insert(out->end(), b, b + 8);
}

// The worker's loop: [u64 length][request] in, [u32 code][u32 length]
// [message][u64 length][payload] out, until the caller closes its end.
[[noreturn]] void worker_main(int in, int out, const ImportIsolation& limits, WorkerFunction serve) {
  rlimit none{0, 0};
  ::setrlimit(RLIMIT_CORE, &none);
  default_crash_signals();
  if (!SHELLIK_SANITIZED) {
    const std::size_t now = statm_bytes(::getpid(), 0);
    const std::size_t budget = limits.memory_mib << 20;
    rlimit as{static_cast<rlim_t>(now + budget), static_cast<rlim_t>(now + budget)};
    ::setrlimit(RLIMIT_AS, &as);
  }
  std::set_new_handler([] { ::_exit(kChildOutOfMemory); });
  // A worker whose caller died without closing its end must not spin.
  ::signal(SIGPIPE, SIG_DFL);
  std::vector<unsigned char> request, payload, reply;
  for (;;) {
    std::uint64_t length = 0;
    if (!read_all(in, reinterpret_cast<unsigned char*>(&length), 8)) ::_exit(0);
    try {
      request.resize(static_cast<std::size_t>(length));
      if (!read_all(in, request.data(), request.size())) ::_exit(0);
      payload.clear();
      const Status s = serve(request, &payload);
      reply.clear();
      put32(&reply, static_cast<std::uint32_t>(s.code()));
      const auto n = static_cast<std::uint32_t>(std::strlen(s.message()));
      put32(&reply, n);
      reply.insert(reply.end(), s.message(), s.message() + n);
      put64(&reply, s.ok() ? payload.size() : 0);
      if (s.ok()) reply.insert(reply.end(), payload.begin(), payload.end());
    } catch (const std::bad_alloc&) {
      ::_exit(kChildOutOfMemory);
    } catch (...) {
      ::_exit(kChildThrew);
    }
    if (!write_all(out, reply.data(), reply.size())) ::_exit(kChildThrew);
  }
}

struct Worker {
  pid_t pid = -1;
  int to = -1, from = -1;
  WorkerFunction serve = nullptr;
  std::size_t memory_mib = 0;
  std::size_t resident_at_start = 0;

  bool running() const { return pid > 0; }
  void stop(bool kill_it) {
    if (!running()) return;
    ::close(to);
    ::close(from);
    if (kill_it) ::kill(pid, SIGKILL);
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    pid = -1;
  }
  // The worker ends on EOF when the caller's process exits.
  ~Worker() { stop(false); }
};

std::mutex g_worker_mutex;
Worker g_worker;

Status start_worker(const ImportIsolation& limits, const std::string& file, WorkerFunction serve) {
  // Requests go through a socket (sent with MSG_NOSIGNAL: a worker that died
  // is an error here, never a SIGPIPE that kills the caller), replies
  // through a pipe of 1 MiB.
  int to[2], from[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, to) != 0)
    return Status::error(ErrorCode::kImporterFailed, "%s: no socket for the importer: %s", file.c_str(),
                         std::strerror(errno));
  if (::pipe2(from, O_CLOEXEC) != 0) {
    const int e = errno;
    ::close(to[0]);
    ::close(to[1]);
    return Status::error(ErrorCode::kImporterFailed, "%s: no pipe for the importer: %s", file.c_str(), std::strerror(e));
  }
#ifdef F_SETPIPE_SZ
  ::fcntl(from[1], F_SETPIPE_SZ, 1 << 20);
#endif
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int e = errno;
    for (int fd : {to[0], to[1], from[0], from[1]}) ::close(fd);
    return Status::error(ErrorCode::kImporterFailed, "%s: cannot start the importer's process: %s", file.c_str(),
                         std::strerror(e));
  }
  if (pid == 0) {
    ::close(to[1]);
    ::close(from[0]);
    worker_main(to[0], from[1], limits, serve);  // reads `to[0]` with read(): a socket reads as a pipe
  }
  ::close(to[0]);
  ::close(from[1]);
  g_worker.pid = pid;
  g_worker.to = to[1];
  g_worker.from = from[0];
  g_worker.serve = serve;
  g_worker.memory_mib = limits.memory_mib;
  g_worker.resident_at_start = statm_bytes(::getpid(), 1);
  return Status::ok_status();
}

}  // namespace

Status run_in_worker(const ImportIsolation& limits, const std::string& file, WorkerFunction serve,
                     std::span<const unsigned char> request, std::vector<unsigned char>* reply) {
  if (!limits.child_process) return serve(request, reply);
  if (!(limits.seconds > 0) || !std::isfinite(limits.seconds) || limits.memory_mib == 0 ||
      limits.memory_mib > (std::size_t{1} << 30))
    return Status::error(ErrorCode::kInvalidArgument, "import limits: %g s and %zu MiB: both must be positive",
                         limits.seconds, limits.memory_mib);
  const std::lock_guard<std::mutex> lock(g_worker_mutex);
  const std::size_t budget = limits.memory_mib << 20;
  Worker& w = g_worker;
  // A worker that ended while idle (killed with the thread that forked it,
  // say) is reaped and replaced, never blamed on this file.
  int idle_status = 0;
  if (w.running() && ::waitpid(w.pid, &idle_status, WNOHANG) == w.pid) {
    ::close(w.to);
    ::close(w.from);
    w.pid = -1;
  }
  if (w.running() && (w.serve != serve || w.memory_mib != limits.memory_mib ||
                      statm_bytes(w.pid, 1) > w.resident_at_start + budget / 4))
    w.stop(true);
  if (!w.running())
    if (Status s = start_worker(limits, file, serve); !s.ok()) return s;
  std::vector<unsigned char> message;
  put64(&message, request.size());
  message.insert(message.end(), request.begin(), request.end());
  // A worker that died meanwhile shows as EPIPE here or EOF below.
  bool sent = true;
  for (std::size_t at = 0; at < message.size() && sent;) {
    const ssize_t n = ::send(w.to, message.data() + at, message.size() - at, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    sent = n > 0;
    if (sent) at += static_cast<std::size_t>(n);
  }
  const auto start = std::chrono::steady_clock::now();
  const auto deadline = start + std::chrono::duration<double>(limits.seconds);
  std::vector<unsigned char> bytes;
  std::size_t want = 8;  // the code and the message length, then more as they say
  bool header = false, sized = false;
  std::uint32_t message_length = 0;
  enum class Ended { kDone, kEof, kTimeout, kResident } ended = Ended::kDone;
  std::vector<unsigned char> chunk(std::size_t{1} << 20);
  while (sent && bytes.size() < want) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) {
      ended = Ended::kTimeout;
      break;
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now).count();
    pollfd p{w.from, POLLIN, 0};
    const int ready = ::poll(&p, 1, static_cast<int>(std::min<long long>(left + 1, 20)));
    if (ready > 0) {
      const ssize_t n = ::read(w.from, chunk.data(), std::min(chunk.size(), want - bytes.size()));
      if (n == 0 || (n < 0 && errno != EINTR && errno != EAGAIN)) {
        ended = Ended::kEof;
        break;
      }
      if (n > 0) bytes.insert(bytes.end(), chunk.data(), chunk.data() + n);
    }
    if (!header && bytes.size() >= 8) {
      std::memcpy(&message_length, bytes.data() + 4, 4);
      header = true;
      want = 8 + std::size_t{message_length} + 8;
    }
    if (header && !sized && bytes.size() >= want) {
      std::uint64_t payload = 0;
      std::memcpy(&payload, bytes.data() + 8 + message_length, 8);
      sized = true;
      if (payload > budget) {
        ended = Ended::kResident;
        break;
      }
      want += static_cast<std::size_t>(payload);
    }
    if (statm_bytes(w.pid, 1) > w.resident_at_start + budget) {
      ended = Ended::kResident;
      break;
    }
  }
  if (!sent) ended = Ended::kEof;
  if (ended == Ended::kDone) {
    std::uint32_t code = 0;
    std::memcpy(&code, bytes.data(), 4);
    if (code > static_cast<std::uint32_t>(ErrorCode::kImporterFailed)) {
      w.stop(true);
      return Status::error(ErrorCode::kCorruptAsset, "%s: the importer's reply does not read", file.c_str());
    }
    if (code != 0) {
      const std::string text(reinterpret_cast<const char*>(bytes.data() + 8), message_length);
      return Status::error(static_cast<ErrorCode>(code), "%s", text.c_str());
    }
    reply->assign(bytes.begin() + 8 + message_length + 8, bytes.end());
    return Status::ok_status();
  }
  // The worker is gone or goes now: how it ended says why.
  const pid_t pid = w.pid;
  ::close(w.to);
  ::close(w.from);
  if (ended != Ended::kEof) ::kill(pid, SIGKILL);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  w.pid = -1;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return failure(file, limits, ended == Ended::kTimeout, ended == Ended::kResident, status, seconds);
}

#else

Status run_isolated(const ImportIsolation&, const std::string&,
                    const std::function<Status(std::vector<unsigned char>*)>& work, std::vector<unsigned char>* reply) {
  return work(reply);
}

Status run_in_worker(const ImportIsolation&, const std::string&, WorkerFunction serve,
                     std::span<const unsigned char> request, std::vector<unsigned char>* reply) {
  return serve(request, reply);
}

#endif

}  // namespace shellik::baker::detail

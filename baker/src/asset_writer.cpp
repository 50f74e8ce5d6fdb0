#include "shellik/baker/asset_writer.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>

namespace shellik::baker {
namespace {

void put_u32(std::vector<std::byte>* b, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) (*b)[at + static_cast<std::size_t>(i)] = static_cast<std::byte>((v >> (8 * i)) & 0xFFu);
}
void put_u64(std::vector<std::byte>* b, std::size_t at, std::uint64_t v) {
  put_u32(b, at, static_cast<std::uint32_t>(v));
  put_u32(b, at + 4, static_cast<std::uint32_t>(v >> 32));
}
std::size_t align_up(std::size_t v) { return (v + asset::kAlignment - 1) / asset::kAlignment * asset::kAlignment; }

}  // namespace

Status AssetWriter::add_section(std::uint32_t type, std::uint32_t element_size, std::span<const std::byte> data) {
  if (element_size == 0 || data.size() % element_size != 0)
    return Status::error(ErrorCode::kInvalidArgument, "asset section type %u: %zu bytes are not whole %u-byte elements",
                         type, data.size(), element_size);
  for (const Section& s : sections_)
    if (s.type == type) return Status::error(ErrorCode::kInvalidArgument, "asset section type %u added twice", type);
  if (sections_.size() >= asset::kMaxSections)
    return Status::error(ErrorCode::kInvalidArgument, "an asset holds at most %u sections", asset::kMaxSections);
  sections_.push_back({type, element_size, std::vector<std::byte>(data.begin(), data.end())});
  return Status::ok_status();
}

Status AssetWriter::finish(std::vector<std::byte>* out) const {
  std::vector<const Section*> order;
  for (const Section& s : sections_) order.push_back(&s);
  std::sort(order.begin(), order.end(), [](const Section* a, const Section* b) { return a->type < b->type; });
  const std::size_t table_end = asset::kHeaderSize + order.size() * asset::kSectionEntrySize;
  std::size_t size = align_up(table_end);
  std::vector<std::size_t> offsets;
  for (const Section* s : order) {
    offsets.push_back(size);
    size = align_up(size + s->data.size());
  }
  std::vector<std::byte> blob(size, std::byte{0});
  put_u32(&blob, 0, asset::kMagic);
  put_u32(&blob, 4, asset::kFormatVersion);
  put_u64(&blob, 8, size);
  put_u32(&blob, 20, static_cast<std::uint32_t>(order.size()));
  for (std::size_t i = 0; i < order.size(); ++i) {
    const std::size_t at = asset::kHeaderSize + i * asset::kSectionEntrySize;
    put_u32(&blob, at, order[i]->type);
    put_u32(&blob, at + 4, order[i]->element_size);
    put_u64(&blob, at + 8, offsets[i]);
    put_u64(&blob, at + 16, order[i]->data.size());
    std::copy(order[i]->data.begin(), order[i]->data.end(), blob.begin() + static_cast<std::ptrdiff_t>(offsets[i]));
  }
  put_u32(&blob, 16, asset::crc32(std::span<const std::byte>(blob).subspan(20)));
  *out = std::move(blob);
  return Status::ok_status();
}

namespace {

// Writes every byte of `bytes` to `fd`, then fsyncs it. 0, or the errno of
// the step that failed (`*step` names it): a short or failed write (ENOSPC on
// a full disk; EFBIG past RLIMIT_FSIZE, once SIGXFSZ is ignored) or the fsync
// (delayed allocation can report ENOSPC only there).
int write_and_sync(int fd, std::span<const std::byte> bytes, const char** step) {
  *step = "writing";
  for (std::size_t done = 0; done < bytes.size();) {
    const ::ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n > 0)
      done += static_cast<std::size_t>(n);
    else if (n == 0)
      return EIO;
    else if (errno != EINTR)
      return errno;
  }
  *step = "flushing";
  return ::fsync(fd) == 0 ? 0 : errno;
}

// A name beside `target` that no other write uses: the process, a
// per-process counter and the clock.
std::filesystem::path unique_temp_name(const std::filesystem::path& target) {
  static std::atomic<std::uint64_t> counter{0};
  const auto clock = static_cast<unsigned long long>(std::chrono::steady_clock::now().time_since_epoch().count());
  char suffix[96];
  std::snprintf(suffix, sizeof suffix, ".tmp-shellik-%ld-%llu-%llx", static_cast<long>(::getpid()),
                static_cast<unsigned long long>(counter.fetch_add(1)), clock);
  std::filesystem::path temp = target;
  temp += suffix;
  return temp;
}

// Gives the written, synced, unnamed O_TMPFILE inode `fd` a unique name
// beside `target` (linkat through /proc/self/fd, which needs no privilege).
// Empty on failure (no /proc, EEXIST races exhausted).
std::filesystem::path name_anonymous_file(int fd, const std::filesystem::path& target) {
  char proc_path[64];
  std::snprintf(proc_path, sizeof proc_path, "/proc/self/fd/%d", fd);
  for (int attempt = 0; attempt < 16; ++attempt) {
    std::filesystem::path temp = unique_temp_name(target);
    if (::linkat(AT_FDCWD, proc_path, AT_FDCWD, temp.string().c_str(), AT_SYMLINK_FOLLOW) == 0) return temp;
    if (errno != EEXIST) break;
  }
  return {};
}

// Makes the rename itself durable: without the folder's fsync a power cut
// right after a successful bake can bring back the old file (or none).
// Best effort: some filesystems refuse fsync on a folder (EINVAL), and the
// file's own bytes are already on disk.
void sync_folder(const std::filesystem::path& target) {
  std::filesystem::path folder = target.parent_path();
  if (folder.empty()) folder = ".";
  const int dir = ::open(folder.string().c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir < 0) return;
  (void)::fsync(dir);
  ::close(dir);
}

}  // namespace

Status write_file_atomically(const std::string& path, std::span<const std::byte> bytes) {
  const std::filesystem::path target(path);
  std::filesystem::path folder = target.parent_path();
  if (folder.empty()) folder = ".";
  // Issue 23. Every write has its own file: two bakes of one output, as
  // parallel build jobs run them, never share an inode (one shared temporary
  // name let a baker exit 0 while the file held the other's asset, or a
  // corrupt mix of both), and the last rename wins whole.
  //
  // First choice, O_TMPFILE: the file has no name while the bytes go out and
  // are synced, so a baker killed there (SIGKILL, OOM) leaves nothing behind.
  // It is named only once complete, then renamed over the output at once.
  // Where the filesystem lacks O_TMPFILE (or /proc is missing), a named
  // temporary file created with O_EXCL, removed on every error path.
  std::filesystem::path temp;
  int err = 0;
  const char* step = "writing";
  int fd = ::open(folder.string().c_str(), O_TMPFILE | O_WRONLY | O_CLOEXEC, 0666);
  if (fd >= 0) {
    err = write_and_sync(fd, bytes, &step);
    if (err == 0) {
      temp = name_anonymous_file(fd, target);
      if (temp.empty()) {  // complete, but it cannot be named: write again, named
        ::close(fd);
        fd = -1;
      }
    }
  }
  if (fd < 0 && err == 0) {
    for (int attempt = 0; attempt < 16 && fd < 0; ++attempt) {
      temp = unique_temp_name(target);
      fd = ::open(temp.string().c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
      if (fd < 0 && errno != EEXIST) break;
    }
    if (fd < 0) {
      const int open_err = errno;
      return Status::error(ErrorCode::kInvalidArgument, "%s: cannot create a temporary file beside it: %s",
                           path.c_str(), std::strerror(open_err));
    }
    err = write_and_sync(fd, bytes, &step);
  }
  if (::close(fd) != 0 && err == 0) {
    err = errno;
    step = "closing";
  }
  // Any failure removes the temporary file (if it has a name yet) and the
  // rename never happens: the file at `path`, if any, is left as it was.
  std::error_code ec;
  if (err != 0) {
    if (!temp.empty()) std::filesystem::remove(temp, ec);
    return Status::error(ErrorCode::kInvalidArgument,
                         "%s: not written: %s %zu bytes failed: %s (the previous file, if any, is unchanged)",
                         path.c_str(), step, bytes.size(), std::strerror(err));
  }
  std::filesystem::rename(temp, target, ec);
  if (ec) {
    const std::string why = ec.message();
    std::filesystem::remove(temp, ec);
    return Status::error(ErrorCode::kInvalidArgument, "%s: cannot replace the file: %s", path.c_str(), why.c_str());
  }
  sync_folder(target);
  return Status::ok_status();
}

}  // namespace shellik::baker

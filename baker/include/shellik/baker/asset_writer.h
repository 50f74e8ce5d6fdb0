// Writes the .shk container (runtime/include/shellik/asset_container.h):
// sections sorted by type, each 16-byte aligned and zero padded, the CRC
// filled in. The same sections always give the same bytes (build caches
// compare them), and files are written atomically: a failed write leaves no
// file behind and never a half-written one.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "shellik/asset_container.h"
#include "shellik/status.h"

namespace shellik::baker {

class AssetWriter {
 public:
  // Copies the bytes. element_size must divide data.size().
  Status add_section(std::uint32_t type, std::uint32_t element_size, std::span<const std::byte> data);
  template <class T>
  Status add_array(std::uint32_t type, std::span<const T> values) {
    return add_section(type, static_cast<std::uint32_t>(sizeof(T)), std::as_bytes(values));
  }
  Status finish(std::vector<std::byte>* out) const;

 private:
  struct Section {
    std::uint32_t type, element_size;
    std::vector<std::byte> data;
  };
  std::vector<Section> sections_;
};

// Writes `bytes` to `path` through a temporary file in the same folder and a
// rename, so readers see either the old file or the complete new one. Every
// write, the fsync and the close are checked: on a full disk (ENOSPC) or past
// a file size limit (EFBIG) the temporary file is removed, the old file at
// `path` is left as it was, and the message names the path and the reason.
// Each call has a temporary file of its own, so concurrent writes of one path
// (parallel build jobs) leave one writer's bytes whole, never a mix. It is
// unnamed (O_TMPFILE) until complete and synced, so a writer killed mid-write
// leaves nothing behind; where the filesystem lacks O_TMPFILE, a named O_EXCL
// file. After the rename the folder is fsynced too.
Status write_file_atomically(const std::string& path, std::span<const std::byte> bytes);

}  // namespace shellik::baker

// Shared helpers of the fuzz targets (fuzz/README.md): a per-process scratch
// file for the importers that read paths, and the asset exercise.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace shellik::fuzz {

// Writes the input to a scratch file of this process (in $TMPDIR or /tmp)
// with the given suffix and returns its path; the same path every call.
std::string write_scratch(const std::uint8_t* data, std::size_t size, const char* suffix);

// Opens the bytes as an asset; when it is valid, creates an instance on every
// level (at most 4), solves a frame at rest and with the handles moved, and
// upsamples. Aborts when a call that returned ok gave a non-finite output.
void exercise_asset(const std::uint8_t* data, std::size_t size);

}  // namespace shellik::fuzz

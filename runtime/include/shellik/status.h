// Error reporting for the whole runtime: a code a program can switch on and a
// message a person can read. No exceptions cross the API, and a Status never
// allocates (the message lives in a fixed buffer), so it is safe on the
// per-frame path.
#pragma once

#include <cstdint>

#include "shellik/export.h"

namespace shellik {

// Values are part of the API: never renumber, only append.
enum class ErrorCode : std::uint32_t {
  kOk = 0,
  kInvalidArgument = 1,         // a count, size or option that makes no sense
  kIndexOutOfRange = 2,         // a triangle or handle names a vertex that does not exist
  kDegenerateTriangle = 3,      // repeated vertex index or zero area
  kNonManifoldEdge = 4,         // an edge shared by more than two triangles
  kInconsistentOrientation = 5, // two triangles traverse an edge in the same direction
  kIsolatedVertex = 6,          // a vertex no triangle uses
  kConnectivityMismatch = 7,    // an example pose does not match the base mesh
  kNonFiniteInput = 8,          // NaN or Inf in positions, targets, weights or options
  kEmptyMesh = 9,
  kNonManifoldVertex = 10,      // a vertex whose triangles form more than one fan
  kNumericalFailure = 11,       // the linear solve broke down (should never happen)
  kCorruptAsset = 12,           // an asset blob fails validation (size, offsets, checksum, ...)
  kUnsupportedVersion = 13,     // an asset of a format version this runtime does not read
  kGpuFailure = 14,             // a Vulkan call failed, or the device lacks what the GPU pass needs
  kOutOfMemory = 15,            // an allocation failed (C interface; C++ callers see std::bad_alloc)
  kOutOfReach = 16,             // a finite target, example weight or soft weight beyond its documented reach
  kImporterFailed = 17,         // the baker's importer process crashed, ran out of memory or of time
};

SHELLIK_API const char* to_string(ErrorCode code);

class SHELLIK_API Status {
 public:
  Status() = default;
  static Status ok_status() { return Status(); }
  // printf-style message; truncated to the buffer, never allocates.
  static Status error(ErrorCode code, const char* format, ...)
#if defined(__GNUC__)
      __attribute__((format(printf, 2, 3)))
#endif
      ;

  bool ok() const { return code_ == ErrorCode::kOk; }
  ErrorCode code() const { return code_; }
  const char* message() const { return message_; }

 private:
  ErrorCode code_ = ErrorCode::kOk;
  char message_[256] = {};
};

}  // namespace shellik

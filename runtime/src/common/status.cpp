#include "shellik/status.h"

#include <cstdarg>
#include <cstdio>

namespace shellik {

const char* to_string(ErrorCode code) {
  switch (code) {
    case ErrorCode::kOk: return "ok";
    case ErrorCode::kInvalidArgument: return "invalid argument";
    case ErrorCode::kIndexOutOfRange: return "index out of range";
    case ErrorCode::kDegenerateTriangle: return "degenerate triangle";
    case ErrorCode::kNonManifoldEdge: return "non-manifold edge";
    case ErrorCode::kInconsistentOrientation: return "inconsistent orientation";
    case ErrorCode::kIsolatedVertex: return "isolated vertex";
    case ErrorCode::kConnectivityMismatch: return "connectivity mismatch";
    case ErrorCode::kNonFiniteInput: return "non-finite input";
    case ErrorCode::kEmptyMesh: return "empty mesh";
    case ErrorCode::kNonManifoldVertex: return "non-manifold vertex";
    case ErrorCode::kNumericalFailure: return "numerical failure";
    case ErrorCode::kCorruptAsset: return "corrupt asset";
    case ErrorCode::kUnsupportedVersion: return "unsupported asset version";
    case ErrorCode::kGpuFailure: return "GPU failure";
    case ErrorCode::kOutOfMemory: return "out of memory";
    case ErrorCode::kOutOfReach: return "out of reach";
    case ErrorCode::kImporterFailed: return "importer failed";
  }
  return "unknown error";
}

Status Status::error(ErrorCode code, const char* format, ...) {
  Status s;
  s.code_ = code;
  va_list args;
  va_start(args, format);
  std::vsnprintf(s.message_, sizeof(s.message_), format, args);
  va_end(args);
  return s;
}

}  // namespace shellik

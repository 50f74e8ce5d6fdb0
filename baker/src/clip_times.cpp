#include "clip_times.h"

#include <cmath>

namespace shellik::baker {

Status sample_times(const ClipSample& sample, const ClipInfo& info, const std::string& file,
                    std::vector<double>* times) {
  times->clear();
  if (!sample.times.empty()) {
    *times = sample.times;
  } else if (sample.every_n_frames != 0) {
    if (sample.every_n_frames < 0) {
      return Status::error(ErrorCode::kInvalidArgument,
                           "%s: clip \"%s\": every_n_frames is %d, expected > 0", file.c_str(),
                           info.name.c_str(), sample.every_n_frames);
    }
    if (!std::isfinite(sample.fps) || !(sample.fps > 0.0)) {
      return Status::error(ErrorCode::kInvalidArgument,
                           "%s: clip \"%s\": fps is %g, expected a finite number > 0", file.c_str(),
                           info.name.c_str(), sample.fps);
    }
    const double step = sample.every_n_frames / sample.fps;
    const double frames = std::floor((info.end - info.start) / step + 1e-9);
    if (frames > 1e6) {
      return Status::error(ErrorCode::kInvalidArgument,
                           "%s: clip \"%s\": every %d frames at %g fps gives %.0f poses, too many",
                           file.c_str(), info.name.c_str(), sample.every_n_frames, sample.fps,
                           frames + 1);
    }
    for (int k = 0; k <= static_cast<int>(frames); ++k) times->push_back(info.start + k * step);
  } else if (info.end > info.start) {
    for (int k = 0; k < kDefaultSamplesPerClip; ++k) {
      times->push_back(info.start + k * (info.end - info.start) / kDefaultSamplesPerClip);
    }
  } else {
    times->push_back(info.start);
  }
  for (const double t : *times) {
    if (!std::isfinite(t) || t < -kClipTimeTolerance || t > info.end + kClipTimeTolerance) {
      return Status::error(ErrorCode::kInvalidArgument,
                           "%s: clip \"%s\": time %g is outside the clip's range [0, %g]",
                           file.c_str(), info.name.c_str(), t, info.end);
    }
  }
  return Status::ok_status();
}

}  // namespace shellik::baker

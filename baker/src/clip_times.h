// The times at which a ClipSample samples a clip (import_skinned.h's rules),
// shared by the glTF and the Assimp importers so that --clip means the same
// for every format.
#pragma once

#include <string>
#include <vector>

#include "shellik/baker/import_skinned.h"
#include "shellik/status.h"

namespace shellik::baker {

inline constexpr double kClipTimeTolerance = 1e-6;  // seconds, for "time within the clip"

// The times `sample` asks for in clip `info` of `file` (for messages); checks
// them against [0, info.end].
Status sample_times(const ClipSample& sample, const ClipInfo& info, const std::string& file,
                    std::vector<double>* times);

}  // namespace shellik::baker

// --export OUT.glb: the played animation as glTF 2.0, so any viewer can play
// it and any tool can compare it with ground truth. One mesh, the render
// mesh's own vertices in their order and count: base POSITION = the rest
// pose, base NORMAL = frame 0's normals; one morph target per played frame
// (POSITION and NORMAL deltas to the base), and a STEP animation of the
// node's weights that shows frame i (weights e_i) at time i / fps.
#pragma once

#include <string>
#include <vector>

#include "shellik/asset.h"
#include "shellik/upsample.h"

namespace shellik::demo {

// Returns "" or the error.
std::string export_glb(const std::string& path, const Asset& asset, const std::vector<std::vector<RenderVertex>>& frames,
                       double fps);

}  // namespace shellik::demo

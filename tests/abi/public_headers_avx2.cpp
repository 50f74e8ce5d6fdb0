// Compiled with -mavx2 -mfma (tests/CMakeLists.txt), as an engine built with
// -march=native compiles shellik's headers, while the library itself is
// built without: every public struct that crosses the interface must keep
// the layout the library was built with. The headers' own static_asserts
// fire here if not; this file adds the offsets an engine's code relies on.
#include <cstddef>

#include "shellik/crowd_job.h"
#include "shellik/frame_job.h"
#include "shellik/instance.h"
#include "shellik/shellik_c.h"
#include "shellik/upsample.h"

namespace {

using shellik::HandleTarget;

// The hazard is real under these flags: Eigen aligns a 3x4 of doubles (and
// a 4x4, a quaternion) to 32 bytes with AVX, where a build without gives 16.
static_assert(alignof(Eigen::Matrix<double, 3, 4>) == 32, "this unit must be built with AVX (-mavx2)");

static_assert(offsetof(HandleTarget, point) == 8);
static_assert(offsetof(HandleTarget, transform) == 32);
static_assert(offsetof(HandleTarget, weight) == 128);
static_assert(sizeof(shellik::Float3) == 12 && sizeof(shellik::CoarseFrame) == 32);

}  // namespace

// The fast CPU upsampler (issue 15): the formula of upsample.h, laid out for
// SIMD and split into jobs an engine can spread over its threads. The CPU
// reference (UpsampleJob) stays the definition; this path agrees with it
// within a tested tolerance (docs/DECISIONS.md, "Fast CPU upsampler").
//
//   once per binding    UpsampleLayout::create(data)      the binding in render-vertex
//                                                         order, 8 vertices a block
//   once per character  UpsampleFrame::create(layout)     that character's per-frame state
//   per frame           UpsampleFrameJob (phase 1)        coarse frames -> 3x4 matrices and
//                                                         sign-aligned quaternions, O(coarse)
//                       UpsamplePositionsJob (phase 2)    positions of any render-vertex range,
//                                                         on any thread, after phase 1
//                       UpsampleNormalsJob (phase 3)      normals of any render-vertex range,
//                                                         after every phase-2 range of the frame
//
// Positions are the reference formula, rounded differently (the blended 3x4
// matrix of the coarse frames, fused multiply-adds on AVX2). Normals are the
// reference's own: the area-weighted face normals around each vertex,
// recomputed from phase 2's positions with the reference's expression in the
// reference's order (fed the reference's positions, phase 3 returns its
// normals bit for bit). Cheaper schemes were measured and rejected: a rotated
// rest normal is up to 171 degrees off on a real bake (docs/DECISIONS.md,
// "Fast CPU upsampler").
//
// The one barrier is between phases 2 and 3: a vertex's normal reads its
// neighbours' positions. Inside a phase every render vertex reads only its
// own data, so ranges split any way give the same bits as one run. Nothing
// allocates after the two create() calls.
//
// Outputs are write-only: no job reads an element of a `positions` or
// `normals` span it is given, so they may point straight into an engine's
// write-only mapping (OGRE's HBU_DYNAMIC_WRITE_ONLY_DISCARDABLE, a GL or
// Vulkan buffer mapped for writing on a discrete GPU). Phase 2 writes each
// position twice, into the output and into the character's UpsampleFrame,
// and phase 3 reads the frame's copy.
#pragma once

#include <atomic>
#include <cstdint>
#include <mutex>
#include <span>

#include "shellik/allocator.h"
#include "shellik/export.h"
#include "shellik/status.h"
#include "shellik/upsample.h"

namespace shellik {

namespace detail {
struct UpsampleLayoutAccess;
}
struct UpsampleFrameJob;

// Which inner loop phase 2 runs: the best the CPU has (AVX2 + FMA where
// present, picked once at run time), or one named. The portable kernel gives
// the same results within kFastUpsampleKernelTolerance of the AVX2 one.
enum class UpsampleKernel : std::uint32_t { kBest = 0, kPortable = 1, kAvx2 = 2 };

// The name of the kernel kBest picks on this CPU ("avx2" or "portable").
SHELLIK_API const char* best_upsample_kernel_name();

// A coarse vertex's frame as phase 2 reads it: v[0..11] the rows of the 3x4
// matrix [R | c − R (C − o)] (o: the layout's origin), v[12..15] the rotation
// as a quaternion (x, y, z, w), sign-aligned with its neighbours when
// UpsampleFrame::signs_aligned() says so. 64 bytes, two AVX registers.
struct alignas(32) CoarseTransform {
  float v[16];
};
static_assert(sizeof(CoarseTransform) == 64);

// The binding of one level, rearranged for phase 2: render-vertex order (a
// seam vertex's shell data is copied to each of its render vertices), blocks
// of 8 vertices with every per-vertex quantity in 8 consecutive floats,
// positions relative to the rest bounding box's centre. Immutable once made;
// shared by every character and thread that plays the binding.
class SHELLIK_API UpsampleLayout {
 public:
  // Builds the layout (O(size), allocates through the allocator hook). Checks
  // the data (UpsampleData::validate()), and that every shell vertex a
  // triangle around a render vertex uses has a render vertex of its own (the
  // shell is the render mesh welded, so every bake has).
  static Status create(const UpsampleData& data, UpsampleLayout* out);

  std::uint32_t render_vertex_count() const { return render_count_; }
  std::uint32_t coarse_vertex_count() const { return coarse_count_; }
  std::uint32_t example_count() const { return example_count_; }
  std::size_t memory_bytes() const;

 private:
  friend struct detail::UpsampleLayoutAccess;
  friend struct UpsampleFrameJob;
  struct alignas(32) Lane8 {
    float v[8];
  };
  struct alignas(32) Index8 {
    std::uint32_t v[8];
  };
  std::uint32_t render_count_ = 0, coarse_count_ = 0, example_count_ = 0;
  float origin_[3] = {0, 0, 0};
  Vector<Index8> index_;        // per render vertex: its 8 coarse indices
  Vector<Lane8> weight_;        // per render vertex: its 8 weights
  Vector<Lane8> blocks_;        // per block of 8: rest position, examples' detail
  // Per render vertex, the triangles around its shell vertex (the
  // reference's CSR order), each as its three corners' render vertices.
  Vector<std::uint32_t> fan_offsets_, fan_corners_;
  Vector<Float4> coarse_rest_;  // C − o
  // Sign alignment (phase 1): coarse vertices in breadth-first order over the
  // pairs (first influence, other influence) of some vertex, each with its
  // parent (or kNoParent), and every such pair once.
  Vector<std::uint32_t> order_, parent_, pair_a_, pair_b_;
};

// A layout built on first use, once, by whichever thread asks first (the
// others wait for it): what an AssetLevel holds, so that Instances on any
// threads share one layout per level and an engine that only uses the GPU
// pass never pays for it (about 250 bytes a render vertex with 8 examples).
// The layout's blocks come from the allocator current at that first call
// (allocator.h) and go back to it when the owner is destroyed. A failed build
// (kOutOfMemory, a refused binding) leaves it unbuilt; the next call tries again.
class SHELLIK_API LazyUpsampleLayout {
 public:
  LazyUpsampleLayout() = default;
  LazyUpsampleLayout(const LazyUpsampleLayout&) = delete;
  LazyUpsampleLayout& operator=(const LazyUpsampleLayout&) = delete;

  // The layout of `data` (always the same data for one object), building it
  // on the first call. Throws std::bad_alloc when the allocator has no block.
  Status get(const UpsampleData& data, const UpsampleLayout** out) const;
  // Whether a layout has been built (then get() neither locks nor allocates).
  bool built() const { return ready_.load(std::memory_order_acquire); }

 private:
  mutable std::mutex mutex_;
  mutable std::atomic<bool> ready_{false};
  mutable UpsampleLayout layout_;
};

// One character's per-frame state for phase 2 (what UpsampleFrameJob writes).
class SHELLIK_API UpsampleFrame {
 public:
  Status create(const UpsampleLayout& layout);  // allocates once
  const UpsampleLayout* layout() const { return layout_; }
  std::size_t memory_bytes() const;
  std::span<const CoarseTransform> transforms() const { return transforms_; }
  // True when one sign per coarse vertex puts every blended pair in the same
  // hemisphere (always, for poses a skeleton can reach): phase 2 then blends
  // quaternions without a per-vertex sign test. Otherwise phase 2 tests each
  // pair as the reference does (slower, same result).
  bool signs_aligned() const { return aligned_; }
  // The render positions of this frame as phase 2 wrote them (all of them
  // once every range is done): what phase 3 reads, so that it never reads
  // the caller's output.
  std::span<const Float3> positions() const { return positions_; }
  // Phase 3 on positions from elsewhere (another upsampler's, a test's):
  // copies them in place of phase 2's. kInvalidArgument unless there is one
  // per render vertex. Allocation-free.
  Status set_positions(std::span<const Float3> positions);

 private:
  friend struct UpsampleFrameJob;
  friend struct UpsamplePositionsJob;
  friend struct detail::UpsampleLayoutAccess;
  const UpsampleLayout* layout_ = nullptr;
  Vector<CoarseTransform> transforms_;
  Vector<float> sign_;
  // Phase 2's copy of the positions. Written through the const frame that
  // phase 2 is given: ranges of one frame run at once on any threads and
  // each writes its own [begin, end), as they do into the output.
  mutable Vector<Float3> positions_;
  bool aligned_ = false;
};

// Phase 1: once per character per frame, before any phase-2 range of it.
struct SHELLIK_API UpsampleFrameJob {
  const UpsampleLayout* layout = nullptr;
  std::span<const CoarseFrame> frames;  // coarse_vertex_count
  UpsampleFrame* output = nullptr;      // created from `layout`

  Status validate() const;  // sizes, finite frames
  Status run() const;       // validate(), then the transforms
};

// Phase 2: the positions of render vertices [begin, end) of one character.
// Jobs of the same frame may run at once on any threads over disjoint ranges
// of the same output array.
struct SHELLIK_API UpsamplePositionsJob {
  const UpsampleLayout* layout = nullptr;
  const UpsampleFrame* frame = nullptr;  // after UpsampleFrameJob of this frame
  std::span<const float> alpha;          // example_count
  std::span<const float> coarse_alpha;   // optional, as UpsampleJob::coarse_alpha; empty: `alpha` everywhere
  std::uint32_t begin = 0, end = 0;      // render vertices, begin <= end <= render_vertex_count
  std::span<Float3> positions;           // render_vertex_count (the job writes [begin, end), never reads it)
  UpsampleKernel kernel = UpsampleKernel::kBest;

  // Sizes, range, finite α and coarse_alpha, the kernel exists on this CPU.
  // A coarse_alpha of 2^31 entries or more (8 GiB) is refused: the AVX2
  // kernel gathers it with 32-bit offsets.
  Status validate() const;
  // validate(), then the range. A non-finite output (a pose near float range)
  // is refused with kNumericalFailure naming the render vertex; the span then
  // holds a partial result.
  Status run() const;
};

// Phase 3: the normals of render vertices [begin, end), once phase 2 has
// written every position of the frame. Ranges as in phase 2. The positions
// come from `frame` (UpsampleFrame::positions()), not from phase 2's output.
struct SHELLIK_API UpsampleNormalsJob {
  const UpsampleLayout* layout = nullptr;
  const UpsampleFrame* frame = nullptr;  // after every UpsamplePositionsJob range of this frame
  std::uint32_t begin = 0, end = 0;
  std::span<Float3> normals;             // render_vertex_count (the job writes [begin, end), never reads it)

  Status validate() const;
  // validate(), then the range; a normal that overflows float (vertices
  // around 1e19 apart) is refused with kNumericalFailure naming the vertex.
  Status run() const;
};

// Largest difference between the portable and AVX2 kernels' positions
// (tested), in units of the rest bounding-box diagonal plus the largest
// translation.
inline constexpr double kFastUpsampleKernelTolerance = 1e-5;

}  // namespace shellik

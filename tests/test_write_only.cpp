// Outputs are write-only (fast_upsample.h, upsample.h): no upsampler reads
// an element of the positions or normals it is given, so that an engine can
// hand it a write-only mapping. The outputs here live on pages with no
// access at all; each fault says whether it was a read or a write (x86-64's
// page-fault error code), the page is opened for that one instruction
// (single-stepped with the trap flag) and closed again. Any read of an
// output element fails the test; the writes are counted, so that a test
// that saw none would fail too.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <vector>

#include "shellik/content/shapes.h"
#include "shellik/fast_upsample.h"
#include "shellik/upsample.h"
#include "synthetic_binding.h"

#if defined(__x86_64__) && defined(__linux__)
#define SHELLIK_WRITE_ONLY_TEST 1
#include <csignal>
#include <sys/mman.h>
#include <ucontext.h>
#include <unistd.h>
#else
#define SHELLIK_WRITE_ONLY_TEST 0
#endif

namespace shellik {
namespace {

#if SHELLIK_WRITE_ONLY_TEST

// The watched range and what the handlers saw. Plain globals: the handlers
// touch nothing else (async-signal-safe: mprotect and these).
struct Watch {  // NOLINT
  std::uintptr_t begin = 0, end = 0;
  std::uintptr_t open_pages[8] = {};
  int open_count = 0;
  volatile sig_atomic_t reads = 0, writes = 0;
};
Watch g_watch;
constexpr std::uintptr_t kTrapFlag = 0x100;
constexpr long kPageFaultWrite = 0x2;

void on_segv(int, siginfo_t* info, void* context) {
  auto* uc = static_cast<ucontext_t*>(context);
  const auto address = reinterpret_cast<std::uintptr_t>(info->si_addr);
  if (address < g_watch.begin || address >= g_watch.end || g_watch.open_count == 8) {
    // Not ours: the default action (a crash with the usual report).
    signal(SIGSEGV, SIG_DFL);
    return;
  }
  if ((uc->uc_mcontext.gregs[REG_ERR] & kPageFaultWrite) != 0)
    g_watch.writes = g_watch.writes + 1;
  else
    g_watch.reads = g_watch.reads + 1;
  const std::uintptr_t page = address & ~static_cast<std::uintptr_t>(::sysconf(_SC_PAGESIZE) - 1);
  ::mprotect(reinterpret_cast<void*>(page), static_cast<std::size_t>(::sysconf(_SC_PAGESIZE)), PROT_READ | PROT_WRITE);
  g_watch.open_pages[g_watch.open_count++] = page;
  uc->uc_mcontext.gregs[REG_EFL] |= kTrapFlag;  // close it again after this instruction
}

void on_trap(int, siginfo_t*, void* context) {
  auto* uc = static_cast<ucontext_t*>(context);
  for (int i = 0; i < g_watch.open_count; ++i)
    ::mprotect(reinterpret_cast<void*>(g_watch.open_pages[i]), static_cast<std::size_t>(::sysconf(_SC_PAGESIZE)),
               PROT_NONE);
  g_watch.open_count = 0;
  uc->uc_mcontext.gregs[REG_EFL] &= ~static_cast<greg_t>(kTrapFlag);
}

// `count` Float3 on pages of their own, no access until a write opens them.
class WriteOnly {
 public:
  explicit WriteOnly(std::size_t count) : count_(count) {
    const auto page = static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
    bytes_ = (count * sizeof(Float3) + page - 1) / page * page;
    void* p = ::mmap(nullptr, bytes_, PROT_NONE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    data_ = p == MAP_FAILED ? nullptr : static_cast<Float3*>(p);
  }
  ~WriteOnly() {
    if (data_ != nullptr) ::munmap(data_, bytes_);
  }
  WriteOnly(const WriteOnly&) = delete;
  WriteOnly& operator=(const WriteOnly&) = delete;
  std::span<Float3> span() { return {data_, count_}; }
  // The contents, read with the watch off (after the upsampler is done).
  std::vector<Float3> read_back() {
    ::mprotect(data_, bytes_, PROT_READ);
    std::vector<Float3> out(data_, data_ + count_);
    ::mprotect(data_, bytes_, PROT_NONE);
    return out;
  }
  std::uintptr_t begin() const { return reinterpret_cast<std::uintptr_t>(data_); }
  std::uintptr_t end() const { return begin() + bytes_; }

 private:
  std::size_t count_, bytes_ = 0;
  Float3* data_ = nullptr;
};

// Installs the handlers over [lo, hi) for its lifetime.
class Watching {
 public:
  Watching(std::uintptr_t lo, std::uintptr_t hi) {
    g_watch = Watch{};
    g_watch.begin = lo;
    g_watch.end = hi;
    struct sigaction sa {};
    sa.sa_flags = SA_SIGINFO;
    sigemptyset(&sa.sa_mask);
    sa.sa_sigaction = on_segv;
    sigaction(SIGSEGV, &sa, &old_segv_);
    sa.sa_sigaction = on_trap;
    sigaction(SIGTRAP, &sa, &old_trap_);
  }
  ~Watching() {
    sigaction(SIGSEGV, &old_segv_, nullptr);
    sigaction(SIGTRAP, &old_trap_, nullptr);
  }
  Watching(const Watching&) = delete;
  Watching& operator=(const Watching&) = delete;

 private:
  struct sigaction old_segv_ {}, old_trap_ {};
};

struct Outputs {
  WriteOnly positions, normals;
  explicit Outputs(std::size_t n) : positions(n), normals(n) {}
  // One mapping after the other is not promised: watch the span of both.
  std::uintptr_t lo() const { return std::min(positions.begin(), normals.begin()); }
  std::uintptr_t hi() const { return std::max(positions.end(), normals.end()); }
};

testing::SyntheticBinding binding() {
  const PoseSet bar = content::make_bar();
  testing::SyntheticBindingOptions o;
  o.coarse_count = 40;
  o.example_count = 3;
  return testing::make_synthetic_binding(bar.rest, bar.triangles, o);
}

TEST(WriteOnlyOutputs, TheWatchSeesAReadOfAnOutput) {
  // The test's own check: a read of an output element is counted.
  Outputs out(1000);
  {
    Watching watch(out.lo(), out.hi());
    out.positions.span()[500] = Float3{1, 2, 3};
    const volatile float* read = &out.positions.span()[700].y;
    const float value = *read;
    EXPECT_EQ(value, 0.0f);
  }
  EXPECT_EQ(g_watch.reads, 1);
  EXPECT_GE(g_watch.writes, 1);  // one store or several, as the compiler splits the Float3
  EXPECT_EQ(out.positions.read_back()[500].z, 3.0f);
}

TEST(WriteOnlyOutputs, TheReferenceUpsamplerNeverReadsItsOutputs) {
  const testing::SyntheticBinding b = binding();
  const UpsampleData data = b.data();
  const std::vector<CoarseFrame> frames = testing::random_frames(b, 5);
  const std::vector<float> alpha = testing::random_alpha(b, 5);
  std::vector<Float3> scratch(data.shell_vertex_count), want_p(data.render_vertex_count),
      want_n(data.render_vertex_count);
  UpsampleJob job;
  job.data = &data;
  job.frames = frames;
  job.alpha = alpha;
  job.shell_scratch = scratch;
  job.positions = want_p;
  job.normals = want_n;
  ASSERT_TRUE(job.run().ok());
  Outputs out(data.render_vertex_count);
  job.positions = out.positions.span();
  job.normals = out.normals.span();
  Status s;
  {
    Watching watch(out.lo(), out.hi());
    s = job.run();
  }
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(g_watch.reads, 0) << "reads of an output element";
  EXPECT_GT(g_watch.writes, 0);
  const std::vector<Float3> p = out.positions.read_back(), n = out.normals.read_back();
  EXPECT_EQ(std::memcmp(p.data(), want_p.data(), sizeof(Float3) * p.size()), 0);
  EXPECT_EQ(std::memcmp(n.data(), want_n.data(), sizeof(Float3) * n.size()), 0);
}

TEST(WriteOnlyOutputs, TheFastUpsamplersRangeJobsNeverReadTheirOutputs) {
  const testing::SyntheticBinding b = binding();
  const UpsampleData data = b.data();
  const std::vector<CoarseFrame> frames = testing::random_frames(b, 6);
  const std::vector<float> alpha = testing::random_alpha(b, 6);
  UpsampleLayout layout;
  ASSERT_TRUE(UpsampleLayout::create(data, &layout).ok());
  const std::uint32_t n = layout.render_vertex_count();
  for (UpsampleKernel kernel : {UpsampleKernel::kPortable, UpsampleKernel::kBest}) {
    UpsampleFrame frame;
    ASSERT_TRUE(frame.create(layout).ok());
    ASSERT_TRUE((UpsampleFrameJob{&layout, frames, &frame}).run().ok());
    // The same frame into ordinary memory, for the bits.
    std::vector<Float3> want_p(n), want_n(n);
    UpsamplePositionsJob positions;
    positions.layout = &layout;
    positions.frame = &frame;
    positions.alpha = alpha;
    positions.kernel = kernel;
    positions.end = n;
    positions.positions = want_p;
    ASSERT_TRUE(positions.run().ok());
    ASSERT_TRUE((UpsampleNormalsJob{&layout, &frame, 0, n, want_n}).run().ok());
    // Then in three ranges each, into the watched outputs.
    Outputs out(n);
    positions.positions = out.positions.span();
    const std::uint32_t cuts[4] = {0, n / 3, 2 * n / 3 + 5, n};
    Status s;
    {
      Watching watch(out.lo(), out.hi());
      for (int r = 0; r < 3 && s.ok(); ++r) {
        positions.begin = cuts[r];
        positions.end = cuts[r + 1];
        s = positions.run();
      }
      for (int r = 0; r < 3 && s.ok(); ++r)
        s = UpsampleNormalsJob{&layout, &frame, cuts[r], cuts[r + 1], out.normals.span()}.run();
    }
    ASSERT_TRUE(s.ok()) << s.message();
    EXPECT_EQ(g_watch.reads, 0) << "reads of an output element, kernel " << static_cast<int>(kernel);
    EXPECT_GT(g_watch.writes, 0);
    const std::vector<Float3> p = out.positions.read_back(), nn = out.normals.read_back();
    EXPECT_EQ(std::memcmp(p.data(), want_p.data(), sizeof(Float3) * n), 0);
    EXPECT_EQ(std::memcmp(nn.data(), want_n.data(), sizeof(Float3) * n), 0);
  }
}

#else

TEST(WriteOnlyOutputs, NeedsX86_64Linux) { GTEST_SKIP() << "the page-fault error code is read on x86-64 Linux"; }

#endif

}  // namespace
}  // namespace shellik

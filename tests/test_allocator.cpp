// The engine's allocator (issue 13 item 6, issue 14 item 5): every runtime
// allocation goes through the installed shellik::Allocator (C++ and C), every
// byte comes back, nothing bypasses it, and an allocator that runs dry at any
// point makes Asset::open / Instance::create fail cleanly with nothing leaked.
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cstring>
#include <memory>
#include <vector>

#include "allocation_counter.h"
#include "baked_bar.h"
#include "malloc_counter.h"
#include "shellik/allocator.h"
#include "shellik/asset.h"
#include "shellik/baker/bake.h"
#include "shellik/content/shapes.h"
#include "shellik/frame_job.h"
#include "shellik/instance.h"
#include "shellik/shellik_c.h"

namespace shellik {
namespace {

// Counts blocks and bytes, checks each free against its allocation (a fixed
// table: the allocator itself must not allocate), and can be told to fail
// from the n-th allocation on.
class CountingAllocator final : public Allocator {
 public:
  void* allocate(std::size_t size, std::size_t alignment) noexcept override {
    if (fail_from_ >= 0 && allocations_ >= fail_from_) {
      ++refused_;
      return nullptr;
    }
    void* p = testing::uncounted_aligned_alloc(size, alignment);
    if (p == nullptr) return nullptr;
    ++allocations_;
    live_bytes_ += static_cast<long>(size);
    total_bytes_ += static_cast<long>(size);
    Entry* e = find(p, /*insert=*/true);
    if (e == nullptr) {
      ++bad_frees_;  // table full: counted as an error, the test fails
    } else {
      e->size = size;
      e->alignment = alignment;
    }
    return p;
  }
  void deallocate(void* block, std::size_t size, std::size_t alignment) noexcept override {
    Entry* e = find(block, /*insert=*/false);
    if (e == nullptr || e->size != size || e->alignment != alignment) ++bad_frees_;
    if (e != nullptr) e->block = kTombstone;
    ++frees_;
    live_bytes_ -= static_cast<long>(size);
    testing::uncounted_free(block);
  }

  void fail_from(long n) { fail_from_ = n; }
  long allocations() const { return allocations_; }
  long frees() const { return frees_; }
  long live_bytes() const { return live_bytes_; }
  long total_bytes() const { return total_bytes_; }
  long bad_frees() const { return bad_frees_; }
  long refused() const { return refused_; }

 private:
  struct Entry {
    void* block = nullptr;
    std::size_t size = 0, alignment = 0;
  };
  static inline void* const kTombstone = reinterpret_cast<void*>(1);
  Entry* find(void* block, bool insert) {
    std::size_t h = (reinterpret_cast<std::uintptr_t>(block) >> 4) * 0x9E3779B97F4A7C15ull;
    for (std::size_t probe = 0; probe < table_.size(); ++probe) {
      Entry& e = table_[(h + probe) % table_.size()];
      if (e.block == block) return &e;
      if (e.block == nullptr) {
        if (!insert) return nullptr;
        e.block = block;
        return &e;
      }
      if (insert && e.block == kTombstone) {
        e.block = block;
        return &e;
      }
    }
    return nullptr;
  }

  std::vector<Entry> table_ = std::vector<Entry>(1 << 16);
  long fail_from_ = -1, allocations_ = 0, frees_ = 0, live_bytes_ = 0, total_bytes_ = 0, bad_frees_ = 0,
       refused_ = 0;
};

// Installs an allocator for one scope.
struct Installed {
  explicit Installed(Allocator* a) : previous(set_allocator(a)) {}
  ~Installed() { set_allocator(previous); }
  Allocator* previous;
};

std::vector<std::byte> bar_asset() {
  const PoseSet bar = content::make_bar_pose_set();
  std::vector<std::byte> bytes;
  const Status s = baker::bake(bar, {}, testing::bar_description(bar, /*frozen_bottom=*/false), &bytes);
  EXPECT_TRUE(s.ok()) << s.message();
  return bytes;
}

// What bypassed the hook in each phase of a character's life.
struct Bypass {
  long open = 0, create = 0, frames = 0, destroy = 0;
};

// Counts operator new and the C heap for one phase.
class PhaseCounter {
 public:
  long total() const { return news_.count() + mallocs_.count(); }

 private:
  testing::MallocCounter mallocs_;
  testing::AllocationCounter news_;
};

// One character's life: open, an instance per level, a few frames of solve +
// upsample each, destroy. `bypass` (optional) gets what bypassed the hook.
Status run_character(std::span<const std::byte> bytes, std::span<Float3> positions, std::span<Float3> normals,
                     int frames, Bypass* bypass = nullptr) {
  Bypass local;
  Bypass& b = bypass != nullptr ? *bypass : local;
  auto asset = std::make_unique<Asset>();
  Status s;
  {
    PhaseCounter c;
    s = Asset::open(bytes, asset.get());
    b.open += c.total();
  }
  if (!s.ok()) return s;
  for (std::uint32_t level = 0; level < asset->level_count(); ++level) {
    InstanceConfig config;
    config.level = level;
    std::unique_ptr<Instance> instance;
    {
      PhaseCounter c;
      s = Instance::create(*asset, config, &instance);
      b.create += c.total();
    }
    if (!s.ok()) return s;
    HandleTarget target{0, HandleTarget::Kind::kPoint, Vec3(0, 0, 4)};
    FrameJob job;
    job.instance = instance.get();
    job.targets = std::span(&target, 1);
    job.positions = positions;
    job.normals = normals;
    {
      PhaseCounter c;
      for (int f = 0; f < frames && s.ok(); ++f) {
        target.point = Vec3(0.1 * f, 0, 4 - 0.02 * f);
        s = job.run();
      }
      b.frames += c.total();
    }
    if (!s.ok()) return s;
    PhaseCounter c;
    instance.reset();
    b.destroy += c.total();
  }
  PhaseCounter c;
  asset.reset();
  b.destroy += c.total();
  return Status::ok_status();
}

TEST(Allocator, EveryRuntimeAllocationGoesThroughTheHookAndComesBack) {
  const auto bytes = bar_asset();
  ASSERT_FALSE(bytes.empty());
  std::vector<Float3> positions, normals;
  {
    Asset probe;
    ASSERT_TRUE(Asset::open(bytes, &probe).ok());
    positions.resize(probe.render_vertex_count());
    normals.resize(probe.render_vertex_count());
  }
  CountingAllocator counting;
  Bypass bypass;
  Status s;
  {
    Installed installed(&counting);
    s = run_character(bytes, positions, normals, 5, &bypass);
  }
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_GT(counting.allocations(), 50) << "the runtime allocated almost nothing through the hook";
  EXPECT_EQ(counting.allocations(), counting.frees());
  EXPECT_EQ(counting.live_bytes(), 0) << "bytes not given back";
  EXPECT_EQ(counting.bad_frees(), 0) << "frees with a size or alignment other than allocated";
  EXPECT_EQ(bypass.open, 0) << "Asset::open allocated outside the hook";
  EXPECT_EQ(bypass.frames, 0) << "frames allocated outside the hook";
  EXPECT_EQ(bypass.destroy, 0) << "destruction allocated outside the hook";
  // The elimination order comes baked (asset_schema.h, kLevelEliminationOrder):
  // no Eigen AMD, whose sparse matrices use Eigen's own heap, at create.
  EXPECT_EQ(bypass.create, 0) << "Instance::create allocated outside the hook";
  std::printf("[ hook ] %ld allocations, %ld bytes through the hook; outside it (operator new + C heap%s): "
              "open %ld, create %ld, frames %ld, destroy %ld\n",
              counting.allocations(), counting.total_bytes(),
              testing::MallocCounter::available() ? "" : "; the C heap not counted under a sanitizer", bypass.open,
              bypass.create, bypass.frames, bypass.destroy);
}

TEST(Allocator, ObjectsFreeThroughTheAllocatorTheyWereMadeUnder) {
  const auto bytes = bar_asset();
  CountingAllocator first;
  Asset asset;
  std::unique_ptr<Instance> instance;
  {
    Installed installed(&first);
    ASSERT_TRUE(Asset::open(bytes, &asset).ok());
    ASSERT_TRUE(Instance::create(asset, {}, &instance).ok());
  }
  // The system heap is back; the objects still free through `first`.
  const long made = first.allocations();
  EXPECT_GT(made, 0);
  instance.reset();
  asset = Asset();
  EXPECT_EQ(first.frees(), made);
  EXPECT_EQ(first.live_bytes(), 0);
  EXPECT_EQ(first.bad_frees(), 0);
}

// Issue 14 item 5: an allocator that runs dry after n blocks, for every n the
// life of a character needs: kOutOfMemory (or success once n is enough),
// never a crash, and every byte given back.
TEST(Allocator, RunningDryAtAnyPointFailsCleanlyAndLeaksNothing) {
  const auto bytes = bar_asset();
  std::vector<Float3> positions, normals;
  {
    Asset probe;
    ASSERT_TRUE(Asset::open(bytes, &probe).ok());
    positions.resize(probe.render_vertex_count());
    normals.resize(probe.render_vertex_count());
  }
  long needed = 0;
  {
    CountingAllocator counting;
    Installed installed(&counting);
    ASSERT_TRUE(run_character(bytes, positions, normals, 2).ok());
    needed = counting.allocations();
  }
  ASSERT_GT(needed, 0);
  int out_of_memory = 0;
  for (long n = 0; n <= needed; ++n) {
    CountingAllocator dry;
    dry.fail_from(n);
    Status s;
    {
      Installed installed(&dry);
      s = run_character(bytes, positions, normals, 2);
    }
    if (n < needed) {
      EXPECT_EQ(s.code(), ErrorCode::kOutOfMemory) << "allocation " << n << " of " << needed << ": " << s.message();
      out_of_memory += s.code() == ErrorCode::kOutOfMemory;
    } else {
      EXPECT_TRUE(s.ok()) << s.message();
    }
    EXPECT_EQ(dry.live_bytes(), 0) << "leak after failing allocation " << n;
    EXPECT_EQ(dry.allocations(), dry.frees()) << "after failing allocation " << n;
    EXPECT_EQ(dry.bad_frees(), 0);
    if (HasFailure()) break;
  }
  std::printf("[ dry ] %ld allocations needed; each of them refused in turn: %d clean kOutOfMemory\n", needed,
              out_of_memory);
}

// The C interface: shk_set_allocator's function pointers see every block.
struct CCounts {
  std::atomic<long> allocations{0}, frees{0}, live{0};
};
void* c_allocate(void* user, size_t size, size_t alignment) {
  auto* c = static_cast<CCounts*>(user);
  ++c->allocations;
  c->live += static_cast<long>(size);
  return testing::uncounted_aligned_alloc(size, alignment);
}
void c_deallocate(void* user, void* block, size_t size, size_t) {
  auto* c = static_cast<CCounts*>(user);
  ++c->frees;
  c->live -= static_cast<long>(size);
  testing::uncounted_free(block);
}

TEST(Allocator, TheCInterfaceRoutesEveryBlockThroughItsFunctions) {
  const auto bytes = bar_asset();
  CCounts counts;
  const shk_allocator a{&counts, c_allocate, c_deallocate};
  ASSERT_EQ(shk_set_allocator(&a), static_cast<uint32_t>(SHK_OK));
  shk_error error{};
  shk_asset* asset = nullptr;
  shk_instance* instance = nullptr;
  ASSERT_EQ(shk_asset_open(bytes.data(), bytes.size(), &asset, &error), static_cast<uint32_t>(SHK_OK)) << error.message;
  ASSERT_EQ(shk_instance_create(asset, shk_asset_level_count(asset) - 1, 1, &instance, &error),
            static_cast<uint32_t>(SHK_OK))
      << error.message;
  shk_instance_destroy(instance);
  shk_asset_destroy(asset);
  EXPECT_EQ(shk_set_allocator(nullptr), static_cast<uint32_t>(SHK_OK));
  EXPECT_GT(counts.allocations.load(), 10);
  EXPECT_EQ(counts.allocations.load(), counts.frees.load());
  EXPECT_EQ(counts.live.load(), 0);
  const shk_allocator half{&counts, c_allocate, nullptr};
  EXPECT_EQ(shk_set_allocator(&half), static_cast<uint32_t>(SHK_ERROR_INVALID_ARGUMENT));
}

}  // namespace
}  // namespace shellik

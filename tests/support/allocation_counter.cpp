#include "allocation_counter.h"

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<bool> g_armed{false};
std::atomic<long> g_count{0};
}  // namespace

// Replacing the global operator new is the only portable way to see every
// allocation the code under test makes (Eigen's included). Every form that
// pairs with the replaced deletes is replaced too: the nothrow one (used by
// std::stable_sort's buffer) would otherwise come from the library and be
// freed here, which AddressSanitizer reports as a mismatch. The aligned forms
// (alignas(32) blocks) are counted and served by aligned_alloc.
namespace {
void count_one() {
  if (g_armed.load(std::memory_order_relaxed)) g_count.fetch_add(1, std::memory_order_relaxed);
}
void* aligned_block(std::size_t size, std::align_val_t align) {
  const auto a = static_cast<std::size_t>(align);
  const std::size_t rounded = (size == 0 ? a : (size + a - 1) / a * a);
  return std::aligned_alloc(a, rounded);
}
}  // namespace

void* operator new(std::size_t size) {
  count_one();
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  count_one();
  return std::malloc(size == 0 ? 1 : size);
}
void* operator new(std::size_t size, std::align_val_t align) {
  count_one();
  if (void* p = aligned_block(size, align)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t size, std::align_val_t align, const std::nothrow_t&) noexcept {
  count_one();
  return aligned_block(size, align);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }

namespace shellik::testing {

AllocationCounter::AllocationCounter() {
  g_count = 0;
  g_armed = true;
}
AllocationCounter::~AllocationCounter() { g_armed = false; }
long AllocationCounter::count() const { return g_count.load(); }

}  // namespace shellik::testing

#include "malloc_counter.h"

#include <atomic>
#include <cerrno>
#include <cstdlib>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define SHELLIK_MALLOC_COUNTER_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
#define SHELLIK_MALLOC_COUNTER_SANITIZED 1
#endif
#endif
#if defined(__GLIBC__) && !defined(SHELLIK_MALLOC_COUNTER_SANITIZED)
#define SHELLIK_MALLOC_COUNTER_ON 1
#endif

namespace {
std::atomic<bool> g_armed{false};
std::atomic<long> g_count{0};
// A breakpoint for debuggers: `break shellik_counted_malloc` shows who allocated.
extern "C" __attribute__((noinline)) void shellik_counted_malloc() { asm volatile(""); }
[[maybe_unused]] void count_one() {  // unused where the sanitizers own malloc
  if (g_armed.load(std::memory_order_relaxed)) {
    g_count.fetch_add(1, std::memory_order_relaxed);
    shellik_counted_malloc();
  }
}
}  // namespace

#if defined(SHELLIK_MALLOC_COUNTER_ON)
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t size) {
  count_one();
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  count_one();
  return __libc_calloc(count, size);
}
void* realloc(void* block, std::size_t size) {
  count_one();
  return __libc_realloc(block, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  count_one();
  return __libc_memalign(alignment, size);
}
void* memalign(std::size_t alignment, std::size_t size) {
  count_one();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  count_one();
  if (alignment < sizeof(void*) || (alignment & (alignment - 1)) != 0) return EINVAL;
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
void free(void* block) { __libc_free(block); }
}
#endif

namespace shellik::testing {

MallocCounter::MallocCounter() {
  g_count = 0;
  g_armed = true;
}
MallocCounter::~MallocCounter() { g_armed = false; }
long MallocCounter::count() const { return g_count.load(); }

bool MallocCounter::available() {
#if defined(SHELLIK_MALLOC_COUNTER_ON)
  return true;
#else
  return false;
#endif
}

void* uncounted_aligned_alloc(std::size_t size, std::size_t alignment) {
#if defined(SHELLIK_MALLOC_COUNTER_ON)
  return __libc_memalign(alignment, size);
#else
  const std::size_t rounded = (size + alignment - 1) / alignment * alignment;
  return std::aligned_alloc(alignment, rounded);
#endif
}

void uncounted_free(void* block) {
#if defined(SHELLIK_MALLOC_COUNTER_ON)
  __libc_free(block);
#else
  std::free(block);
#endif
}

}  // namespace shellik::testing

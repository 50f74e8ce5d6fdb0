// Counts calls to the C heap (malloc, calloc, realloc, aligned_alloc,
// posix_memalign, memalign) while armed: Eigen and the C library allocate
// there, beside operator new (allocation_counter.h). The counting works by
// defining those functions in the test executable over glibc's __libc_*
// entry points, so it exists only on glibc without a sanitizer (ASan and
// TSan define them themselves); available() says whether it counts.
#pragma once

#include <cstddef>

namespace shellik::testing {

class MallocCounter {
 public:
  MallocCounter();   // arms and zeroes the counter
  ~MallocCounter();  // disarms
  long count() const;
  static bool available();
};

// The C heap without counting (for a test's own allocator).
void* uncounted_aligned_alloc(std::size_t size, std::size_t alignment);
void uncounted_free(void* block);

}  // namespace shellik::testing

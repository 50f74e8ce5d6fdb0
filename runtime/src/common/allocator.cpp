#include "shellik/allocator.h"

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstring>

namespace shellik {
namespace {

class SystemAllocator final : public Allocator {
 public:
  void* allocate(std::size_t size, std::size_t alignment) noexcept override {
    return ::operator new(size, std::align_val_t(std::max(alignment, alignof(std::max_align_t))), std::nothrow);
  }
  void deallocate(void* block, std::size_t, std::size_t alignment) noexcept override {
    ::operator delete(block, std::align_val_t(std::max(alignment, alignof(std::max_align_t))));
  }
};

SystemAllocator g_system;
std::atomic<Allocator*> g_current{&g_system};

// What free_object needs, kept just in front of the object.
struct ObjectHeader {
  Allocator* allocator;
  std::size_t block_size;
  std::size_t alignment;
  std::size_t offset;  // from the block's start to the object
};
static_assert(sizeof(ObjectHeader) <= 32);
constexpr std::size_t kHeaderSpace = 32;

}  // namespace

Allocator::~Allocator() = default;

Allocator& system_allocator() { return g_system; }
Allocator& current_allocator() { return *g_current.load(std::memory_order_acquire); }

Allocator* set_allocator(Allocator* allocator) {
  return g_current.exchange(allocator != nullptr ? allocator : &g_system, std::memory_order_acq_rel);
}

void* allocate_object(std::size_t size, std::size_t alignment) {
  alignment = std::max(alignment, alignof(std::max_align_t));
  // The header sits in the `offset` bytes before the object, which keep the
  // object's alignment.
  const std::size_t offset = std::max(kHeaderSpace, alignment);
  if (size > SIZE_MAX - offset) throw std::bad_alloc();
  Allocator& allocator = current_allocator();
  auto* block = static_cast<unsigned char*>(allocator.allocate(size + offset, alignment));
  if (block == nullptr) throw std::bad_alloc();
  const ObjectHeader header{&allocator, size + offset, alignment, offset};
  std::memcpy(block + offset - sizeof(ObjectHeader), &header, sizeof header);
  return block + offset;
}

void free_object(void* object) noexcept {
  if (object == nullptr) return;
  auto* p = static_cast<unsigned char*>(object);
  ObjectHeader header;
  std::memcpy(&header, p - sizeof(ObjectHeader), sizeof header);
  header.allocator->deallocate(p - header.offset, header.block_size, header.alignment);
}

}  // namespace shellik

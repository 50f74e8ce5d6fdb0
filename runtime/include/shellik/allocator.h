// The engine's allocator: every block the runtime allocates (Asset tables,
// Instance, Solver, their scratch, temporaries at create time) comes from the
// Allocator installed here, and goes back to the one it came from. The
// default is the system heap (operator new). Like ozz::memory::Allocator and
// ACL's IAllocator, one per process, installed before the first shellik
// object is made:
//
//   MyEngineAllocator engine_heap;
//   shellik::set_allocator(&engine_heap);   // before any Asset::open
//   ... use shellik ...
//   shellik::set_allocator(nullptr);         // back to the system heap
//
// Every object keeps the allocator it was created under and frees through it,
// so an allocator must outlive the objects created under it, and swapping it
// while objects live is safe. The installed allocator is called from whatever
// thread creates or resizes an object (Instances on several threads: several
// threads at once); it must be thread-safe in that case. The per-frame path
// allocates nothing once an Instance has solved its first frame.
//
// Not routed (measured by tests/test_allocator.cpp):
// - the fill-reducing ordering at Solver::create when the config carries none
//   (SolverConfig::elimination_order): Eigen's AMD, whose sparse matrices
//   allocate on Eigen's own heap (about 28 small blocks, freed before create
//   returns). Assets carry the baker's order (asset_schema.h,
//   kLevelEliminationOrder), so Instance::create routes everything; only
//   assets baked before that section existed are ordered at create;
// - the optional sparse reference solver (LinearSolver::kSimplicialLDLT) and
//   CHOLMOD (LinearSolver::kCholmod: SuiteSparse's malloc, one block per
//   factorisation; runtime/src/solve/cholmod_solver.h);
// - the reference energy of energy.h (it fills the caller's Eigen objects);
// - the GPU pass (Vulkan's own allocation callbacks).
// C: shk_set_allocator in shellik_c.h.
#pragma once

#include <cstddef>
#include <deque>
#include <limits>
#include <new>
#include <vector>

#include "shellik/export.h"

namespace shellik {

class SHELLIK_API Allocator {
 public:
  virtual ~Allocator();
  // A block of `size` bytes (> 0) aligned to `alignment` (a power of two, at
  // most 4096), or nullptr when there is none. The runtime then fails the
  // call that needed it with ErrorCode::kOutOfMemory and frees what it had.
  virtual void* allocate(std::size_t size, std::size_t alignment) noexcept = 0;
  // A block this allocator returned, with the size and alignment it was asked for.
  virtual void deallocate(void* block, std::size_t size, std::size_t alignment) noexcept = 0;
};

// The system heap (aligned operator new / delete).
SHELLIK_API Allocator& system_allocator();
// The allocator new objects take: the installed one, else the system heap.
SHELLIK_API Allocator& current_allocator();
// Installs `allocator` (nullptr: the system heap) for objects created from
// now on, and returns the one it replaces (never nullptr).
SHELLIK_API Allocator* set_allocator(Allocator* allocator);

// A standard-library allocator over an Allocator: the runtime's containers.
// It holds the Allocator it was made under (current_allocator() by default),
// so a container frees through the allocator that filled it.
template <class T>
class StdAllocator {
 public:
  using value_type = T;
  using propagate_on_container_copy_assignment = std::true_type;
  using propagate_on_container_move_assignment = std::true_type;
  using propagate_on_container_swap = std::true_type;

  StdAllocator() noexcept : allocator_(&current_allocator()) {}
  explicit StdAllocator(Allocator& allocator) noexcept : allocator_(&allocator) {}
  template <class U>
  StdAllocator(const StdAllocator<U>& other) noexcept : allocator_(other.allocator()) {}

  T* allocate(std::size_t n) {
    if (n > std::numeric_limits<std::size_t>::max() / sizeof(T)) throw std::bad_array_new_length();
    void* p = allocator_->allocate(n * sizeof(T), alignof(T));
    if (p == nullptr) throw std::bad_alloc();
    return static_cast<T*>(p);
  }
  void deallocate(T* p, std::size_t n) noexcept { allocator_->deallocate(p, n * sizeof(T), alignof(T)); }

  Allocator* allocator() const noexcept { return allocator_; }
  template <class U>
  bool operator==(const StdAllocator<U>& other) const noexcept {
    return allocator_ == other.allocator();
  }

 private:
  Allocator* allocator_;
};

// The runtime's containers.
template <class T>
using Vector = std::vector<T, StdAllocator<T>>;
template <class T>
using Deque = std::deque<T, StdAllocator<T>>;

// Class-level operator new/delete through current_allocator(), for the
// runtime's heap objects (Instance, Solver, their Impl, an Asset's levels).
// The block remembers its allocator in a header in front of the object.
// Throws std::bad_alloc when the allocator has no block (inside the runtime
// that becomes kOutOfMemory at the API).
SHELLIK_API void* allocate_object(std::size_t size, std::size_t alignment);
SHELLIK_API void free_object(void* object) noexcept;

struct AllocatedObject {
  static void* operator new(std::size_t size) { return allocate_object(size, alignof(std::max_align_t)); }
  static void* operator new(std::size_t size, std::align_val_t alignment) {
    return allocate_object(size, static_cast<std::size_t>(alignment));
  }
  static void operator delete(void* object) noexcept { free_object(object); }
  static void operator delete(void* object, std::align_val_t) noexcept { free_object(object); }
};

}  // namespace shellik

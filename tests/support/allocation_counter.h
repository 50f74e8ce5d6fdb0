// Counts global operator new calls while armed (tests of "no allocation per frame").
#pragma once

namespace shellik::testing {

class AllocationCounter {
 public:
  AllocationCounter();   // arms and zeroes the counter
  ~AllocationCounter();  // disarms
  long count() const;
};

}  // namespace shellik::testing

#pragma once
// Counts heap allocations made by the calling thread while a guard is alive: malloc, calloc, realloc and the
// aligned allocators are interposed in alloc_counter.cpp (linked into every unit-test binary), so PCL's, Eigen's
// and Bullet's allocations count as well as operator new. Used to prove that real-time paths do not allocate.
#include <cstdint>

namespace mmt::test {

class AllocationCounter {
 public:
  AllocationCounter();
  ~AllocationCounter();
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;
  //! Allocations made on this thread since construction.
  std::uint64_t count() const;

 private:
  std::uint64_t start_;
};

}  // namespace mmt::test

// Per-thread heap allocation counting. Linking allocation_counter.cpp into a program replaces the
// global operator new/delete (every overload) and malloc, calloc, realloc, free and
// posix_memalign/aligned_alloc/memalign with versions that count calls made by threads that
// armed counting, then forward to glibc. Used by the no-heap tests and by the vessel process to
// prove that its control thread never allocates. Under AddressSanitizer (FLOTILLA_SANITIZE) nothing
// is replaced: ASan's allocator hooks count the same calls.
#pragma once

#include <cstdint>

namespace flotilla::rt {

struct AllocationCounts {
  std::uint64_t allocations = 0;  // malloc, calloc, realloc, new, aligned variants
  std::uint64_t frees = 0;        // free, delete (non-null)
};

// Starts counting for the calling thread (counters keep their values).
void arm_allocation_counting() noexcept;
void disarm_allocation_counting() noexcept;
AllocationCounts thread_allocation_counts() noexcept;
void reset_thread_allocation_counts() noexcept;

// Counts calls on this thread while alive.
class ScopedAllocationCount {
 public:
  ScopedAllocationCount() noexcept {
    reset_thread_allocation_counts();
    arm_allocation_counting();
  }
  ~ScopedAllocationCount() { disarm_allocation_counting(); }
  ScopedAllocationCount(const ScopedAllocationCount&) = delete;
  ScopedAllocationCount& operator=(const ScopedAllocationCount&) = delete;
  AllocationCounts counts() const noexcept { return thread_allocation_counts(); }
};

}  // namespace flotilla::rt

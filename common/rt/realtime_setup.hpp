// Real-time set-up of a process and of its control thread: locked memory, SCHED_FIFO with a
// priority, CPU affinity, a pre-faulted stack. Each request either succeeds or falls back and
// says why in one line; what was granted is reported (Telemetry, timing report).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace flotilla::rt {

struct RealtimeRequest {
  bool lock_memory = true;           // mlockall(MCL_CURRENT | MCL_FUTURE | MCL_ONFAULT), the runtime whole
  int fifo_priority = 0;             // 1..99: SCHED_FIFO at this priority; 0: normal scheduling
  int cpu = -1;                      // pin to this CPU; -1: no pinning
  std::size_t prefault_stack_bytes = 256 * 1024;
  bool lock_all_pages = false;       // mlockall(MCL_CURRENT | MCL_FUTURE): every page mapped resident
};

struct RealtimeGrant {
  bool memory_locked = false;
  bool fifo = false;
  int fifo_priority = 0;
  bool pinned = false;
  int cpu = -1;
  bool stack_prefaulted = false;
  std::size_t thread_stack_bytes = 0;  // the default stack of threads created after lock_process_memory; 0: the library's
  std::vector<std::string> warnings;  // one line per request that fell back
};

// Process-wide: locks current and future memory, each page as it is first touched, and the
// program's image and the C/C++ runtime (lock_runtime_images) whole at once; makes the default
// stack of every thread created afterwards default_thread_stack_bytes() (a locked 8 MiB stack per
// thread made a vessel process resident at about 100 MiB). Call once, early, before any thread is
// created. Without MCL_ONFAULT (kernels before 4.4) every mapping is locked whole, with a warning.
inline constexpr std::size_t kThreadStackBytes = 512 * 1024;
inline constexpr std::size_t kThreadStackMarginBytes = 256 * 1024;  // beyond a pre-faulted stack
std::size_t default_thread_stack_bytes(const RealtimeRequest& request);  // max(512 KiB, prefault + 256 KiB)
void lock_process_memory(const RealtimeRequest& request, RealtimeGrant& grant);
// mlock()s every loadable segment of the program and of libc, libm, libstdc++, libgcc_s and the
// dynamic loader, so that their pages are resident now; returns how many segments were refused.
int lock_runtime_images();

// On the calling thread: affinity, SCHED_FIFO, a pre-faulted stack. Call from the control thread
// before its loop starts (after the DDS participant exists: its threads inherit the creator's
// scheduling, and they must stay at normal priority).
void apply_thread_realtime(const RealtimeRequest& request, RealtimeGrant& grant);

// Minor and major page faults of the calling thread so far (getrusage(RUSAGE_THREAD)).
struct PageFaults {
  long minor = 0;
  long major = 0;
};
PageFaults thread_page_faults() noexcept;

// Resident set size of this process, KiB (/proc/self/status VmRSS), and its thread count.
long process_rss_kib();
int process_thread_count();

}  // namespace flotilla::rt

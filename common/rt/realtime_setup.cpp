#include "common/rt/realtime_setup.hpp"

#include <link.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>

namespace flotilla::rt {

namespace {

// The objects locked whole: the program itself (dl_iterate_phdr names it "") and the C and C++
// runtime it calls in its loops (libc, libm, libstdc++, libgcc_s, the dynamic loader).
bool locked_whole(const char* path) {
  const char* slash = std::strrchr(path, '/');
  const std::string name = slash ? slash + 1 : path;
  for (const char* prefix : {"libc.so", "libm.so", "libstdc++.so", "libgcc_s.so", "ld-linux"}) {
    if (name.rfind(prefix, 0) == 0) return true;
  }
  return name.empty();
}

int lock_object_segments(dl_phdr_info* info, std::size_t, void* refused) {
  if (!locked_whole(info->dlpi_name)) return 0;
  const auto page = static_cast<std::uintptr_t>(sysconf(_SC_PAGESIZE));
  for (int k = 0; k < info->dlpi_phnum; ++k) {
    const ElfW(Phdr)& segment = info->dlpi_phdr[k];
    if (segment.p_type != PT_LOAD || segment.p_memsz == 0) continue;
    const std::uintptr_t begin = (info->dlpi_addr + segment.p_vaddr) & ~(page - 1);
    const std::uintptr_t end = info->dlpi_addr + segment.p_vaddr + segment.p_memsz;
    if (mlock(reinterpret_cast<const void*>(begin), end - begin) != 0) ++*static_cast<int*>(refused);
  }
  return 0;
}

}  // namespace

int lock_runtime_images() {
  int refused = 0;
  dl_iterate_phdr(lock_object_segments, &refused);
  return refused;
}

std::size_t default_thread_stack_bytes(const RealtimeRequest& request) {
  return std::max(kThreadStackBytes, request.prefault_stack_bytes + kThreadStackMarginBytes);
}

void lock_process_memory(const RealtimeRequest& request, RealtimeGrant& grant) {
  if (!request.lock_memory) return;
  // Every thread created from now on (the DDS library's, the comms', the control thread) gets
  // this stack instead of the 8 MiB of RLIMIT_STACK, all of which mlockall would make resident.
  pthread_attr_t attributes;
  const std::size_t stack_bytes = default_thread_stack_bytes(request);
  if (pthread_attr_init(&attributes) == 0 && pthread_attr_setstacksize(&attributes, stack_bytes) == 0 &&
      pthread_setattr_default_np(&attributes) == 0) {
    grant.thread_stack_bytes = stack_bytes;
  } else {
    grant.warnings.push_back("cannot set the threads' default stack size: each thread keeps 8 MiB of locked stack");
  }
  pthread_attr_destroy(&attributes);
  // Every page locked once touched (MCL_ONFAULT), not every page mapped: mlockall's plain form
  // made the whole of each shared library resident (22 MiB of a 47 MiB vessel, most of it code
  // of libfastrtps, libcrypto and libsqlite3 that never runs) and each peer's shared-memory
  // segment. What the loops run is then locked whole, up front (lock_runtime_images).
  if (request.lock_all_pages) {
    grant.memory_locked = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
    if (!grant.memory_locked) grant.warnings.push_back(std::string("mlockall failed (") + std::strerror(errno) + ")");
  } else if (mlockall(MCL_CURRENT | MCL_FUTURE | MCL_ONFAULT) == 0) {
    grant.memory_locked = true;
    const int refused = lock_runtime_images();
    if (refused > 0) {
      grant.warnings.push_back("mlock refused " + std::to_string(refused) +
                               " segment(s) of the program or the C/C++ runtime: their pages are locked as first touched");
    }
  } else if (errno == EINVAL && mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    grant.memory_locked = true;
    grant.warnings.push_back("mlockall(MCL_ONFAULT) is not supported by this kernel: every mapping is locked whole");
  } else {
    grant.warnings.push_back(std::string("mlockall failed (") + std::strerror(errno) +
                             "): memory may be paged; page faults in the loop are possible");
  }
}

namespace {
// Touches `bytes` of stack so that the pages are mapped (and locked) before the loop runs.
__attribute__((noinline)) void touch_stack(std::size_t bytes) {
  constexpr std::size_t kChunk = 16 * 1024;
  volatile char buffer[kChunk];
  for (std::size_t k = 0; k < kChunk; k += 512) buffer[k] = 0;
  asm volatile("" : : "r"(buffer) : "memory");  // the writes must happen
  if (bytes > kChunk) touch_stack(bytes - kChunk);
}
}  // namespace

void apply_thread_realtime(const RealtimeRequest& request, RealtimeGrant& grant) {
  if (request.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(request.cpu, &set);
    const int rc = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
    if (rc == 0) {
      grant.pinned = true;
      grant.cpu = request.cpu;
    } else {
      grant.warnings.push_back("CPU affinity to cpu " + std::to_string(request.cpu) + " failed (" +
                               std::strerror(rc) + "): the scheduler places the control thread");
    }
  }
  if (request.fifo_priority > 0) {
    sched_param param{};
    param.sched_priority = request.fifo_priority;
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
    if (rc == 0) {
      grant.fifo = true;
      grant.fifo_priority = request.fifo_priority;
    } else {
      grant.warnings.push_back("SCHED_FIFO priority " + std::to_string(request.fifo_priority) + " refused (" +
                               std::strerror(rc) + "): the control thread runs at normal priority");
    }
  }
  if (request.prefault_stack_bytes > 0) {
    touch_stack(request.prefault_stack_bytes);
    grant.stack_prefaulted = true;
  }
}

PageFaults thread_page_faults() noexcept {
  rusage usage{};
  getrusage(RUSAGE_THREAD, &usage);
  return PageFaults{usage.ru_minflt, usage.ru_majflt};
}

long process_rss_kib() {
  std::ifstream status("/proc/self/status");
  std::string key;
  while (status >> key) {
    if (key == "VmRSS:") {
      long kib = 0;
      status >> kib;
      return kib;
    }
  }
  return -1;
}

int process_thread_count() {
  std::ifstream status("/proc/self/status");
  std::string key;
  while (status >> key) {
    if (key == "Threads:") {
      int n = 0;
      status >> n;
      return n;
    }
  }
  return -1;
}

}  // namespace flotilla::rt

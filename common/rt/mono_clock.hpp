// CLOCK_MONOTONIC (and CLOCK_REALTIME) helpers, and a wake-up signal between threads: a counting POSIX semaphore
// (each post lets one wait through; sem_post is async-signal-safe and does not allocate, so the
// control thread may post it).
#pragma once

#include <semaphore.h>
#include <time.h>

#include <cerrno>
#include <cstdint>

namespace flotilla::rt {

inline std::int64_t monotonic_now_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

// CLOCK_REALTIME, the clock of Fast DDS's source and reception timestamps (latencies measured
// against a SampleInfo's reception_timestamp must use it).
inline std::int64_t realtime_now_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

inline timespec to_timespec(std::int64_t ns) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / 1000000000LL);
  ts.tv_nsec = static_cast<long>(ns % 1000000000LL);
  return ts;
}

// Sleeps to an absolute CLOCK_MONOTONIC deadline (restarting after signals).
inline void sleep_until_ns(std::int64_t deadline_ns) noexcept {
  const timespec ts = to_timespec(deadline_ns);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

class WakeSignal {
 public:
  WakeSignal() noexcept { sem_init(&sem_, 0, 0); }
  ~WakeSignal() { sem_destroy(&sem_); }
  WakeSignal(const WakeSignal&) = delete;
  WakeSignal& operator=(const WakeSignal&) = delete;

  void post() noexcept { sem_post(&sem_); }
  // Waits up to timeout_ns; true if signalled. Consumes one post.
  bool wait_for_ns(std::int64_t timeout_ns) noexcept {
    const timespec deadline = to_timespec(monotonic_now_ns() + timeout_ns);
    while (true) {
      if (sem_clockwait(&sem_, CLOCK_MONOTONIC, &deadline) == 0) return true;
      if (errno != EINTR) return false;
    }
  }

 private:
  sem_t sem_{};
};

}  // namespace flotilla::rt

// Bounds a process's last step, its DDS participant's deletion (the plant: its comms shutdown):
// if that has not returned within `seconds`, the process says so on stderr and exits with
// `exit_code` (0 unless given: the gateway's is its verdict) without it. Made after every output
// is written and flushed, so what the process owes is on disk either way. That step has hung,
// rarely (a vessel once, the plant once, in about ten clean-clone test runs), and the launcher
// then SIGKILLed the process 5 s after its SIGTERM and reported it died.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <thread>

namespace flotilla::rt {

class ShutdownWatchdog {
 public:
  ShutdownWatchdog(double seconds, const char* what, int exit_code = 0)
      : thread_([this, seconds, what, exit_code] {
          std::unique_lock<std::mutex> lock(mutex_);
          if (done_cv_.wait_for(lock, std::chrono::duration<double>(seconds), [this] { return done_; })) return;
          std::fprintf(stderr, "%s did not return within %.1f s of the stop: exiting without it (outputs written)\n",
                       what, seconds);
          std::fflush(nullptr);
          std::_Exit(exit_code);
        }) {}
  ~ShutdownWatchdog() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
    }
    done_cv_.notify_all();
    thread_.join();
  }
  ShutdownWatchdog(const ShutdownWatchdog&) = delete;
  ShutdownWatchdog& operator=(const ShutdownWatchdog&) = delete;

 private:
  std::mutex mutex_;
  std::condition_variable done_cv_;
  bool done_ = false;
  std::thread thread_;  // last: it starts once the members above exist
};

}  // namespace flotilla::rt

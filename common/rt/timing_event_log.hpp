// A fixed-capacity log of a real-time thread's timing events (overruns, late wake-ups), each
// with its CLOCK_MONOTONIC time stamp, so that the timing report can compare them with the
// stalls that other processes of the same run saw (CLOCK_MONOTONIC is one clock for every
// process of the machine). Preallocated in the object itself: record() never allocates, never
// blocks and never fails; it keeps the first kCapacity events and counts the rest (and, for
// overruns, the deadlines they missed) as dropped. One writer thread; read after it has ended.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace flotilla::rt {

enum class TimingEventKind : std::uint8_t {
  kOverrun = 0,     // a cycle ended after its next deadline
  kLateWakeup = 1,  // a cycle started later than the logging threshold after its deadline
};

struct TimingEvent {
  std::int64_t t_ns = 0;      // CLOCK_MONOTONIC: the cycle's end (overrun) or its wake-up (late wake-up)
  std::int64_t late_ns = 0;   // how late: past the next deadline (overrun), past its deadline (wake-up)
  std::uint32_t missed = 0;   // deadlines skipped (overrun); 0 for a late wake-up
  TimingEventKind kind = TimingEventKind::kOverrun;
};

template <std::size_t Capacity>
class TimingEventLog {
 public:
  static constexpr std::size_t kCapacity = Capacity;

  void record(TimingEventKind kind, std::int64_t t_ns, std::int64_t late_ns, std::uint32_t missed) noexcept {
    if (size_ < Capacity) {
      events_[size_++] = TimingEvent{t_ns, late_ns, missed, kind};
      return;
    }
    ++dropped_;
    if (kind == TimingEventKind::kOverrun) dropped_overruns_ += missed;
  }
  void record_overrun(std::int64_t t_ns, std::int64_t late_ns, std::uint32_t missed) noexcept {
    record(TimingEventKind::kOverrun, t_ns, late_ns, missed);
  }
  void record_late_wakeup(std::int64_t t_ns, std::int64_t late_ns) noexcept {
    record(TimingEventKind::kLateWakeup, t_ns, late_ns, 0);
  }

  std::size_t size() const noexcept { return size_; }
  const TimingEvent& operator[](std::size_t k) const noexcept { return events_[k]; }
  std::uint64_t dropped() const noexcept { return dropped_; }                   // events not kept
  std::uint64_t dropped_overruns() const noexcept { return dropped_overruns_; }  // their missed deadlines

 private:
  std::array<TimingEvent, Capacity> events_{};
  std::size_t size_ = 0;
  std::uint64_t dropped_ = 0;
  std::uint64_t dropped_overruns_ = 0;
};

}  // namespace flotilla::rt

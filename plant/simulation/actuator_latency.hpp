// Sensor-to-actuator latency of one vessel, as the plant sees it: from sending SensorState k to
// receiving the first ActuatorCommand that answers k. Counts answers that came after the next
// sample had been sent (late) and samples never answered. Constant memory.
#pragma once

#include <array>
#include <cstdint>

#include "common/rt/latency_histogram.hpp"

namespace flotilla {

class ActuatorLatency {
 public:
  // A running-mission SensorState with sequence seq was sent at sent_ns (CLOCK_REALTIME).
  void on_sample_sent(std::uint64_t seq, std::int64_t sent_ns) noexcept;
  // A command answering sensor_seq was received at received_ns (CLOCK_REALTIME).
  void on_command(std::uint64_t sensor_seq, std::int64_t received_ns) noexcept;
  // Counts what is still unanswered (call once, at the end).
  void finish() noexcept;

  const rt::LatencyHistogram& histogram() const noexcept { return histogram_; }
  std::uint64_t samples_sent() const noexcept { return sent_; }
  std::uint64_t answered() const noexcept { return answered_; }
  std::uint64_t late() const noexcept { return late_; }
  std::uint64_t unanswered() const noexcept { return unanswered_; }

 private:
  struct Slot {
    std::uint64_t seq = 0;
    std::int64_t sent_ns = 0;
    bool used = false;
    bool answered = false;
  };
  static constexpr std::size_t kSlots = 256;
  void retire(Slot& slot) noexcept;

  std::array<Slot, kSlots> slots_{};
  rt::LatencyHistogram histogram_;
  std::uint64_t sent_ = 0, answered_ = 0, late_ = 0, unanswered_ = 0;
};

}  // namespace flotilla

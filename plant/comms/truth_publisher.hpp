// Publishes the plant's ground truth (PlantTruth) from a thread of its own, so that the water's
// loop never waits on the truth writer. The writer keeps a transient-local history for a gateway
// that rejoins after its loss (dds::truth_history_depth), and handing that history to the new
// gateway holds the writer for tens of milliseconds (measured: 50-65 ms for 1,500 ticks of 4
// vessels): written from the loop, that stall paused the water and sent every vessel to failsafe.
// The loop pushes each sample into a lock-free ring (no allocation, never blocks); this thread
// writes them in order. A full ring drops the sample and counts it (dropped()). Lockstep, which
// has no deadline to miss and must not lose a sample, writes on the loop's thread instead.
#pragma once

#include <atomic>
#include <cstdint>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <memory>
#include <thread>

#include "common/rt/latest_value.hpp"
#include "common/rt/mono_clock.hpp"
#include "flotilla.h"

namespace flotilla::plant {

class TruthPublisher {
 public:
  // 2.5 s of 16 vessels at 100 Hz.
  static constexpr std::size_t kCapacity = 4096;

  TruthPublisher(eprosima::fastdds::dds::DataWriter* writer, bool threaded) : writer_(writer) {
    if (!threaded) return;
    ring_ = std::make_unique<rt::EventRing<msg::PlantTruth, kCapacity>>();
    thread_ = std::thread([this] { run(); });
  }
  ~TruthPublisher() { stop(); }
  TruthPublisher(const TruthPublisher&) = delete;
  TruthPublisher& operator=(const TruthPublisher&) = delete;

  // The loop's side: wait-free when threaded.
  void publish(const msg::PlantTruth& sample) {
    if (!ring_) {
      msg::PlantTruth copy = sample;  // write() takes a non-const pointer
      writer_->write(&copy);
    } else if (ring_->push(sample)) {
      wake_.post();
    }
  }

  // Writes what is queued, then ends the thread (before the writer is destroyed). Idempotent.
  void stop() {
    if (!thread_.joinable()) return;
    stopping_.store(true);
    wake_.post();
    thread_.join();
  }

  std::uint64_t dropped() const noexcept { return ring_ ? ring_->dropped() : 0; }

 private:
  void run() {
    msg::PlantTruth sample;
    while (true) {
      wake_.wait_for_ns(100'000'000);
      while (ring_->pop(sample)) writer_->write(&sample);
      if (stopping_.load()) break;
    }
    while (ring_->pop(sample)) writer_->write(&sample);
  }

  eprosima::fastdds::dds::DataWriter* writer_;
  std::unique_ptr<rt::EventRing<msg::PlantTruth, kCapacity>> ring_;
  rt::WakeSignal wake_;
  std::atomic<bool> stopping_{false};
  std::thread thread_;
};

}  // namespace flotilla::plant

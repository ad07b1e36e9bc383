// Publishes the plant's ground truth (PlantTruth) from a thread of its own, so that the water's
// loop never waits on the truth writer (a reliable writer can hold it for tens of milliseconds:
// written from the loop, such a stall paused the water and sent every vessel to failsafe), and
// keeps each sample in the TruthHistory a rejoining gateway's replay is served from.
// The loop pushes each sample into a lock-free ring (no allocation, never blocks); this thread
// writes them in order. A full ring drops the sample and counts it (dropped()). Lockstep, which
// has no deadline to miss and must not lose a sample, writes on the loop's thread instead, to a
// keep-all writer (dds::truth_writer_qos): a write waits while the gateway has not acknowledged
// the vessel's oldest held sample, which holds the plant to the gateway's pace. A running tick's
// sample is tried until it is written or `patience_s` has passed (then dropped and counted, and
// said once); a waiting repeat once (the next repeat comes 0.1 s later).
#pragma once

#include <spdlog/spdlog.h>

#include <atomic>
#include <cmath>
#include <cstdint>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <memory>
#include <thread>

#include "common/rt/latest_value.hpp"
#include "common/rt/mono_clock.hpp"
#include "flotilla.h"
#include "plant/comms/truth_history.hpp"

namespace flotilla::plant {

class TruthPublisher {
 public:
  // 2.5 s of 16 vessels at 100 Hz.
  static constexpr std::size_t kCapacity = 4096;

  TruthPublisher(eprosima::fastdds::dds::DataWriter* writer, TruthHistory<msg::PlantTruth>& history, bool threaded,
                 double patience_s = 0.0)
      : writer_(writer), history_(history), patience_ns_(std::llround(patience_s * 1e9)) {
    if (!threaded) return;
    ring_ = std::make_unique<rt::EventRing<msg::PlantTruth, kCapacity>>();
    thread_ = std::thread([this] { run(); });
    pthread_setname_np(thread_.native_handle(), "truth-publish");
  }
  ~TruthPublisher() { stop(); }
  TruthPublisher(const TruthPublisher&) = delete;
  TruthPublisher& operator=(const TruthPublisher&) = delete;

  // The loop's side: wait-free when threaded. `running`: a tick of the mission, not a waiting repeat.
  void publish(const msg::PlantTruth& sample, bool running) {
    if (!ring_) {
      msg::PlantTruth copy = sample;  // write() takes a non-const pointer
      write_in_step(copy, running);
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

  std::uint64_t dropped() const noexcept { return ring_ ? ring_->dropped() : unacknowledged_; }

 private:
  void run() {
    msg::PlantTruth sample;
    while (true) {
      wake_.wait_for_ns(100'000'000);
      while (ring_->pop(sample)) write(sample);
      if (stopping_.load()) break;
    }
    while (ring_->pop(sample)) write(sample);
  }
  void write(msg::PlantTruth& sample) {
    writer_->write(&sample);
    history_.add(sample);
  }
  void write_in_step(msg::PlantTruth& sample, bool running) {
    const std::int64_t give_up_ns = rt::monotonic_now_ns() + patience_ns_;
    bool written = writer_->write(&sample);
    while (!written && running && rt::monotonic_now_ns() < give_up_ns) written = writer_->write(&sample);
    history_.add(sample);
    if (written || !running) return;
    if (unacknowledged_++ == 0)
      spdlog::warn("tick {}: vessel {}'s truth not acknowledged by the gateway within {:.1f} s; dropped (said once)",
                   sample.seq(), sample.vessel_id(), static_cast<double>(patience_ns_) * 1e-9);
  }

  eprosima::fastdds::dds::DataWriter* writer_;
  TruthHistory<msg::PlantTruth>& history_;
  std::int64_t patience_ns_;
  std::uint64_t unacknowledged_ = 0;  // lockstep: running samples dropped after patience_ns_
  std::unique_ptr<rt::EventRing<msg::PlantTruth, kCapacity>> ring_;
  rt::WakeSignal wake_;
  std::atomic<bool> stopping_{false};
  std::thread thread_;
};

}  // namespace flotilla::plant

// The vessel's durable writes, off the real-time threads: one normal-priority writer thread
// drains the control thread's tick record ring (firmware/executive/tick_record.hpp) into the
// record file and writes the Theta_hat checkpoints the transmit thread posts (a latest-value
// mailbox: a checkpoint not yet written is replaced by a newer one). No fsync, no file I/O and
// no logging on the control or transmit threads.
#pragma once

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>

#include "common/rt/latest_value.hpp"
#include "common/rt/mono_clock.hpp"
#include "firmware/executive/control_loop.hpp"
#include "firmware/storage/checkpoint.hpp"

namespace flotilla {

struct DurableWriterStats {
  std::uint64_t ticks_recorded = 0;
  std::uint64_t ticks_lost = 0;        // the ring was full: the record has a gap there
  std::uint64_t checkpoints_written = 0;
  std::uint64_t checkpoint_failures = 0;
  std::string first_error;             // the first write error, if any
};

class DurableWriter {
 public:
  // record_path empty: no record; checkpoint_path empty: no checkpoints.
  DurableWriter(TickRecordRing& ring, std::string record_path, std::string checkpoint_path);
  ~DurableWriter();
  DurableWriter(const DurableWriter&) = delete;
  DurableWriter& operator=(const DurableWriter&) = delete;

  // Opens the record and writes its header (the executive's configuration); starts the thread.
  bool start(const ExecutiveConfig& config, std::string& error);
  // Any thread but the control thread: queue a checkpoint (wait-free).
  void post_checkpoint(const VesselCheckpoint& checkpoint) noexcept;
  // Drains what is left, closes the record; valid stats after it.
  void stop();
  const DurableWriterStats& stats() const { return stats_; }

 private:
  void run();
  void drain();
  bool take_missions_up_to(std::uint32_t version);

  TickRecordRing& ring_;
  std::string record_path_;
  std::string checkpoint_path_;
  std::FILE* record_ = nullptr;
  struct FileSink;
  FileSink* sink_ = nullptr;
  rt::LatestValue<VesselCheckpoint> checkpoint_;
  rt::WakeSignal wake_;
  std::atomic<bool> running_{false};
  std::thread thread_;
  std::uint64_t last_tick_ = 0;
  std::unique_ptr<record::TickEntry> entry_;  // the step being encoded, with the mission it ran on
  std::uint32_t mission_version_ = 0;
  DurableWriterStats stats_;
};

}  // namespace flotilla

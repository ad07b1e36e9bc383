// The vessel's DDS side, in two non-real-time threads:
//   receive: takes SensorState, NavState and FormationCommand samples (WaitSet), validates them
//            (sample_validation.hpp), counts rejections, fills the mailboxes and the neighbour
//            snapshot; in lockstep it releases a tick when the own SensorState k and every
//            neighbour's NavState k-1 are in (or the lockstep timeout passed);
//   transmit: on each control step's report, publishes ActuatorCommand and NavState, and
//            Telemetry at the fleet's telemetry rate.
// The control thread never calls anything here: it only reads and writes the mailboxes.
#pragma once

#include <array>
#include <atomic>
#include <string>

#include "common/rt/latency_histogram.hpp"

#include "common/config/process_options.hpp"
#include "firmware/comms/sample_validation.hpp"
#include "firmware/executive/control_loop.hpp"

namespace flotilla {

struct RejectCounters {
  std::atomic<std::uint64_t> non_finite{0}, bad_id{0}, bad_stamp{0}, impossible{0}, out_of_order{0}, accepted{0};
  void count(RejectReason reason) noexcept;
};

class VesselComms {
 public:
  VesselComms(const ProcessOptions& options, std::int32_t vessel_id, VesselMailboxes& mailboxes,
              TransitionRing& transitions);
  ~VesselComms();
  VesselComms(const VesselComms&) = delete;
  VesselComms& operator=(const VesselComms&) = delete;

  bool start(std::string& error);  // participant and endpoints
  void receive_loop(const std::atomic<bool>& keep_running);
  void transmit_loop(const std::atomic<bool>& keep_running);
  void wake();  // unblocks receive_loop for shutdown
  // Before transmit_loop starts: write Theta_hat to this file (checkpoint.hpp) once per
  // `period_s` of mission time while a mission runs.
  void set_checkpoint(const std::string& path, double period_s);
  void stop();  // after both loops returned

  const RejectCounters& rejects() const { return rejects_; }
  std::uint64_t lockstep_timeouts() const { return lockstep_timeouts_.load(); }
  // Real time, after the transmit thread has ended: from the plant's send of a sample to the
  // return of the write of the command that answers it (samples after the warm-up).
  const rt::LatencyHistogram& command_sent_latency() const { return command_sent_; }

 private:
  struct Impl;
  Impl* impl_;
  RejectCounters rejects_;
  std::atomic<std::uint64_t> lockstep_timeouts_{0};
  rt::LatencyHistogram command_sent_;
  std::string checkpoint_path_;
  double checkpoint_period_s_ = 1.0;
};

}  // namespace flotilla

// The vessel's DDS side, in two non-real-time threads:
//   receive: takes SensorState, NavState and FormationCommand samples (WaitSet), validates them
//            (sample_validation.hpp), counts rejections, fills the mailboxes and the neighbour
//            snapshot; in lockstep the simulation harness's tick gate says when a tick's inputs
//            are in (vessel_harness.hpp). In lockstep the samples are taken as they arrive, by
//            the readers' listener in Fast DDS's own receive thread, and this thread keeps the
//            gate's timeouts and the neighbourhood filter's moves;
//   transmit: on each control step's report, publishes ActuatorCommand and NavState, and
//            Telemetry at the fleet's telemetry rate; posts checkpoints to the writer thread.
//            While waiting it also sends a waiting ActuatorCommand (zero thrust, never applied)
//            with each Telemetry: the plant's evidence that this vessel's link to it is up.
// The control thread never calls anything here: it only reads and writes the mailboxes.
#pragma once

#include <atomic>
#include <string>

#include "common/rt/latency_histogram.hpp"
#include "firmware/comms/message_conversion.hpp"
#include "firmware/comms/vessel_comms_config.hpp"
#include "firmware/comms/vessel_harness.hpp"
#include "firmware/executive/control_loop.hpp"
#include "firmware/storage/durable_writer.hpp"

namespace flotilla {

class VesselComms {
 public:
  // harness: null for a vessel without the simulation harness (real time, no injected faults).
  // writer: where checkpoints go (null: none).
  VesselComms(const VesselCommsConfig& config, VesselHarness* harness, VesselMailboxes& mailboxes,
              TransitionRing& transitions, DurableWriter* writer);
  ~VesselComms();
  VesselComms(const VesselComms&) = delete;
  VesselComms& operator=(const VesselComms&) = delete;

  bool start(std::string& error);  // participant and endpoints
  void receive_loop(const std::atomic<bool>& keep_running);
  void transmit_loop(const std::atomic<bool>& keep_running);
  void wake();  // unblocks receive_loop for shutdown
  void stop();  // after both loops returned

  const RejectCounters& rejects() const { return rejects_; }
  // Real time, after the transmit thread has ended: from the plant's send of a sample to the
  // return of the write of the command that answers it (samples after the warm-up).
  const rt::LatencyHistogram& command_sent_latency() const { return command_sent_; }
  // After the transmit thread has ended: its work per control step (command, NavState, the
  // checkpoint hand-off, Telemetry when due), from the report's signal to the end.
  const rt::LatencyHistogram& transmit_cycle() const { return transmit_cycle_; }

 private:
  struct Impl;
  struct SampleListener;
  // Takes what the readers hold, then the tick gate or the neighbour snapshot. Callers never wait
  // for each other: one that finds another at work leaves a note, and that one runs once more.
  void receive_available(bool on_receive_thread);
  void attach_readers();
  void take_formation_commands();
  void take_sensor_states();
  bool take_nav_states();
  void publish_step(const StepReport& report, double& next_checkpoint_s);
  bool telemetry_due(const StepReport& report);
  // Lockstep: the plant sent the SensorState of a tick again (plant/app/plant_loop.hpp): the
  // receive thread notes the tick, the transmit thread sends its command of it again.
  bool is_asked_again(const msg::SensorState& sensor) const;
  void answer_again(std::int64_t now_ns);

  Impl* impl_;
  RejectCounters rejects_;
  std::atomic<std::uint64_t> nav_delivered_{0};  // NavStates of other vessels the reader delivered
  std::atomic<std::uint32_t> mission_epoch_{0};  // of the FormationCommand held (receive -> Telemetry)
  std::atomic<bool> sensor_heard_{false};        // a SensorState accepted (receive -> Telemetry)
  static constexpr std::uint64_t kNotAsked = ~std::uint64_t{0};
  std::atomic<std::uint64_t> asked_again_tick_{kNotAsked};  // receive -> transmit
  std::atomic<std::uint64_t> answered_again_{0};             // commands sent again (transmit)
  rt::LatencyHistogram command_sent_;
  rt::LatencyHistogram transmit_cycle_;
};

}  // namespace flotilla

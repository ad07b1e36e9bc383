// The control thread: a fixed-rate loop on CLOCK_MONOTONIC with absolute-deadline sleeps,
// overruns counted and skipped (never a burst to catch up), or in lockstep one step per tick
// released by the comms thread. Each step reads the mailboxes, runs the executive and writes
// the report. Touches only mailboxes: no DDS, no logging, no heap.
#pragma once

#include <atomic>

#include "common/rt/mono_clock.hpp"
#include "firmware/executive/vessel_executive.hpp"

namespace flotilla {

struct VesselMailboxes {
  rt::LatestValue<SensorSample> sensor;          // comms -> control
  rt::LatestValue<NeighbourSnapshot> neighbours; // comms -> control
  rt::LatestValue<MissionSnapshot> mission;      // comms -> control
  rt::LatestValue<StepReport> report;            // control -> comms
  rt::LatestValue<LoopStats> stats;              // control -> comms
  rt::WakeSignal report_ready;                   // control -> comms: a report was written
  rt::WakeSignal tick_ready;                     // comms -> control (lockstep): a tick's inputs are in
};

class ControlLoop {
 public:
  // phase_lead_ns > 0 (real time): the loop's deadlines are phase-locked to the plant's sensor
  // stream, so that each cycle starts phase_lead_ns after the plant sent the sample it uses
  // (the deadlines stay absolute and the period fixed; only their phase is steered).
  ControlLoop(VesselExecutive& executive, VesselMailboxes& mailboxes, std::int64_t period_ns, bool lockstep,
              std::int64_t phase_lead_ns) noexcept
      : executive_(executive), mailboxes_(mailboxes), period_ns_(period_ns), lockstep_(lockstep),
        phase_lead_ns_(phase_lead_ns) {}

  void run(const std::atomic<bool>& keep_running) noexcept;

 private:
  void step_once(std::int64_t now_ns) noexcept;
  // The correction of the next deadline that moves the loop's phase towards the sensor's.
  std::int64_t phase_correction_ns(std::int64_t wake_ns) const noexcept;

  VesselExecutive& executive_;
  VesselMailboxes& mailboxes_;
  std::int64_t period_ns_;
  bool lockstep_;
  std::int64_t phase_lead_ns_;
  std::uint64_t phase_seq_ = 0;
  LoopStats stats_;
  SensorSample sensor_;
  NeighbourSnapshot neighbours_;
  MissionSnapshot mission_;
};

}  // namespace flotilla

// The control thread: a fixed-rate loop on CLOCK_MONOTONIC with absolute-deadline sleeps,
// overruns counted and skipped (never a burst to catch up), or in lockstep one step per tick
// released by the comms thread. Each step reads the mailboxes, runs the executive and writes
// the report. Touches only mailboxes: no DDS, no logging, no heap.
#pragma once

#include <array>
#include <atomic>

#include "common/rt/allocation_counter.hpp"
#include "common/rt/latency_histogram.hpp"
#include "common/rt/mono_clock.hpp"
#include "common/rt/realtime_setup.hpp"
#include "common/rt/timing_event_log.hpp"
#include "firmware/executive/tick_record.hpp"
#include "firmware/executive/vessel_executive.hpp"

namespace flotilla {

// The control thread's tick record, drained by the vessel's writer thread (normal priority) into
// record::TickEntry: each step's inputs and outputs without the mission, which changes only with
// a FormationCommand and goes through a ring of its own (the mission each step ran on is
// `mission_version`, the count of missions taken in). 256 steps (2.56 s at 100 Hz, 128 of the
// writer's 20 ms drains) of slack for the disk, 5.3 KiB each, all resident and locked (512 whole
// TickEntries, mission included, were 4.8 MiB of a 33 MiB vessel).
struct RecordedStep {
  std::uint64_t tick_index = 0;  // the executive's step count, from 1
  std::int64_t now_ns = 0;
  SensorSample sensor;
  NeighbourSnapshot neighbours;
  record::TickOutputs outputs;
  std::uint32_t mission_version = 0;  // 0: the default MissionSnapshot, before any was taken in
};
struct MissionChange {
  std::uint32_t version = 0;
  MissionSnapshot mission;
};
inline constexpr std::size_t kRecordRingTicks = 256;
inline constexpr std::size_t kRecordRingMissions = 8;  // more changes within one drain: a gap in the record
struct TickRecordRing {
  rt::EventRing<RecordedStep, kRecordRingTicks> steps;
  rt::EventRing<MissionChange, kRecordRingMissions> missions;
};

struct VesselMailboxes {
  rt::LatestValue<SensorSample> sensor;          // comms -> control
  rt::LatestValue<NeighbourSnapshot> neighbours; // comms -> control
  rt::LatestValue<MissionSnapshot> mission;      // comms -> control
  rt::LatestValue<StepReport> report;            // control -> comms
  rt::LatestValue<LoopStats> stats;              // control -> comms
  rt::WakeSignal report_ready;                   // control -> comms: a report was written
  rt::WakeSignal tick_ready;                     // comms -> control (lockstep): a tick's inputs are in
  rt::WakeSignal sensor_ready;                   // comms -> control (real time): a new SensorState is in
  TickRecordRing record;                         // control -> writer: what each step took in and gave out
};

// The comms' wait for the control thread's next step: true with it in `out` if a report not yet
// taken is there, whether the wake-up came or the wait timed out. The control thread writes the
// report, then posts; a wait that times out between the two still finds the report fresh, and
// taking it only when signalled lost that step's command for good (the plant held the lockstep
// tick for its whole timeout and asked again in vain, 1 loaded 32-vessel run in 10).
inline bool take_step_report(VesselMailboxes& mailboxes, StepReport& out, std::int64_t timeout_ns) noexcept {
  mailboxes.report_ready.wait_for_ns(timeout_ns);
  return mailboxes.report.read(out);
}

// Compute time per window of the run (one window = one second of cycles), for "compute time
// over the run": a fixed array, the first kMaxComputeWindows windows.
struct ComputeWindow {
  float mean_us = 0.0F;
  float max_us = 0.0F;
};
inline constexpr std::size_t kMaxComputeWindows = 3600;

// Real time: every overrun and every wake-up later than a tenth of the period (the logging
// threshold), time-stamped on CLOCK_MONOTONIC from the first cycle on (warm-up included, as the
// overrun count), the first kTimingEventCapacity of them; the timing report matches them with
// the stalls that the run's baselines saw (tools/timing/stall_attribution.py).
inline constexpr std::size_t kTimingEventCapacity = 4096;
inline constexpr std::int64_t kLateWakeupThresholdDivisor = 10;
using TimingEventLog = rt::TimingEventLog<kTimingEventCapacity>;

// What the control thread measured, read by the main thread after the loop has ended. Counted
// from the end of the warm-up: wake-up latency (start minus deadline), compute time, period seen
// (real time only; lockstep records compute time only), heap allocations and page faults.
struct ControlThreadReport {
  rt::RealtimeGrant grant;
  bool lockstep = false;
  std::uint64_t warmup_cycles = 0;
  std::uint64_t measured_cycles = 0;
  rt::LatencyHistogram wakeup_latency;
  rt::LatencyHistogram compute_time;
  rt::LatencyHistogram period;
  rt::LatencyHistogram sample_wait;  // real time: from the wake-up to the tick's sample being in
  rt::LatencyHistogram sensor_delivery;  // real time: plant's send to the comms thread's receipt, per sample used
  std::uint64_t sample_wait_timeouts = 0;
  rt::AllocationCounts allocations;
  rt::PageFaults page_faults;
  LoopStats stats;
  std::uint64_t cycles_per_window = 1;
  std::size_t compute_window_count = 0;
  std::array<ComputeWindow, kMaxComputeWindows> compute_windows{};
  std::int64_t late_wakeup_threshold_ns = 0;  // real time: period / kLateWakeupThresholdDivisor
  TimingEventLog events;
};

class ControlLoop {
 public:
  // Real time: phase_lock steers the loop's deadlines to the plant's sensor stream, so that each
  // cycle wakes phase_lead_ns after the plant sends the sample it will use (negative: before it;
  // the deadlines stay absolute and the period fixed; only their phase is steered). If that
  // sample is not in at the wake-up, the cycle waits for it at most max_sample_wait_ns, then runs
  // with what it has.
  ControlLoop(VesselExecutive& executive, VesselMailboxes& mailboxes, std::int64_t period_ns, bool lockstep,
              bool phase_lock, std::int64_t phase_lead_ns, std::int64_t max_sample_wait_ns,
              const rt::RealtimeRequest& realtime, std::uint64_t warmup_cycles) noexcept
      : executive_(executive), mailboxes_(mailboxes), period_ns_(period_ns), lockstep_(lockstep), phase_lock_(phase_lock),
        phase_lead_ns_(phase_lead_ns), max_sample_wait_ns_(max_sample_wait_ns), realtime_(realtime) {
    report_.lockstep = lockstep;
    report_.warmup_cycles = warmup_cycles;
    report_.cycles_per_window = static_cast<std::uint64_t>(std::max<std::int64_t>(1, 1'000'000'000 / period_ns));
    report_.late_wakeup_threshold_ns = lockstep ? 0 : period_ns / kLateWakeupThresholdDivisor;
  }

  // The control thread's body: real-time set-up, then the loop until keep_running is false.
  // memory_locked: what the process's mlockall got (done by the caller, before the threads).
  void run(const std::atomic<bool>& keep_running, bool memory_locked) noexcept;
  // Before run(): each step's inputs and outputs go into mailboxes.record (tick_record.hpp).
  void record_ticks(bool on) noexcept { record_ticks_ = on; }

  // Valid once run() has returned.
  const ControlThreadReport& report() const noexcept { return report_; }

 private:
  void step_once(std::int64_t now_ns) noexcept;
  void record_step(const StepReport& report, std::int64_t now_ns, bool new_mission) noexcept;
  // Real time: reads the sensor mailbox; if the newest sample is older than half a period, waits
  // (bounded) for the next one.
  void await_sample() noexcept;
  void run_realtime(const std::atomic<bool>& keep_running) noexcept;
  void run_lockstep(const std::atomic<bool>& keep_running) noexcept;
  void end_of_cycle(std::uint64_t cycle) noexcept;  // starts the measurement after the warm-up
  void record_compute(std::int64_t compute_ns) noexcept;
  // The correction of the next deadline that moves the loop's phase towards the sensor's.
  std::int64_t phase_correction_ns(std::int64_t wake_ns) const noexcept;

  VesselExecutive& executive_;
  VesselMailboxes& mailboxes_;
  std::int64_t period_ns_;
  bool lockstep_;
  bool phase_lock_;
  std::int64_t phase_lead_ns_;
  std::int64_t max_sample_wait_ns_;
  std::uint64_t gave_up_on_seq_ = ~std::uint64_t{0};  // the sample whose successor was waited for in vain
  std::uint64_t phase_seq_ = 0;
  bool record_ticks_ = false;
  std::uint32_t mission_version_ = 0;  // missions taken in (RecordedStep::mission_version)
  rt::RealtimeRequest realtime_;
  ControlThreadReport report_;
  rt::PageFaults faults_at_warmup_;
  LoopStats stats_;
  double window_sum_us_ = 0.0;
  double window_max_us_ = 0.0;
  std::uint64_t window_cycles_ = 0;
  SensorSample sensor_;
  NeighbourSnapshot neighbours_;
  MissionSnapshot mission_;
};

}  // namespace flotilla

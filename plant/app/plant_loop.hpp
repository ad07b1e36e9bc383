// The plant's loop: read (commands, CommandIntake), update (step the water, FleetPlant), write
// (SensorState and PlantTruth, PlantComms), on one of two clocks:
//   real time: the wall clock paces the fine steps (absolute deadlines); every `substeps` steps it
//              writes SensorState k and PlantTruth k; commands are taken every step. A stall longer
//              than two control periods is not caught up: the water pauses.
//   lockstep:  writes SensorState k, waits for every vessel's command answering k (or the
//              timeout), writes PlantTruth k, integrates the tick.
// Before the mission it writes the initial state at 10 Hz; after the last tick it idles until the
// gateway stops the mission. Runs on the calling thread; `stop` (set by a signal) ends every phase.
#pragma once

#include <csignal>
#include <memory>
#include <string>
#include <vector>

#include "harness/fault_record.hpp"
#include "harness/network_fault_schedule.hpp"
#include "harness/sensor_actuator_faults.hpp"
#include "plant/app/command_intake.hpp"
#include "plant/comms/plant_comms.hpp"
#include "plant/simulation/fleet_plant.hpp"
#include "plant/simulation/plant_config.hpp"

namespace flotilla::plant {

// Real time with a checkpoint file: resumes `plant` from a valid one at `path` (a restarted
// plant) and says so in the log; a missing file is a fresh start, a damaged one a warning.
void resume_from_checkpoint(FleetPlant& plant, const std::string& path);

class PlantLoop {
 public:
  // `config` must outlive the loop.
  PlantLoop(const PlantConfig& config, FleetPlant& plant, PlantComms& comms, const volatile std::sig_atomic_t& stop);

  // Real time: writes the water to `path` every kCheckpointTicks control ticks (empty: never).
  void write_checkpoints_to(const std::string& path) { checkpoint_path_ = path; }
  // Records when the faults the plant makes (sensor and actuator faults, network faults on its
  // outgoing links) started and ended at its mission time, as JSON lines (harness/fault_record.hpp).
  void record_faults_to(const std::string& path) { fault_record_ = std::make_unique<FaultRecord>(config_.faults, "plant", path); }

  // Writes the initial state until the gateway starts the mission. False if stopped first.
  bool wait_for_mission();
  void run_realtime();
  void run_lockstep();
  // After the last tick: idle until the gateway stops the mission or a signal arrives.
  void idle_until_stopped();

  CommandIntake& intake() { return intake_; }

 private:
  static constexpr long long kCheckpointTicks = 10;  // 10 Hz at the paper's 100 Hz
  static constexpr double kAskAgainAfterS = 1.0;

  bool running() const { return !stop_ && mission_ != MissionState::kStopped; }
  void write_sensors(bool running);
  void write_truth(bool running);  // running: a tick of the mission, not a waiting repeat
  void write_checkpoint();
  void record_faults();
  // Lockstep: waits for the commands answering `tick`; false if it timed out. Every
  // kAskAgainAfterS it sends the tick's SensorState again to the vessels that have not answered:
  // a reliable sample that Fast DDS 2.9.1 never delivered (a vessel's command of one tick, seen
  // in a loaded 32-vessel run) otherwise held the tick for the whole timeout. A vessel that has
  // answered sends its command again (firmware/comms/lockstep_answer.hpp); one that never had
  // the sample takes it as its tick.
  bool await_commands(long long tick, double timeout_s);
  void ask_again(long long tick, double waited_s);

  const PlantConfig& config_;
  FleetPlant& plant_;
  PlantComms& comms_;
  const volatile std::sig_atomic_t& stop_;
  std::unique_ptr<SensorActuatorFaults> sensor_faults_;  // the slice's sensor and actuator faults, if any
  NetworkFaultSchedule outgoing_;  // the network faults on the plant's links, for the record
  std::unique_ptr<FaultRecord> fault_record_;
  CommandIntake intake_;
  MissionState mission_ = MissionState::kWaiting;
  std::vector<SensorSample> sent_;  // lockstep: the tick's SensorState of each vessel, as sent
  long long ticks_asked_again_ = 0;
  std::string checkpoint_path_;
  bool checkpoint_warned_ = false;
};

}  // namespace flotilla::plant

// One mission, start to end: publish the waiting mission, wait for the fleet, start it, record it,
// stop it, write the outputs. Owns the time line; the DDS side is GatewayComms, the recording is
// gateway/recording. Single-threaded: only the stop flag and GatewayComms::wake() cross threads.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "common/config/scenario.hpp"
#include "gateway/comms/gateway_comms.hpp"
#include "gateway/recording/mission_journal.hpp"
#include "gateway/recording/mission_recorder.hpp"
#include "gateway/recording/startup_tracker.hpp"
#include "gateway/recording/telemetry_log.hpp"

namespace flotilla::gateway {

struct RunSettings {
  bool lockstep = false;
  std::string transport_name;
  std::uint32_t domain_id = 0;
  std::string out_dir;
  std::vector<std::string> overrides;
  std::string journal_path;  // empty: no journal
  bool rejoin = false;       // resume the mission of journal_path (mission_journal.hpp)
};

enum class EndReason { kCompleted, kInterrupted, kStartupTimeout, kMissionTimeout, kStalled, kOutputError };

class MissionRunner {
  using Clock = std::chrono::steady_clock;

 public:
  MissionRunner(const Scenario& scenario, const RunSettings& settings, const std::atomic<bool>& stop_requested,
                Clock::time_point gateway_start);

  // Opens DIR/telemetry.csv and the journal. With `rejoin`, replays the journal first: the
  // mission it started is resumed (same epoch and start, the record so far), telemetry.csv is
  // appended to; a journal that is missing or ends before the mission's start gives a warning and
  // a fresh start. False (with the reason) if a file cannot be opened or the journal is damaged
  // or another mission's.
  bool open_outputs(std::string& error);

  // The whole mission; returns the exit code (0 completed and checks passed, 1 otherwise).
  int run(GatewayComms& comms);

 private:
  bool resume_from(const JournalContent& journal, std::string& error);
  EndReason record_mission();
  void drain();
  void flush_journal();
  void publish(std::uint8_t mission_state);
  // The running mission's command again, same epoch (once a second): a vessel or plant that
  // joined late and missed the transient-local copy still gets its mission within a second.
  void republish_running();
  void print_status() const;
  double seconds_since(Clock::time_point t0) const;
  bool write_outputs(EndReason reason, bool& checks_pass);

  const Scenario& scenario_;
  RunSettings settings_;
  GatewayComms* comms_ = nullptr;
  const std::atomic<bool>& stop_requested_;
  Clock::time_point gateway_start_;
  std::optional<Clock::time_point> mission_start_;
  std::optional<Clock::time_point> mission_end_;
  std::uint32_t epoch_ = 0;
  int vessel_count_;

  MissionRecorder recorder_;
  TelemetryLog telemetry_;
  StartupTracker startup_;
  std::vector<std::optional<NavRecord>> nav_;  // newest NavState per vessel
  std::uint64_t nav_samples_ = 0;
  std::ofstream telemetry_csv_;

  JournalWriter journal_;
  bool rejoined_ = false;       // this gateway resumed a mission from the journal
  std::uint64_t rejoins_ = 0;   // rejoins of this mission, this one included

  std::vector<VesselTruth> truth_batch_;
  std::vector<TelemetryRecord> telemetry_batch_;
  std::vector<NavRecord> nav_batch_;
};

const char* end_reason_name(EndReason reason);

}  // namespace flotilla::gateway

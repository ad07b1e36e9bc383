// One mission, start to end: publish the waiting mission, wait for the fleet, start it, record it,
// stop it, write the outputs. Owns the time line; the DDS side is GatewayComms, the recording is
// gateway/recording, the mission is the gateway's slice of the scenario (GatewayConfig).
// Single-threaded: only the stop flag and GatewayComms::wake() cross threads.
//   mission_runner.cpp     the time line (run, wait for the fleet, record, stop)
//   mission_runner_io.cpp  telemetry.csv, the journal and the rejoin, taking the samples
//   mission_outputs.cpp    trajectory.csv, metrics.json, modes.csv at the end
//   mission_status.cpp     the status line (stdout) and the status channel (--status-out)
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/results/run_recorder.hpp"
#include "gateway/app/gateway_config.hpp"
#include "gateway/app/nmea_output.hpp"
#include "gateway/app/status_channel.hpp"
#include "gateway/comms/gateway_comms.hpp"
#include "gateway/nmea/shore_feed.hpp"
#include "gateway/view/view_server.hpp"
#include "gateway/recording/mission_journal.hpp"
#include "gateway/recording/mission_recorder.hpp"
#include "gateway/recording/startup_tracker.hpp"
#include "gateway/recording/status_report.hpp"
#include "gateway/recording/telemetry_log.hpp"
#include "gateway/recording/truth_gap_filler.hpp"

namespace flotilla::gateway {

struct RunSettings {
  std::string transport_name;  // the transport in use (fleet.network namespaces: udp)
  std::string out_dir;
  std::vector<std::string> overrides;
  std::string journal_path;  // empty: no journal
  bool rejoin = false;       // resume the mission of journal_path (mission_journal.hpp)
  std::string status_path;   // --status-out: JSON lines (status_report.hpp); empty: none
  // --mcap: the MCAP recording of every sample (gateway/comms/mcap_recorder.hpp); empty: none.
  // A rejoining gateway records into the first free PATH-2.mcap, PATH-3.mcap, ... instead.
  std::string mcap_path;
  bool nmea = false;  // --nmea: NMEA 0183 and AIS to chart plotters (the scenario's shore:)
  int view_port = -1;  // --view-port: the live web view on 127.0.0.1:PORT (0: a free port); -1: none
  std::string view_case;  // --view-case: the campaign case the view names
};

enum class EndReason { kCompleted, kInterrupted, kStartupTimeout, kMissionTimeout, kStalled, kOutputError };

class MissionRunner {
  using Clock = std::chrono::steady_clock;

 public:
  // `config` must outlive the runner.
  MissionRunner(const GatewayConfig& config, const RunSettings& settings, const std::atomic<bool>& stop_requested,
                Clock::time_point gateway_start);

  // Opens DIR/telemetry.csv, the journal and the status channel (its first line: "starting").
  // With `rejoin`, replays the journal first: the mission it started is resumed (same epoch and
  // start, the record so far), telemetry.csv and the status channel are appended to; a journal
  // that is missing or ends before the mission's start gives a warning and a fresh start. False
  // (with the reason) if a file cannot be opened or the journal is damaged or another mission's.
  bool open_outputs(std::string& error);
  // Rejoins of this mission so far, this gateway's included (0: it started the mission).
  std::uint64_t rejoins() const { return rejoins_; }

  // The whole mission; returns the exit code (0 completed and checks passed, 1 otherwise).
  int run(GatewayComms& comms);

  // The status channel's last line (state "done") with the exit code; call once, as the gateway
  // ends. `end` names what ended a gateway whose mission never ran (empty: the mission's end).
  void report_done(int exit_code, const std::string& end = {});

 private:
  // mission_runner.cpp
  EndReason wait_for_fleet();
  void start_mission();
  EndReason record_mission();
  void stop_mission(EndReason reason);
  void publish(std::uint8_t mission_state);
  // The running mission's command again, same epoch (once a second): a vessel or plant that
  // joined late and missed the transient-local copy still gets its mission within a second.
  void republish_running();
  double seconds_since(Clock::time_point t0) const;
  // mission_runner_io.cpp
  bool open_fresh(const std::string& telemetry_path, const JournalMission& mission, std::string& error);
  bool resume_from(const JournalContent& journal, std::string& error);
  void drain();
  void record_truth(const VesselTruth& t);  // into the record and the journal
  void fill_gap(double now_s);              // a rejoin's missed ticks (truth_gap_filler.hpp)
  void journal_start();  // the mission's start (epoch, gateway and mission start instants), flushed
  void flush_journal();
  // mission_shore_outputs.cpp
  bool open_shore_outputs(std::string& error);  // --mcap, --nmea
  bool open_recording(std::string& error);
  bool close_recording();  // unhooked from the comms, summary written, counts logged
  void start_chart_plotters();  // at the mission's start or rejoin: UTC of mission time 0
  void feed_chart_plotters();   // the truth batch's sentences, sent
  void close_live_outputs();    // the view's last state; the view's and NMEA's counts logged
  void emit_view(bool now = false);  // a state into view.jsonl and to the view's clients, at 5 Hz (or now)
  // mission_outputs.cpp
  bool write_outputs(EndReason reason, bool& checks_pass);
  std::vector<Metric> fleet_metrics(double sim_s, double wall_s) const;
  std::vector<std::pair<std::string, std::string>> run_info(EndReason reason) const;
  void log_summary(EndReason reason, double sim_s, double wall_s, const std::vector<CheckResult>& checks,
                   bool checks_pass) const;
  // mission_status.cpp
  void enter(MissionPhase phase);  // a change of the mission's state: one status line
  void print_status();             // the status line on stdout and the channel
  void print_waiting();            // the waiting line on stdout and the channel
  void emit_status();
  StatusReport status_report() const;
  std::vector<int> fleet_modes() const;

  const GatewayConfig& config_;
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

  std::unique_ptr<McapRecorder> mcap_;
  std::unique_ptr<nmea::ShoreFeed> shore_feed_;
  std::unique_ptr<NmeaOutput> nmea_out_;
  std::vector<std::string> sentences_;
  std::ofstream view_log_;                  // DIR/view.jsonl: the view's header and states
  std::unique_ptr<ViewServer> view_server_;
  Clock::time_point next_view_{};
  std::size_t view_transitions_ = 0;        // transitions already in a state

  StatusChannel status_;
  MissionPhase phase_ = MissionPhase::kStarting;
  std::optional<EndReason> end_reason_;

  std::vector<VesselTruth> truth_batch_;
  std::vector<VesselTruth> replay_batch_;
  std::optional<TruthGapFiller> gap_;  // open from a rejoin until the ticks missed are in
  Clock::time_point rejoin_time_;
  std::vector<TelemetryRecord> telemetry_batch_;
  std::vector<NavRecord> nav_batch_;
};

const char* end_reason_name(EndReason reason);

}  // namespace flotilla::gateway

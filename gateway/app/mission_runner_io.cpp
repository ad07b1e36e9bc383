// MissionRunner: telemetry.csv, the journal and the rejoin, and taking the samples (drain).
#include <spdlog/spdlog.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "gateway/app/mission_runner.hpp"

namespace flotilla::gateway {

namespace {

std::int64_t monotonic_ns(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
}
std::chrono::steady_clock::time_point from_monotonic_ns(std::int64_t ns) {
  return std::chrono::steady_clock::time_point(std::chrono::nanoseconds(ns));
}

// Cuts a text file after its last newline (a line torn by the previous gateway's death); false
// with the reason if it cannot. A missing file is fine.
bool cut_torn_line(const std::string& path, std::string& error) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return true;
  std::ifstream file(path, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  if (!file.eof() && file.fail()) {
    error = path + ": cannot read";
    return false;
  }
  const std::size_t keep = text.rfind('\n') == std::string::npos ? 0 : text.rfind('\n') + 1;
  if (keep == text.size()) return true;
  std::filesystem::resize_file(path, keep, ec);
  if (ec) error = path + ": cannot cut its torn last line: " + ec.message();
  return !ec;
}

}  // namespace

bool MissionRunner::open_outputs(std::string& error) {
  const std::string path = settings_.out_dir + "/telemetry.csv";
  const JournalMission mission{vessel_count_, recorder_.schedule().final_seq, config_.control_rate_hz};
  // A rejoining gateway continues the channel of the gateway it replaces.
  if (!settings_.status_path.empty() && !status_.open(settings_.status_path, settings_.rejoin, error)) return false;
  bool resumed = false;
  if (settings_.rejoin) {
    JournalContent journal;
    std::string why;
    const JournalRead read = read_journal(settings_.journal_path, mission, journal, why);
    if (read == JournalRead::kBad) {
      error = why;
      return false;
    }
    if (read == JournalRead::kOk && journal.start) {
      if (!cut_torn_line(path, error) || !resume_from(journal, error)) return false;
      telemetry_csv_.open(path, std::ios::app);
      if (!telemetry_csv_) {
        error = path + ": cannot open for appending";
        return false;
      }
      resumed = true;
    } else {
      spdlog::warn("--rejoin: {} {}; starting the mission afresh", settings_.journal_path,
                   read == JournalRead::kMissing ? "does not exist" : "ends before the mission started");
    }
  }
  if (!resumed && !open_fresh(path, mission, error)) return false;
  if (!open_shore_outputs(error)) return false;
  emit_status();  // "starting"
  return true;
}


bool MissionRunner::open_fresh(const std::string& telemetry_path, const JournalMission& mission, std::string& error) {
  telemetry_csv_.open(telemetry_path);
  if (!telemetry_csv_) {
    error = telemetry_path + ": cannot open for writing";
    return false;
  }
  telemetry_csv_ << kTelemetryHeader << '\n';
  return settings_.journal_path.empty() || journal_.create(settings_.journal_path, mission, error);
}

bool MissionRunner::resume_from(const JournalContent& journal, std::string& error) {
  if (!journal_.reopen(settings_.journal_path, journal.valid_bytes, error)) return false;
  for (const VesselTruth& t : journal.truth) {
    startup_.note_truth(t);
    recorder_.add_truth(t);
  }
  recorder_.process();
  for (const TelemetryRecord& r : journal.telemetry) {
    if (telemetry_.add(r)) startup_.note_telemetry(r);
  }
  epoch_ = journal.start->epoch;
  gateway_start_ = from_monotonic_ns(journal.start->gateway_start_ns);
  mission_start_ = from_monotonic_ns(journal.start->mission_start_ns);
  rejoins_ = journal.rejoins_ns.size() + 1;
  rejoined_ = true;
  rejoin_time_ = Clock::now();
  const auto last_complete = recorder_.assembler().last_complete_seq();
  gap_.emplace(vessel_count_, last_complete ? *last_complete + 1 : 0);
  journal_.add_rejoin(monotonic_ns(Clock::now()));
  flush_journal();
  const FleetSnapshot& last = recorder_.latest();
  spdlog::info(
      "rejoining the mission of epoch {} from {}: {} truth samples (record up to t = {:.2f} s), {} telemetry samples"
      "{}; mission started {:.2f} s ago",
      epoch_, settings_.journal_path, journal.truth.size(), last.valid ? last.t_s : 0.0, journal.telemetry.size(),
      journal.damaged_bytes > 0 ? ", " + std::to_string(journal.damaged_bytes) + " torn bytes at its end dropped" : "",
      seconds_since(*mission_start_));
  return true;
}

void MissionRunner::journal_start() {
  journal_.add_start(JournalStart{epoch_, monotonic_ns(gateway_start_), monotonic_ns(*mission_start_)});
  flush_journal();
}

void MissionRunner::drain() {
  const double now_s = seconds_since(gateway_start_);
  truth_batch_.clear();
  comms_->take_truth(truth_batch_);
  feed_chart_plotters();
  for (const VesselTruth& t : truth_batch_) {
    if (gap_ && gap_->on_live(t, now_s) == TruthGapFiller::Live::kHeld) continue;
    record_truth(t);
  }
  fill_gap(now_s);
  telemetry_batch_.clear();
  comms_->take_telemetry(telemetry_batch_);
  for (const TelemetryRecord& r : telemetry_batch_) {
    if (!telemetry_.add(r)) continue;
    startup_.note_telemetry(r);
    telemetry_csv_ << telemetry_csv_row(r);
    journal_.add(r);
  }
  if (!telemetry_batch_.empty()) telemetry_csv_.flush();  // whole lines on disk, should this gateway be lost
  nav_batch_.clear();
  comms_->take_nav(nav_batch_);
  for (const NavRecord& n : nav_batch_) {
    if (n.vessel_id < 1 || n.vessel_id > vessel_count_) continue;
    ++nav_samples_;
    nav_[static_cast<std::size_t>(n.vessel_id - 1)] = n;
  }
  recorder_.process();
  flush_journal();
  emit_view();
}

void MissionRunner::record_truth(const VesselTruth& t) {
  startup_.note_truth(t);
  recorder_.add_truth(t);
  journal_.add(t);
}

void MissionRunner::fill_gap(double now_s) {
  replay_batch_.clear();
  comms_->take_truth_replay(replay_batch_);  // taken even with no gap, so that it does not keep waking the wait
  if (!gap_) return;
  for (const VesselTruth& t : replay_batch_) {
    if (gap_->on_replayed(t, now_s)) record_truth(t);
  }
  if (const auto request = gap_->request_due(now_s, comms_->replay_server_matched())) {
    comms_->request_truth_replay(request->id, request->first_seq, request->last_seq);
    spdlog::info("asked the plant for the ticks missed, {}..{} (request {}; {})", request->first_seq, request->last_seq,
                 request->id, comms_->replay_reader_losses());
  }
  if (gap_->open()) return;
  const std::vector<VesselTruth> held = gap_->release_held();
  for (const VesselTruth& t : held) record_truth(t);
  const std::string range = gap_->last_seq() ? fmt::format("ticks {}..{}", gap_->first_seq(), *gap_->last_seq())
                                             : std::string("no tick");
  if (gap_->gave_up()) {
    spdlog::warn("gave up on the ticks missed ({}): {} samples filled, {} missing, after {} requests; {} live samples "
                 "held meanwhile; {}", range, gap_->samples_filled(), gap_->samples_missing(), gap_->requests_sent(),
                 held.size(), comms_->replay_reader_losses());
  } else {
    spdlog::info("caught up: {} missed, {} samples filled after {} requests, {:.2f} s after the rejoin; {} live "
                 "samples held meanwhile", range, gap_->samples_filled(), gap_->requests_sent(),
                 seconds_since(rejoin_time_), held.size());
  }
  gap_.reset();
}

void MissionRunner::flush_journal() {
  std::string error;
  if (journal_.is_open() && !journal_.flush(error)) {
    spdlog::error("{}; the journal is closed (a gateway restarted now could not rejoin)", error);
    journal_.close();
  }
}

}  // namespace flotilla::gateway

// MissionRunner: the shore side's outputs for people and other tools: the web view's states
// (view.jsonl, and --view-port's server), the MCAP recording (--mcap) and the NMEA 0183 and AIS
// sentences for chart plotters (--nmea).
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <filesystem>

#include "gateway/app/mission_runner.hpp"
#include "gateway/view/view_state.hpp"

namespace flotilla::gateway {
namespace {
constexpr auto kViewPeriod = std::chrono::milliseconds(200);  // the view's states: 5 Hz, wall time
}  // namespace

bool MissionRunner::open_shore_outputs(std::string& error) {
  if (!settings_.mcap_path.empty() && !open_recording(error)) return false;
  const std::string header = view_header_json(config_, settings_.view_case);
  const std::string view_path = settings_.out_dir + "/view.jsonl";
  view_log_.open(view_path, settings_.rejoin ? std::ios::app : std::ios::trunc);
  if (!view_log_) {
    error = view_path + ": cannot open for writing";
    return false;
  }
  view_log_ << header << '\n';
  if (settings_.view_port >= 0) {
    view_server_ = ViewServer::start(static_cast<std::uint16_t>(settings_.view_port), header, error);
    if (!view_server_) return false;
    spdlog::info("view: http://127.0.0.1:{}/", view_server_->port());
  }
  if (!settings_.nmea) return true;
  if (!config_.shore.has_origin) {
    error = "--nmea needs shore.geodetic_origin (latitude_deg, longitude_deg) in " + config_.scenario_file;
    return false;
  }
  nmea_out_ = std::make_unique<NmeaOutput>();
  if (!nmea_out_->open(config_.shore.nmea.udp_port, config_.shore.nmea.tcp_port, error)) return false;
  shore_feed_ = std::make_unique<nmea::ShoreFeed>(config_.shore, config_.control_rate_hz);
  return true;
}

bool MissionRunner::open_recording(std::string& error) {
  std::string path = settings_.mcap_path;
  if (settings_.rejoin) {  // the lost gateway's recording stays as it is: PATH-2.mcap, PATH-3.mcap, ...
    const std::filesystem::path p(settings_.mcap_path);
    std::error_code ec;
    for (int k = 2; std::filesystem::exists(path, ec); ++k) {
      path = (p.parent_path() / (p.stem().string() + "-" + std::to_string(k) + p.extension().string())).string();
    }
  }
  mcap_ = McapRecorder::open(path, error);
  if (!mcap_) error = "--mcap: " + error;
  return mcap_ != nullptr;
}

bool MissionRunner::close_recording() {
  if (!mcap_) return true;
  comms_->set_recorder(nullptr);
  std::string error;
  if (!mcap_->close(error)) {
    spdlog::error("mcap: {}", error);
    return false;
  }
  if (mcap_->failures() > 0) spdlog::warn("mcap: {} samples could not be recorded", mcap_->failures());
  spdlog::info("mcap: wrote {}: {}", mcap_->path(), mcap_->counts_text());
  return mcap_->failures() == 0;
}

// UTC of mission time 0: now less the mission's age, on a whole second (so that the own ship's
// 1 Hz sentences fall on whole seconds). In lockstep the sentences' UTC runs at the simulation's pace.
void MissionRunner::start_chart_plotters() {
  if (!shore_feed_) return;
  const double now_s = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  const double utc0_s = std::floor(now_s - seconds_since(*mission_start_));
  shore_feed_->set_utc_at_mission_start(utc0_s);
  const std::string tcp = config_.shore.nmea.tcp_port == 0 ? std::string()
                          : " and TCP 127.0.0.1:" + std::to_string(config_.shore.nmea.tcp_port);
  spdlog::info("nmea: UDP 127.0.0.1:{}{}; own ship vessel {}; mission time 0 is unix time {:.0f} ({})",
               config_.shore.nmea.udp_port, tcp, config_.shore.nmea.own_ship, utc0_s,
               nmea::iso_utc(nmea::utc_of(utc0_s)));
}

// The live truth just taken, while the mission runs (a rejoin's replayed ticks are history).
void MissionRunner::feed_chart_plotters() {
  if (!shore_feed_ || phase_ != MissionPhase::kRunning) return;
  sentences_.clear();
  for (const VesselTruth& t : truth_batch_) shore_feed_->on_truth(t, sentences_);
  nmea_out_->send(sentences_);
}

void MissionRunner::emit_view(bool now) {
  if (!now && Clock::now() < next_view_) return;
  next_view_ = Clock::now() + kViewPeriod;
  ViewInputs in;
  in.wall_s = seconds_since(gateway_start_);
  in.phase = mission_phase_name(phase_);
  in.recorder = &recorder_;
  in.telemetry = &telemetry_;
  in.transitions_from = view_transitions_;
  view_transitions_ = telemetry_.transitions().size();
  std::string line = view_state_json(in);
  view_log_ << line << '\n';
  view_log_.flush();  // whole lines on disk, for `tools/flotilla view` after a crash too
  if (view_server_) view_server_->publish(std::move(line));
}

void MissionRunner::close_live_outputs() {
  emit_view(true);  // the end's state
  if (view_server_) {
    spdlog::info("view: {} pages served, {} WebSocket clients", view_server_->pages_served(),
                 view_server_->clients_seen());
  }
  if (!shore_feed_) return;
  spdlog::info("nmea: sent {}: {} datagrams, {} failed; {} TCP clients", shore_feed_->counts_text(),
               nmea_out_->datagrams_sent(), nmea_out_->send_failures(), nmea_out_->tcp_clients_seen());
}

}  // namespace flotilla::gateway

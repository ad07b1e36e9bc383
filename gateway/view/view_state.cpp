#include "gateway/view/view_state.hpp"

#include <nlohmann/json.hpp>

#include <cmath>

namespace flotilla::gateway {
namespace {

using nlohmann::json;

json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json vessel_json(const TrajectoryRow& row, const std::optional<TelemetryRecord>& tm) {
  json v = {{"id", row.vessel},
            {"x", number(row.eta.x())},
            {"y", number(row.eta.y())},
            {"psi", number(row.eta.z())},
            {"x_d", number(row.eta_d.x())},
            {"y_d", number(row.eta_d.y())},
            {"psi_d", number(row.eta_d.z())},
            {"u", number(row.nu.x())},
            {"v", number(row.nu.y())},
            {"r", number(row.nu.z())},
            {"tau", {number(row.tau_n.x()), number(row.tau_n.y()), number(row.tau_n.z())}},
            {"error_m", number((row.eta.head<2>() - row.eta_d.head<2>()).norm())}};
  if (!tm) {
    v["mode"] = nullptr;
    return v;
  }
  json neighbours = json::array();
  for (std::size_t k = 0; k < tm->neighbour_count && k < tm->neighbour_ids.size(); ++k) neighbours.push_back(tm->neighbour_ids[k]);
  v.update({{"mode", mode_name(tm->mode)},
            {"reasons", tm->mode_reasons},
            {"neighbours", neighbours},
            {"heard", tm->neighbour_count},
            {"obstacles", tm->obstacle_count},
            {"theta_hat_norm", number(tm->theta_hat_norm)},
            {"wakeup_us", number(tm->wakeup_latency_max_us)},
            {"compute_mean_us", number(tm->compute_mean_us)},
            {"compute_max_us", number(tm->compute_max_us)},
            {"saturated", tm->saturated_steps}});
  return v;
}

}  // namespace

std::string view_header_json(const GatewayConfig& config, const std::string& case_name) {
  json vessels = json::array();
  json offsets = json::array();
  for (int i = 0; i < config.vessel_count; ++i) {
    const VesselIdentity& id = config.shore.identities.at(static_cast<std::size_t>(i));
    vessels.push_back({{"id", i + 1}, {"mmsi", id.mmsi}, {"name", id.name}});
    const Vector2 l = config.formation.offset(i + 1, 0.0);
    offsets.push_back({l.x(), l.y()});
  }
  json faults = json::array();
  for (const FaultWindow& f : config.fault_windows) {
    faults.push_back({{"kind", f.kind}, {"start_s", f.start_s}, {"end_s", f.end_s}, {"target", f.target}});
  }
  const json origin = config.shore.has_origin ? json{{"latitude_deg", config.shore.origin.latitude_deg},
                                                     {"longitude_deg", config.shore.origin.longitude_deg}}
                                              : json(nullptr);
  return json{{"type", "header"},
              {"scenario", config.scenario_name},
              {"file", config.scenario_file},
              {"case", case_name},
              {"duration_s", config.duration_s},
              {"control_rate_hz", config.control_rate_hz},
              {"clock", config.lockstep ? "lockstep" : "realtime"},
              {"vessels", vessels},
              {"offsets_m", offsets},
              {"origin", origin},
              {"faults", faults}}
      .dump();
}

std::string view_state_json(const ViewInputs& in) {
  const FleetSnapshot& fleet = in.recorder->latest();
  json vessels = json::array();
  for (const TrajectoryRow& row : in.recorder->latest_rows()) vessels.push_back(vessel_json(row, in.telemetry->latest(row.vessel)));
  json transitions = json::array();
  const std::vector<ModeLogEntry>& log = in.telemetry->transitions();
  for (std::size_t k = in.transitions_from; k < log.size(); ++k) {
    const ModeLogEntry& e = log[k];
    transitions.push_back({{"t_s", e.transition.stamp_s},
                           {"vessel", e.vessel},
                           {"from", mode_name(e.transition.from_mode)},
                           {"to", mode_name(e.transition.to_mode)},
                           {"reason", e.transition.reason}});
  }
  return json{{"type", "state"},
              {"wall_s", in.wall_s},
              {"phase", in.phase},
              {"t_s", fleet.valid ? json(fleet.t_s) : json(nullptr)},
              {"min_distance_m", fleet.valid ? number(fleet.min_distance_m) : json(nullptr)},
              {"max_pos_error_m", fleet.valid ? number(fleet.max_pos_error_m) : json(nullptr)},
              {"rejected_total", in.telemetry->rejected_total()},
              {"vessels", vessels},
              {"transitions", transitions}}
      .dump();
}

}  // namespace flotilla::gateway

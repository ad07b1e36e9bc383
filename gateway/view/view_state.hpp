// What the web view shows (gateway/README.md, Live web view), as JSON lines built with nlohmann
// (pure: no DDS, no logging). The header once, then a state a few times a second; the page
// draws from these alone, live (over a WebSocket) or from a finished run's view.jsonl.
//   header: {"type":"header","scenario","file","case","duration_s","control_rate_hz","clock","vessels":[{id,mmsi,name}],
//            "origin":{latitude_deg,longitude_deg}|null,"faults":[{kind,start_s,end_s,target}],"offsets_m":[[x,y],...]}
//   state:  {"type":"state","wall_s","phase","t_s"|null,"min_distance_m","max_pos_error_m","rejected_total",
//            "vessels":[{id,x,y,psi,x_d,y_d,psi_d,u,v,r,tau:[3],error_m,mode,reasons,neighbours:[ids],
//                        heard,obstacles,theta_hat_norm,wakeup_us,compute_mean_us,compute_max_us,saturated}],
//            "transitions":[{t_s,vessel,from,to,reason}] (those new since the previous state)}
// Numbers that are not finite are written as null.
#pragma once

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "gateway/app/gateway_config.hpp"
#include "gateway/recording/mission_recorder.hpp"
#include "gateway/recording/telemetry_log.hpp"

namespace flotilla::gateway {

std::string view_header_json(const GatewayConfig& config, const std::string& case_name);

struct ViewInputs {
  double wall_s = 0.0;  // since the gateway started
  const char* phase = "waiting";
  const MissionRecorder* recorder = nullptr;
  const TelemetryLog* telemetry = nullptr;
  std::size_t transitions_from = 0;  // telemetry->transitions() from here on are new
};

std::string view_state_json(const ViewInputs& in);

// A history of states kept for new clients: past `max`, every second state is dropped (the first
// kept), so a long run keeps its whole span at half the resolution, then a quarter, and so on.
template <typename State>
void thin_history(std::vector<State>& history, std::size_t max) {
  if (history.size() <= max) return;
  std::size_t kept = 0;
  for (std::size_t k = 0; k < history.size(); k += 2) history[kept++] = std::move(history[k]);
  history.resize(kept);
}

}  // namespace flotilla::gateway

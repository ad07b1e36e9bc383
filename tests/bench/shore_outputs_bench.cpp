// The shore side's outputs for people and tools, per call, on the paper's scenario and on
// configs/fleet64.yaml: the web view's state JSON (5 a second), the NMEA/AIS sentences of one
// tick of every vessel (a report tick: AIS of each vessel, the own ship's GPS), and, as the
// baseline in the same run, the gateway's own record step for that tick (MissionRecorder::process).
#include <benchmark/benchmark.h>

#include <string>
#include <variant>
#include <vector>

#include "common/config/gateway_slice.hpp"
#include "common/config/scenario_loader.hpp"
#include "gateway/nmea/shore_feed.hpp"
#include "gateway/view/view_state.hpp"

namespace flotilla::gateway {
namespace {

GatewayConfig config_of(const char* file) {
  const auto loaded = load_scenario(std::string(FLOTILLA_SOURCE_DIR) + "/configs/" + file, {});
  GatewayConfig config = gateway_config(std::get<Scenario>(loaded), ClockMode::kRealtime);
  config.shore.has_origin = true;
  return config;
}

VesselTruth truth(std::int32_t id, std::uint64_t seq) {
  VesselTruth t;
  t.vessel_id = id;
  t.seq = seq;
  t.stamp_s = static_cast<double>(seq) * 0.01;
  t.eta << id, 2.0 * id, 0.3;
  t.nu << 1.0, 0.1, 0.01;
  return t;
}

// Ticks 0 and 1 of every vessel recorded, and one Telemetry each: a state has all it shows.
struct Fleet {
  explicit Fleet(const char* file) : config(config_of(file)), recorder(config), telemetry(config.vessel_count) {
    for (std::uint64_t seq : {0u, 1u}) {
      for (std::int32_t id = 1; id <= config.vessel_count; ++id) recorder.add_truth(truth(id, seq));
    }
    recorder.process();
    for (std::int32_t id = 1; id <= config.vessel_count; ++id) {
      TelemetryRecord r;
      r.vessel_id = id;
      r.mode = 1;
      r.neighbour_count = 3;
      telemetry.add(r);
    }
  }
  GatewayConfig config;
  MissionRecorder recorder;
  TelemetryLog telemetry;
};

void BM_ViewState(benchmark::State& state, const char* file) {
  Fleet fleet(file);
  ViewInputs in;
  in.recorder = &fleet.recorder;
  in.telemetry = &fleet.telemetry;
  for (auto _ : state) benchmark::DoNotOptimize(view_state_json(in));
}

void BM_NmeaReportTick(benchmark::State& state, const char* file) {
  const GatewayConfig config = config_of(file);
  nmea::ShoreFeed feed(config.shore, config.control_rate_hz);
  std::vector<std::string> out;
  std::uint64_t seq = 0;
  for (auto _ : state) {
    out.clear();
    for (std::int32_t id = 1; id <= config.vessel_count; ++id) feed.on_truth(truth(id, seq), out);
    seq += 200;  // every call a reporting tick (AIS every 2 s, GPS every 1 s)
    benchmark::DoNotOptimize(out.data());
  }
}

void BM_RecordTick(benchmark::State& state, const char* file) {  // the baseline: the gateway's own work
  GatewayConfig config = config_of(file);
  config.duration_s = 1e5;  // no final tick within the iterations (below), so every tick is recorded
  MissionRecorder recorder(config);
  std::uint64_t seq = 0;
  for (auto _ : state) {
    for (std::int32_t id = 1; id <= config.vessel_count; ++id) recorder.add_truth(truth(id, seq));
    benchmark::DoNotOptimize(recorder.process());
    ++seq;
  }
}

BENCHMARK_CAPTURE(BM_RecordTick, paper, "paper.yaml")->Iterations(200000);
BENCHMARK_CAPTURE(BM_ViewState, paper, "paper.yaml");
BENCHMARK_CAPTURE(BM_NmeaReportTick, paper, "paper.yaml");
BENCHMARK_CAPTURE(BM_RecordTick, fleet64, "fleet64.yaml")->Iterations(20000);
BENCHMARK_CAPTURE(BM_ViewState, fleet64, "fleet64.yaml");
BENCHMARK_CAPTURE(BM_NmeaReportTick, fleet64, "fleet64.yaml");

}  // namespace
}  // namespace flotilla::gateway

BENCHMARK_MAIN();

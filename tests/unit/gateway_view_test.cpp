// gateway/view: the view's JSON (view_state.hpp) from the paper's scenario, one complete tick and
// one Telemetry: the header's vessels, identities, origin and faults; the state's positions,
// desired positions, modes, neighbours heard and new transitions; a non-finite number as null.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <variant>

#include "common/config/gateway_slice.hpp"
#include "common/config/scenario_loader.hpp"
#include "gateway/view/view_state.hpp"

namespace {

using namespace flotilla;
using namespace flotilla::gateway;
using nlohmann::json;

Scenario paper_with_a_partition() {
  auto loaded = load_scenario(std::string(FLOTILLA_SOURCE_DIR) + "/configs/paper.yaml",
                              {"faults=[{kind: partition, start_s: 6, end_s: 9, isolate: vessel_2}]"});
  return std::get<Scenario>(loaded);
}

TEST(ViewState, TheHeaderNamesTheFleetItsOriginAndItsFaults) {
  const GatewayConfig config = gateway_config(paper_with_a_partition(), ClockMode::kRealtime);
  const json h = json::parse(view_header_json(config, "partition_case"));
  EXPECT_EQ(h["type"], "header");
  EXPECT_EQ(h["case"], "partition_case");
  ASSERT_EQ(h["vessels"].size(), 4u);
  EXPECT_EQ(h["vessels"][1]["mmsi"], 257999002u);
  EXPECT_EQ(h["vessels"][1]["name"], "CS2 BRAVO");
  EXPECT_DOUBLE_EQ(h["origin"]["latitude_deg"].get<double>(), 63.44);
  ASSERT_EQ(h["faults"].size(), 1u);
  EXPECT_EQ(h["faults"][0]["kind"], "partition");
  EXPECT_DOUBLE_EQ(h["faults"][0]["end_s"].get<double>(), 9.0);
  EXPECT_EQ(h["faults"][0]["target"], "6 links");
}

TEST(ViewState, TheStateHoldsTheNewestCompleteTickAndTelemetry) {
  const GatewayConfig config = gateway_config(paper_with_a_partition(), ClockMode::kRealtime);
  MissionRecorder recorder(config);
  TelemetryLog telemetry(4);
  for (std::uint64_t seq : {0u, 1u}) {  // tick 0 is complete once every vessel has moved on to tick 1
    for (std::int32_t id = 1; id <= 4; ++id) {
      VesselTruth t;
      t.vessel_id = id;
      t.seq = seq;
      t.eta << id, -id, 0.1;
      if (id == 3) t.nu.x() = std::numeric_limits<double>::quiet_NaN();
      recorder.add_truth(t);
    }
  }
  recorder.process();
  TelemetryRecord r;
  r.vessel_id = 1;
  r.mode = 2;  // degraded
  r.mode_reasons = 4;
  r.neighbour_count = 2;
  r.neighbour_ids[0] = 3;
  r.neighbour_ids[1] = 4;
  r.transition_count = 1;
  r.recent_transition_count = 1;
  r.recent_transitions[0] = {6.05, 1, 2, 4};
  telemetry.add(r);
  ViewInputs in;
  in.phase = "running";
  in.recorder = &recorder;
  in.telemetry = &telemetry;
  const json s = json::parse(view_state_json(in));
  EXPECT_EQ(s["type"], "state");
  EXPECT_DOUBLE_EQ(s["t_s"].get<double>(), 0.0);
  ASSERT_EQ(s["vessels"].size(), 4u);
  EXPECT_DOUBLE_EQ(s["vessels"][1]["x"].get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(s["vessels"][1]["y"].get<double>(), -2.0);
  EXPECT_DOUBLE_EQ(s["vessels"][0]["x_d"].get<double>(), 3.0);  // the reference at 0 plus the offset (3, 2)
  EXPECT_TRUE(s["vessels"][2]["u"].is_null());
  EXPECT_EQ(s["vessels"][0]["mode"], "degraded");
  EXPECT_EQ(s["vessels"][0]["neighbours"], json::array({3, 4}));
  EXPECT_TRUE(s["vessels"][1]["mode"].is_null());  // no Telemetry yet
  ASSERT_EQ(s["transitions"].size(), 1u);
  EXPECT_EQ(s["transitions"][0]["to"], "degraded");
  in.transitions_from = 1;  // already sent
  EXPECT_TRUE(json::parse(view_state_json(in))["transitions"].empty());
}

TEST(ViewState, ALongHistoryIsThinnedToHalfItsResolutionKeepingItsSpan) {
  std::vector<int> history;
  for (int k = 0; k < 10; ++k) {
    history.push_back(k);
    thin_history(history, 6);
  }
  // 0..6 was thinned to 0, 2, 4, 6; then 7, 8, 9 came: 0, 2, 4, 6, 7, 8, 9 thinned again
  EXPECT_EQ(history, (std::vector<int>{0, 4, 7, 9}));
  std::vector<int> short_one{1, 2, 3};
  thin_history(short_one, 6);
  EXPECT_EQ(short_one, (std::vector<int>{1, 2, 3}));
}

}  // namespace

// Tests of the gateway's FormationCommand (gateway/comms/formation_command): the scenario's
// mission in the wire type. No participant is made.
#include <gtest/gtest.h>

#include <string>
#include <variant>

#include "common/config/gateway_slice.hpp"
#include "common/config/scenario_loader.hpp"
#include "gateway/comms/formation_command.hpp"

namespace flotilla::gateway {
namespace {

Scenario load_paper(const std::vector<std::string>& overrides = {}) {
  auto loaded = load_scenario(std::string(FLOTILLA_SOURCE_DIR) + "/configs/paper.yaml", overrides);
  if (const auto* error = std::get_if<ConfigError>(&loaded)) ADD_FAILURE() << error->message;
  return std::get<Scenario>(loaded);
}

// The gateway's slice of the scenario (what the gateway builds its command from).
GatewayConfig slice(const Scenario& s) { return gateway_config(s, ClockMode::kRealtime); }

TEST(FormationCommand, CarriesTheScenariosMission) {
  // GIVEN the paper's scenario; WHEN it becomes the waiting command of epoch 1
  const Scenario s = load_paper();
  const msg::FormationCommand c = make_formation_command(slice(s), 1, msg::kMissionWaiting);
  // THEN vessel count, duration, reference and the one phase of offsets are on it
  EXPECT_EQ(c.epoch(), 1u);
  EXPECT_EQ(c.mission_state(), msg::kMissionWaiting);
  EXPECT_EQ(c.vessel_count(), 4);
  EXPECT_DOUBLE_EQ(c.duration_s(), 120.0);
  EXPECT_EQ(c.reference_kind(), 0);
  EXPECT_DOUBLE_EQ(c.reference_speed_mps(), s.reference.speed_mps);
  EXPECT_DOUBLE_EQ(c.reference_amplitude_m(), 10.0);
  EXPECT_DOUBLE_EQ(c.reference_angular_frequency_radps(), 0.1);
  EXPECT_EQ(c.phase_count(), 1);
  EXPECT_DOUBLE_EQ(c.phases()[0].effective_from_s(), 0.0);
  EXPECT_DOUBLE_EQ(c.phases()[0].offsets_m()[0][0], 3.0);
  EXPECT_DOUBLE_EQ(c.phases()[0].offsets_m()[0][1], 2.0);
  EXPECT_DOUBLE_EQ(c.phases()[0].offsets_m()[3][0], -1.0);
  EXPECT_DOUBLE_EQ(c.phases()[0].offsets_m()[3][1], 2.0);
  // AND unused vessel and phase slots are zero
  EXPECT_DOUBLE_EQ(c.phases()[0].offsets_m()[4][0], 0.0);
  EXPECT_DOUBLE_EQ(c.phases()[1].effective_from_s(), 0.0);
  EXPECT_DOUBLE_EQ(c.phases()[1].offsets_m()[0][0], 0.0);
}

TEST(FormationCommand, ReferenceKindsAndStates) {
  EXPECT_EQ(reference_kind_code(ReferenceKind::kSinusoid), 0);
  EXPECT_EQ(reference_kind_code(ReferenceKind::kStraightLine), 1);
  EXPECT_EQ(reference_kind_code(ReferenceKind::kCircle), 2);
  Scenario s = load_paper();
  s.reference.kind = ReferenceKind::kCircle;
  s.reference.radius_m = 25.0;
  s.reference.origin_m = Vector2(1.0, -2.0);
  const msg::FormationCommand c = make_formation_command(slice(s), 3, msg::kMissionStopped);
  EXPECT_EQ(c.epoch(), 3u);
  EXPECT_EQ(c.mission_state(), msg::kMissionStopped);
  EXPECT_EQ(c.reference_kind(), 2);
  EXPECT_DOUBLE_EQ(c.reference_radius_m(), 25.0);
  EXPECT_DOUBLE_EQ(c.reference_origin_m()[0], 1.0);
  EXPECT_DOUBLE_EQ(c.reference_origin_m()[1], -2.0);
}

TEST(FormationCommand, CarriesScheduledFormationChanges) {
  // GIVEN a schedule with a second phase from t = 60 s (set directly on the struct)
  Scenario s = load_paper();
  s.formation.phase_count = 2;
  s.formation.phases[1].effective_from_s = 60.0;
  s.formation.phases[1].offsets_m[2] = Vector2(-5.0, 4.0);
  const msg::FormationCommand c = make_formation_command(slice(s), 2, msg::kMissionRunning);
  EXPECT_EQ(c.phase_count(), 2);
  EXPECT_DOUBLE_EQ(c.phases()[1].effective_from_s(), 60.0);
  EXPECT_DOUBLE_EQ(c.phases()[1].offsets_m()[2][0], -5.0);
  EXPECT_DOUBLE_EQ(c.phases()[1].offsets_m()[2][1], 4.0);
}

}  // namespace
}  // namespace flotilla::gateway

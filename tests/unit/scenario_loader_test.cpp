// Tests of load_scenario(): the paper's scenario file loads to the values of control-law.md
// section 4, and every kind of bad file or override is refused with one line that names the file,
// the dotted key and what is allowed.
#include "common/config/scenario_loader.hpp"

#include <gtest/gtest.h>
#include <stdlib.h>  // mkdtemp

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "firmware/control/neighbour_table.hpp"

namespace flotilla {
namespace {

const std::string kPaperPath = std::string(FLOTILLA_SOURCE_DIR) + "/configs/paper.yaml";

std::string read_text(const std::string& path) {
  std::ifstream file(path);
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

// `text` with its single occurrence of `from` replaced by `to`.
std::string replace_once(const std::string& text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "not in paper.yaml: " << from;
  EXPECT_EQ(text.find(from, at + 1), std::string::npos) << "more than once in paper.yaml: " << from;
  if (at == std::string::npos) return text;
  return text.substr(0, at) + to + text.substr(at + from.size());
}

// Each test gets a fresh directory of real scenario files, removed afterwards.
class ScenarioFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (std::filesystem::temp_directory_path() / "flotilla_config_test_XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
    paper_ = read_text(kPaperPath);
    ASSERT_FALSE(paper_.empty()) << kPaperPath;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // Writes `text` as a scenario file (its path in path_) and loads it.
  std::variant<Scenario, ConfigError> load_text(const std::string& text,
                                                const std::vector<std::string>& overrides = {}) {
    path_ = (dir_ / ("scenario_" + std::to_string(++files_) + ".yaml")).string();
    std::ofstream(path_) << text;
    return load_scenario(path_, overrides);
  }

  // The paper's file with `from` replaced by `to`, loaded.
  std::variant<Scenario, ConfigError> load_variant(const std::string& from, const std::string& to,
                                                   const std::vector<std::string>& overrides = {}) {
    return load_text(replace_once(paper_, from, to), overrides);
  }

  // The error message of a load that must fail ("" and a test failure if it loaded).
  static std::string error_of(const std::variant<Scenario, ConfigError>& loaded) {
    const auto* error = std::get_if<ConfigError>(&loaded);
    EXPECT_NE(error, nullptr) << "the scenario loaded, but it should have been refused";
    return error != nullptr ? error->message : std::string();
  }

  // The message names the file and holds every fragment, on a single line.
  void expect_message(const std::string& message, const std::vector<std::string>& fragments) const {
    EXPECT_EQ(message.rfind(path_ + ":", 0), 0u) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    for (const std::string& fragment : fragments) {
      EXPECT_NE(message.find(fragment), std::string::npos) << "missing '" << fragment << "' in: " << message;
    }
  }

  std::filesystem::path dir_;
  std::string paper_;
  std::string path_;
  int files_ = 0;
};

// ---------------------------------------------------------------------------------------------
// The paper's scenario.

TEST(PaperScenario, LoadsTheValuesOfSectionIV) {
  // GIVEN configs/paper.yaml
  // WHEN it is loaded without overrides
  const auto loaded = load_scenario(kPaperPath);

  // THEN it loads, with the paper's scenario
  ASSERT_TRUE(std::holds_alternative<Scenario>(loaded)) << std::get<ConfigError>(loaded).message;
  const Scenario& s = std::get<Scenario>(loaded);
  EXPECT_EQ(s.source_path, kPaperPath);
  EXPECT_EQ(s.name, "paper-section-iv");
  EXPECT_EQ(s.duration_s, 120.0);
  EXPECT_EQ(s.sample_period_s, 0.5);

  // the vessel model is CyberShip II, the defaults of VesselParameters
  const VesselParameters d;
  const VesselParameters& p = s.vessel_model;
  for (const auto& [loaded_value, default_value] : std::vector<std::pair<double, double>>{
           {p.mass_kg, d.mass_kg},   {p.yaw_inertia_kgm2, d.yaw_inertia_kgm2},
           {p.x_g_m, d.x_g_m},       {p.x_udot, d.x_udot},
           {p.y_vdot, d.y_vdot},     {p.y_rdot, d.y_rdot},
           {p.n_vdot, d.n_vdot},     {p.n_rdot, d.n_rdot},
           {p.x_u, d.x_u},           {p.x_absu_u, d.x_absu_u},
           {p.x_uuu, d.x_uuu},       {p.y_v, d.y_v},
           {p.y_absv_v, d.y_absv_v}, {p.y_absr_v, d.y_absr_v},
           {p.y_r, d.y_r},           {p.y_absv_r, d.y_absv_r},
           {p.y_absr_r, d.y_absr_r}, {p.n_v, d.n_v},
           {p.n_absv_v, d.n_absv_v}, {p.n_absr_v, d.n_absr_v},
           {p.n_r, d.n_r},           {p.n_absv_r, d.n_absv_r},
           {p.n_absr_r, d.n_absr_r}}) {
    EXPECT_EQ(loaded_value, default_value);
  }
  EXPECT_EQ(parameter_vector(p), parameter_vector(d));

  // the disturbance f_x = 4 + 1.5 sin(0.2 t) N
  ASSERT_EQ(s.disturbance.term_count, 1);
  EXPECT_EQ(s.disturbance.earth_force_x_terms[0].bias_n, 4.0);
  EXPECT_EQ(s.disturbance.earth_force_x_terms[0].amplitude_n, 1.5);
  EXPECT_EQ(s.disturbance.earth_force_x_terms[0].frequency_radps, 0.2);

  // the reference p_od = [0.1 sqrt(2) t, 10 sin(0.1 t)]
  EXPECT_EQ(s.reference.kind, ReferenceKind::kSinusoid);
  EXPECT_EQ(s.reference.origin_m, Vector2(0.0, 0.0));
  EXPECT_NEAR(s.reference.speed_mps, 0.1 * std::sqrt(2.0), 1e-16);
  EXPECT_EQ(s.reference.amplitude_m, 10.0);
  EXPECT_EQ(s.reference.angular_frequency_radps, 0.1);

  // four vessels, ids 1..4, the parallelogram's offsets, at rest with heading 0
  const std::vector<Vector2> offsets = {{3, 2}, {1, -2}, {-3, -2}, {-1, 2}};
  const std::vector<Vector2> starts = {{1, 1}, {2, -3}, {-2, -4}, {-3, 1}};
  ASSERT_EQ(s.vessels.size(), 4u);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(s.vessels[k].id, static_cast<std::int32_t>(k + 1));
    EXPECT_EQ(s.vessels[k].offset_m, offsets[k]);
    EXPECT_EQ(s.vessels[k].initial_pose, Pose(starts[k].x(), starts[k].y(), 0.0));
    EXPECT_EQ(s.vessels[k].initial_velocity, BodyVelocity::Zero());
  }

  // the paper's gains and the [A] choices of the robust term, Theta_hat(0) = 0
  const ControllerConfig& c = s.controller;
  EXPECT_EQ(c.gains.k1_per_s, Vector3::Constant(25.0));
  EXPECT_EQ(c.gains.w_n_s_per_m, Vector3::Constant(50.0));
  EXPECT_EQ(c.gains.k_sigma_n, Vector3::Constant(0.5));
  EXPECT_EQ(c.gains.gamma, ParameterVector::Constant(10.0));
  EXPECT_EQ(c.gains.delta_per_s, 1.0);
  EXPECT_EQ(c.sigma_form, SigmaForm::kBody);
  EXPECT_EQ(c.potential.kind, PotentialKind::kGlobal);
  EXPECT_FALSE(c.potential.include_heading);
  EXPECT_TRUE(c.robust.enabled);
  EXPECT_EQ(c.robust.epsilon_w, 1.0);
  EXPECT_EQ(c.robust.alpha_per_s, 0.01);
  EXPECT_TRUE(c.robust.cap_enabled);
  EXPECT_EQ(c.robust.gain_cap, 1000.0);
  EXPECT_EQ(c.robust.chi_n, Vector3(5.5, 5.5, 0.0));
  EXPECT_EQ(c.limits.max_speed_mps, 200.0);
  EXPECT_EQ(c.limits.max_yaw_rate_radps, 100.0);
  EXPECT_EQ(c.limits.max_abs_position_m, 1e6);
  EXPECT_EQ(c.limits.min_separation_m, 0.001);
  EXPECT_EQ(s.theta_hat_initial, ParameterVector::Zero());

  // the continuous law is unbounded; the firmware runs the same law bounded, at 100 Hz
  EXPECT_EQ(c.virtual_control, VirtualControl::kUnbounded);
  EXPECT_EQ(s.firmware.control_rate_hz, 100.0);
  EXPECT_EQ(s.firmware.controller.virtual_control, VirtualControl::kBounded);
  EXPECT_EQ(s.firmware.controller.virtual_speed_limit, Vector3::Constant(0.5));
  EXPECT_EQ(s.firmware.controller.gains.k1_per_s, c.gains.k1_per_s);
  EXPECT_EQ(s.firmware.controller.gains.gamma, c.gains.gamma);
  EXPECT_EQ(s.plant.step_hz, 1000.0);

  // the acceptance bounds, in file order
  ASSERT_EQ(s.continuous_checks.size(), 8u);
  EXPECT_EQ(s.continuous_checks[0].metric, "min_pairwise_distance_m");
  EXPECT_EQ(s.continuous_checks[0].min, 3.5);
  EXPECT_FALSE(s.continuous_checks[0].max.has_value());
  EXPECT_EQ(s.continuous_checks[1].metric, "max_pos_error_after_10s_m");
  EXPECT_EQ(s.continuous_checks[1].max, 0.10);
  EXPECT_EQ(s.continuous_checks[6].metric, "final_distances_from_vessel1_m");
  EXPECT_EQ(s.continuous_checks[6].target, (std::vector<double>{4.472, 7.211, 4.0}));
  EXPECT_EQ(s.continuous_checks[6].tolerance, 0.05);
  EXPECT_EQ(s.continuous_checks[7].metric, "lyapunov_max_increase_relative");
  EXPECT_EQ(s.continuous_checks[7].max, 1e-6);
  ASSERT_EQ(s.sampled_checks.size(), 2u);
  EXPECT_EQ(s.sampled_checks[1].metric, "max_pos_error_after_30s_m");
  EXPECT_EQ(s.sampled_checks[1].max, 0.02);
}

// ---------------------------------------------------------------------------------------------
// Valid variants and overrides.

TEST_F(ScenarioFileTest, OverrideSetsTheControlRate) {
  // GIVEN the paper's file
  // WHEN it is loaded with firmware.control_rate_hz=50 and new gains for K1
  const auto loaded = load_variant("name: paper-section-iv", "name: paper-section-iv",
                                   {"firmware.control_rate_hz=50", "controller.k1_per_s=[5, 5, 5]"});

  // THEN the firmware runs at 50 Hz, and both laws use K1 = 5
  ASSERT_TRUE(std::holds_alternative<Scenario>(loaded)) << std::get<ConfigError>(loaded).message;
  const Scenario& s = std::get<Scenario>(loaded);
  EXPECT_EQ(s.firmware.control_rate_hz, 50.0);
  EXPECT_EQ(s.controller.gains.k1_per_s, Vector3::Constant(5.0));
  EXPECT_EQ(s.firmware.controller.gains.k1_per_s, Vector3::Constant(5.0));
  EXPECT_EQ(s.plant.step_hz, 1000.0);
}

TEST_F(ScenarioFileTest, OverrideAddsAKeyTheFileLacks) {
  // GIVEN the paper's file, whose vessels start at rest
  // WHEN an override gives vessel 2 an initial surge speed and the last override of a key wins
  const auto loaded =
      load_variant("name: paper-section-iv", "name: paper-section-iv",
                   {"vessels[1].initial_velocity_body={surge_mps: 0.3, sway_mps: 0, yaw_rate_radps: 0}",
                    "vessels[1].initial_velocity_body.surge_mps=0.2", "duration_s=60"});

  // THEN vessel 2 starts at 0.2 m/s and the others at rest
  ASSERT_TRUE(std::holds_alternative<Scenario>(loaded)) << std::get<ConfigError>(loaded).message;
  const Scenario& s = std::get<Scenario>(loaded);
  EXPECT_EQ(s.vessels[1].initial_velocity, BodyVelocity(0.2, 0.0, 0.0));
  EXPECT_EQ(s.vessels[0].initial_velocity, BodyVelocity::Zero());
  EXPECT_EQ(s.duration_s, 60.0);
}

TEST_F(ScenarioFileTest, OptionalFormsLoad) {
  // GIVEN the paper's file with a list for gamma, the local potential, a circle and Theta_hat(0) = Theta
  std::string text = replace_once(
      paper_, "gamma: 10.0", "gamma: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19]");
  text = replace_once(text, "kind: global ", "sensing_radius_m: 4.0\n    kind: local ");
  text = replace_once(text, "theta_hat_initial: zero", "theta_hat_initial: model");
  text = replace_once(
      text,
      "  kind: sinusoid\n  origin_m: [0.0, 0.0]\n  speed_mps: 0.1414213562373095   # 0.1 sqrt(2)\n"
      "  amplitude_m: 10.0\n",
      "  kind: circle\n  origin_m: [5.0, -5.0]\n  radius_m: 20.0\n");
  text = replace_once(text, "angular_frequency_radps: 0.1", "angular_frequency_radps: -0.05");

  // WHEN it is loaded
  const auto loaded = load_text(text);

  // THEN each form gives its value
  ASSERT_TRUE(std::holds_alternative<Scenario>(loaded)) << std::get<ConfigError>(loaded).message;
  const Scenario& s = std::get<Scenario>(loaded);
  for (int k = 0; k < kParameterCount; ++k) EXPECT_EQ(s.controller.gains.gamma(k), k + 1.0);
  EXPECT_EQ(s.controller.potential.kind, PotentialKind::kLocal);
  EXPECT_EQ(s.controller.potential.sensing_radius_m, 4.0);
  EXPECT_EQ(s.theta_hat_initial, parameter_vector(VesselParameters{}));
  EXPECT_EQ(s.reference.kind, ReferenceKind::kCircle);
  EXPECT_EQ(s.reference.origin_m, Vector2(5.0, -5.0));
  EXPECT_EQ(s.reference.radius_m, 20.0);
  EXPECT_EQ(s.reference.angular_frequency_radps, -0.05);
}

// ---------------------------------------------------------------------------------------------
// Bad files: the paper's file with one edit.

struct BadEdit {
  const char* name;
  std::string from;
  std::string to;
  std::vector<std::string> expected;  // fragments of the message besides the file name
};

std::ostream& operator<<(std::ostream& out, const BadEdit& edit) { return out << edit.name; }

class BadScenarioFile : public ScenarioFileTest, public ::testing::WithParamInterface<BadEdit> {};

TEST_P(BadScenarioFile, IsRefusedNamingFileKeyAndAllowedValues) {
  // GIVEN the paper's file with one bad edit
  const BadEdit& edit = GetParam();

  // WHEN it is loaded
  const std::string message = error_of(load_variant(edit.from, edit.to));

  // THEN one line names the file, the key, what was wrong and what is allowed
  expect_message(message, edit.expected);
}

const BadEdit kBadEdits[] = {
    {"UnknownKey",
     "  mass_kg: 23.8\n",
     "  mass_kg: 23.8\n  mass_kgs: 23.8\n",
     {"vessel_model.mass_kgs: unknown key", "allowed: mass_kg, yaw_inertia_kg_m2, x_g_m,"}},
    {"UnknownTopLevelKey",
     "duration_s: 120.0\n",
     "duration_s: 120.0\nduration: 120.0\n",
     {": duration: unknown key", "allowed: name, duration_s, output,"}},
    {"DuplicateKey",
     "duration_s: 120.0\n",
     "duration_s: 120.0\nduration_s: 60.0\n",
     {": duration_s: the key appears twice", "allowed: each key once"}},
    {"MissingKey",
     "  delta_per_s: 1.0\n",
     "",
     {"controller.delta_per_s: missing required key", "allowed: a number in (0, 10000]"}},
    {"MissingSection",
     "plant:\n"
     "  step_hz: 1000.0\n"
     "  actuator_watchdog_ms: 200.0       # a vessel silent this long gets zero thrust\n"
     "  realtime: {lock_memory: true, fifo_priority: 70, comms_fifo_priority: 60, cpu: -1, prefault_stack_kib: 256}  # loop; DDS threads\n"
     "  # CyberShip II's thrusters: about twice the largest |tau| of the formed run (7.8 N surge, 9.6 N\n"
     "  # sway, 2.4 N m yaw for t >= 10 s), 10-15 N above the 4-5.5 N disturbance. enabled: false gives\n"
     "  # unbounded actuators (the paper's assumption; the continuous reproduction always has them).\n"
     "  actuators:\n"
     "    enabled: true\n"
     "    max_abs: [20.0, 20.0, 5.0]      # surge N, sway N, yaw N m\n"
     "    max_rate_per_s: [0.0, 0.0, 0.0] # N/s, N/s, N m/s; 0: no rate limit\n"
     "  state_bounds:                     # a vessel that would leave these (or go non-finite) is lost, held, reported\n"
     "    max_speed_mps: 10.0\n"
     "    max_yaw_rate_radps: 10.0\n"
     "    max_abs_position_m: 1.0e5\n"
     "  # sensor_noise: {seed: 1, position_std_m: 0.0, heading_std_rad: 0.0, velocity_std_mps: 0.0, yaw_rate_std_radps: 0.0}\n",
     "",
     {": plant: missing required key", "allowed: a map with keys step_hz, actuator_watchdog_ms, sensor_noise, realtime, actuators, state_bounds"}},
    {"StringForNumber",
     "duration_s: 120.0",
     "duration_s: soon",
     {": duration_s: found 'soon', not a number", "allowed: a number in (0, 86400]"}},
    {"QuotedNumber",
     "control_rate_hz: 100.0",
     "control_rate_hz: \"100.0\"",
     {"firmware.control_rate_hz: found the quoted string '100.0'", "allowed: a number in [1, 2000]"}},
    {"ListOfWrongLength",
     "k1_per_s: [25.0, 25.0, 25.0]",
     "k1_per_s: [25.0, 25.0]",
     {"controller.k1_per_s: found a list of 2 items", "allowed: a list of 3 numbers, each in (0, 10000]"}},
    {"MapForList",
     "chi_n: [5.5, 5.5, 0.0]",
     "chi_n: {x: 5.5}",
     {"controller.robust_term.chi_n: found a map", "allowed: a list of 3 numbers, each in [0, 1e6]"}},
    {"GammaListOfWrongLength",
     "gamma: 10.0",
     "gamma: [10.0, 10.0]",
     {"controller.gamma: found a list of 2 items", "allowed: a list of 19 numbers, each in (0, 10000]"}},
    {"ZeroGain",
     "k1_per_s: [25.0, 25.0, 25.0]",
     "k1_per_s: [25.0, 0.0, 25.0]",
     {"controller.k1_per_s[1]: 0 is out of range", "allowed: (0, 10000]"}},
    {"GainTooLarge",
     "w_n_s_per_m: [50.0, 50.0, 50.0]",
     "w_n_s_per_m: [50.0, 50.0, 2.0e4]",
     {"controller.w_n_s_per_m[2]: 20000 is out of range", "allowed: (0, 10000]"}},
    {"NegativeMass",
     "mass_kg: 23.8",
     "mass_kg: -23.8",
     {"vessel_model.mass_kg: -23.8 is out of range", "allowed: (0, 1e8]"}},
    {"MassMatrixNotPositiveDefinite",
     "x_udot_kg: -2.0",
     "x_udot_kg: 30.0",
     {": vessel_model: the mass matrix is not positive definite (m11 = -6.2,",
      "allowed: mass_kg - x_udot_kg > 0"}},
    {"NotANumber",
     "epsilon_w: 1.0",
     "epsilon_w: .nan",
     {"controller.robust_term.epsilon_w: found the non-finite number '.nan'",
      "allowed: a number in (0, 1e6]"}},
    {"Infinity",
     "duration_s: 120.0",
     "duration_s: .inf",
     {": duration_s: found the non-finite number", "(0, 86400]"}},
    {"NegativeChi",
     "chi_n: [5.5, 5.5, 0.0]",
     "chi_n: [5.5, -5.5, 0.0]",
     {"controller.robust_term.chi_n[1]: -5.5 is out of range", "allowed: [0, 1e6]"}},
    {"UnknownChoice",
     "sigma_form: body",
     "sigma_form: bodyframe",
     {"controller.sigma_form: found 'bodyframe'", "allowed: one of body, faithful"}},
    {"ActuatorLimitOutOfRange",
     "    max_abs: [20.0, 20.0, 5.0]      # surge N, sway N, yaw N m\n",
     "    max_abs: [20.0, -1.0, 5.0]\n",
     {"plant.actuators.max_abs[1]: -1 is out of range", "allowed: (0, 1e6]"}},
    {"UnboundedActuatorsWithLimits",
     "    enabled: true\n    max_abs: [20.0, 20.0, 5.0]",
     "    enabled: false\n    max_abs: [20.0, 20.0, 5.0]",
     {"plant.actuators.max_abs: not used with enabled false (unbounded actuators)", "allowed: enabled"}},
    {"ReentryDurationsInverted",
     "    max_duration_s: 20.0\n",
     "    max_duration_s: 0.5\n",
     {"firmware.reentry.max_duration_s: 0.5 s is shorter than min_duration_s 1", "allowed: [min_duration_s, 600]"}},
    {"ProjectionRadiusOutOfRange",
     "    theta_hat_max_norm: 120.0",
     "    theta_hat_max_norm: -5.0",
     {"firmware.adaptation.theta_hat_max_norm: -5 is out of range", "allowed: [0, 1e6]"}},
    {"RecoveryTimeOutOfRange",
     "  nav_recovery_ms: 500.0 ",
     "  nav_recovery_ms: 20000 ",
     {"fleet.nav_recovery_ms: 20000 is out of range", "allowed: [0, 10000]"}},
    {"NotABoolean",
     "    enabled: true\n    epsilon_w",
     "    enabled: yes\n    epsilon_w",
     {"controller.robust_term.enabled: found 'yes'", "allowed: true or false"}},
    {"DuplicateOffset",
     "{offset_m: [1.0, -2.0]",
     "{offset_m: [3.0, 2.0]",
     {"vessels[1].offset_m: [3, 2] is the same offset as vessels[0]",
      "allowed: every offset more than 1e-9 m from the others"}},
    {"DuplicateStartPoint",
     "initial_position_m: [-2.0, -4.0]",
     "initial_position_m: [1.0, 1.0]",
     {"vessels[2].initial_position_m: [1, 1] is the same initial position as vessels[0]",
      "more than 1e-9 m"}},
    {"ShortMmsi",
     "mmsi: 257999002",
     "mmsi: 25799900",
     {"vessels[1].mmsi: 25799900 is out of range", "allowed: a whole number of 9 digits, in [100000000, 999999999]"}},
    {"RepeatedMmsi",
     "mmsi: 257999003",
     "mmsi: 257999001",
     {"vessels[2].mmsi: found the MMSI of vessel 1 again", "allowed: an MMSI per vessel"}},
    {"AisNameInLowerCase",
     "name: CS2 BRAVO",
     "name: cs2 bravo",
     {"vessels[1].name: found 'cs2 bravo'", "allowed: 1 to 20 characters of AIS's six-bit text"}},
    {"OwnShipNotAVessel",
     "own_ship: 1 ",
     "own_ship: 5 ",
     {"shore.nmea.own_ship: 5 is out of range", "allowed: a vessel id, a whole number in [1, 4]"}},
    {"NmeaPortOutOfRange",
     "udp_port: 10110",
     "udp_port: 70000",
     {"shore.nmea.udp_port: 70000 is out of range", "allowed: a whole number in [1, 65535]"}},
    {"UnknownVesselKey",
     "initial_heading_rad: 0.0, mmsi: 257999002",
     "initial_heading_deg: 0.0, mmsi: 257999002",
     {"vessels[1].initial_heading_deg: unknown key",
      "allowed: offset_m, initial_position_m, initial_heading_rad, initial_velocity_body, mmsi, name"}},
    {"HeadingOutOfRange",
     "initial_position_m: [-3.0, 1.0], initial_heading_rad: 0.0",
     "initial_position_m: [-3.0, 1.0], initial_heading_rad: 90.0",
     {"vessels[3].initial_heading_rad: 90 is out of range", "[-6.28"}},
    {"InitialSpeedOutOfRange",
     "initial_position_m: [1.0, 1.0], initial_heading_rad: 0.0,",
     "initial_position_m: [1.0, 1.0], initial_heading_rad: 0.0,\n     initial_velocity_body: {surge_mps: "
     "500, sway_mps: 0, yaw_rate_radps: 0},",
     {"vessels[0].initial_velocity_body.surge_mps: 500 is out of range", "allowed: [-100, 100]"}},
    {"VirtualSpeedLimitZero",
     "    x_mps: 0.5\n",
     "    x_mps: 0.0\n",
     {"firmware.virtual_speed_limit.x_mps: 0 is out of range", "allowed: (0, 100]"}},
    {"RateTooHigh",
     "control_rate_hz: 100.0",
     "control_rate_hz: 5000.0",
     {"firmware.control_rate_hz: 5000 is out of range", "allowed: [1, 2000]"}},
    {"StepNotAMultipleOfTheRate",
     "control_rate_hz: 100.0",
     "control_rate_hz: 30.0",
     {"plant.step_hz: 1000 is not a whole multiple of firmware.control_rate_hz 30",
      "allowed: k * 30 for a whole k >= 1"}},
    {"StepTooSlow",
     "step_hz: 1000.0",
     "step_hz: 50.0",
     {"plant.step_hz: 50 is out of range", "allowed: [100, 1e5]"}},
    {"SamplePeriodLongerThanTheRun",
     "sample_period_s: 0.5",
     "sample_period_s: 200",
     {"output.sample_period_s: 200 is out of range", "allowed: (0, 120]"}},
    {"KeyOfAnotherReferenceKind",
     "  amplitude_m: 10.0\n",
     "  amplitude_m: 10.0\n  course_rad: 0.5\n",
     {"reference.course_rad: not used with kind sinusoid",
      "allowed: kind, origin_m, speed_mps, amplitude_m, angular_frequency_radps"}},
    {"UnknownReferenceKind",
     "kind: sinusoid",
     "kind: spiral",
     {"reference.kind: found 'spiral'", "allowed: one of sinusoid, straight_line, circle"}},
    {"TooManyDisturbanceTerms",
     "    - {bias_n: 4.0, amplitude_n: 1.5, frequency_radps: 0.2}\n",
     "    - {bias_n: 1.0, amplitude_n: 0.0, frequency_radps: 0.0}\n    - {bias_n: 1.0, amplitude_n: 0.0, "
     "frequency_radps: 0.0}\n"
     "    - {bias_n: 1.0, amplitude_n: 0.0, frequency_radps: 0.0}\n    - {bias_n: 1.0, amplitude_n: 0.0, "
     "frequency_radps: 0.0}\n"
     "    - {bias_n: 1.0, amplitude_n: 0.0, frequency_radps: 0.0}\n",
     {"disturbance.earth_force_x_terms: found a list of 5 items", "allowed: a list of 0 to 4 maps"}},
    {"SensingRadiusBeyondTheFormation",
     "kind: global ",
     "sensing_radius_m: 5.0\n    kind: local ",
     {"controller.potential.sensing_radius_m: 5 is greater than the smallest offset distance 4 m (vessels[1] "
      "and vessels[2])",
      "allowed: (0, 4]"}},
    {"SensingRadiusWithGlobalPotential",
     "kind: global ",
     "sensing_radius_m: 3.0\n    kind: global ",
     {"controller.potential.sensing_radius_m: not used with kind global", "allowed: kind, include_heading"}},
    {"LocalPotentialWithoutRadius",
     "kind: global ",
     "kind: local ",
     {"controller.potential.sensing_radius_m: missing required key", "allowed: a number in (0, 10000]"}},
    {"ExponentialGainOverflowsWithoutCap",
     "alpha_per_s: 0.01\n    gain_cap_enabled: true",
     "alpha_per_s: 10.0\n    gain_cap_enabled: false",
     {"controller.robust_term.alpha_per_s: e^(alpha_per_s duration_s) overflows without the gain cap",
      "allowed: alpha_per_s <= 5.83"}},
    {"UnknownMetric",
     "    final_pos_error_m: {max: 0.02}",
     "    final_position_error_m: {max: 0.02}",
     {"checks.continuous.final_position_error_m: unknown key", "allowed: min_pairwise_distance_m,",
      "final_pos_error_m"}},
    {"TargetOnAScalarMetric",
     "final_pos_error_m: {max: 0.02}",
     "final_pos_error_m: {target: [0.0], tolerance: 0.02}",
     {"checks.continuous.final_pos_error_m.target: unknown key", "allowed: min, max"}},
    {"TargetOfWrongLength",
     "target: [4.472, 7.211, 4.000]",
     "target: [4.472, 7.211]",
     {"checks.continuous.final_distances_from_vessel1_m.target: found a list of 2 items",
      "allowed: a list of 3 numbers (vessels 2..4)"}},
    {"CheckWithoutBound",
     "max_pos_error_after_30s_m: {max: 0.02}",
     "max_pos_error_after_30s_m: {}",
     {"checks.sampled.max_pos_error_after_30s_m: no bound given", "allowed: min and/or max"}},
    {"MaxBelowMin",
     "  sampled:\n    min_pairwise_distance_m: {min: 3.5}",
     "  sampled:\n    min_pairwise_distance_m: {min: 3.5, max: 1.0}",
     {"checks.sampled.min_pairwise_distance_m.max: 1 is below min 3.5", "allowed: max >= min"}},
    {"BadName",
     "name: paper-section-iv",
     "name: paper section iv",
     {": name: found 'paper section iv'", "allowed: 1 to 64 characters of letters, digits"}},
    {"NotAMap",
     "output:\n  sample_period_s: 0.5\n",
     "output: 0.5\n",
     {": output: found '0.5'", "allowed: a map with keys sample_period_s"}},
};

INSTANTIATE_TEST_SUITE_P(ScenarioLoader, BadScenarioFile, ::testing::ValuesIn(kBadEdits),
                         [](const ::testing::TestParamInfo<BadEdit>& param_info) {
                           return std::string(param_info.param.name);
                         });

// ---------------------------------------------------------------------------------------------
// Bad files that one edit cannot make.

TEST_F(ScenarioFileTest, SyntaxErrorNamesLineAndColumn) {
  // GIVEN the paper's file with a stray ':' in the line of duration_s
  const std::string text = replace_once(paper_, "duration_s: 120.0\n", "duration_s: 120.0: 60.0\n");
  const std::size_t line =
      1 + static_cast<std::size_t>(std::count(
              text.begin(), text.begin() + static_cast<std::ptrdiff_t>(text.find("duration_s")), '\n'));

  // WHEN it is loaded
  const std::string message = error_of(load_text(text));

  // THEN the message gives file:line:column and says it is a syntax error
  expect_message(message, {path_ + ":" + std::to_string(line) + ":", ": YAML syntax error: "});
}

TEST_F(ScenarioFileTest, EmptyFileIsRefused) {
  // GIVEN an empty file  WHEN it is loaded
  const std::string message = error_of(load_text(""));
  // THEN the top level must be a map of the sections
  expect_message(message,
                 {": (top level): found nothing (null)", "allowed: a map with keys name, duration_s,"});
}

TEST_F(ScenarioFileTest, MoreVesselsThanTheNeighbourTableHoldsAreRefused) {
  // GIVEN the paper's file with kMaxVessels + 1 vessels (the table holds kMaxNeighbours neighbours)
  std::string vessels = "vessels:\n";
  for (int k = 0; k < kMaxNeighbours + 2; ++k) {
    const std::string x = std::to_string(3 * k);
    vessels +=
        "  - {offset_m: [" + x + ", 0.0], initial_position_m: [" + x + ", 5.0], initial_heading_rad: 0.0}\n";
  }
  const std::size_t begin = paper_.find("vessels:\n");
  const std::size_t end = paper_.find("\n\n", begin) + 1;
  ASSERT_NE(begin, std::string::npos);
  const std::string text = paper_.substr(0, begin) + vessels + paper_.substr(end);

  // WHEN it is loaded
  const std::string message = error_of(load_text(text));

  // THEN the vessel count is refused with the allowed count
  expect_message(message, {": vessels: found a list of " + std::to_string(kMaxVessels + 1) + " items",
                           "allowed: a list of 1 to " + std::to_string(kMaxVessels) + " vessels"});
}

TEST_F(ScenarioFileTest, ZeroVesselsAreRefused) {
  // GIVEN the paper's file with an empty vessel list
  const std::size_t begin = paper_.find("vessels:\n");
  const std::size_t end = paper_.find("\n\n", begin) + 1;
  ASSERT_NE(begin, std::string::npos);
  // WHEN it is loaded
  const std::string message =
      error_of(load_text(paper_.substr(0, begin) + "vessels: []\n" + paper_.substr(end)));
  // THEN at least one vessel is required
  expect_message(message, {": vessels: found a list of 0 items",
                           "allowed: a list of 1 to " + std::to_string(kMaxVessels) + " vessels"});
}

TEST_F(ScenarioFileTest, MissingFileIsRefused) {
  // GIVEN a path with no file  WHEN it is loaded
  path_ = (dir_ / "absent.yaml").string();
  const std::string message = error_of(load_scenario(path_));
  // THEN the message names the file and why
  expect_message(message, {"no such file", "allowed: a readable YAML scenario file"});
}

// ---------------------------------------------------------------------------------------------
// Bad overrides: the paper's file is fine, the override is not.

struct BadOverride {
  const char* name;
  std::string override_text;
  std::vector<std::string> expected;
};

std::ostream& operator<<(std::ostream& out, const BadOverride& bad) { return out << bad.name; }

class BadOverrideTest : public ScenarioFileTest, public ::testing::WithParamInterface<BadOverride> {};

TEST_P(BadOverrideTest, IsRefusedQuotingTheOverride) {
  // GIVEN the paper's file and one bad override
  const BadOverride& bad = GetParam();

  // WHEN it is loaded with a good override before the bad one
  const std::string message = error_of(load_variant("name: paper-section-iv", "name: paper-section-iv",
                                                    {"plant.step_hz=2000", bad.override_text}));

  // THEN one line names the file, quotes the override and says what is allowed
  expect_message(message, bad.expected);
  EXPECT_NE(message.find("override '" + bad.override_text + "'"), std::string::npos) << message;
}

const BadOverride kBadOverrides[] = {
    {"NoEquals",
     "firmware.control_rate_hz",
     {": override 'firmware.control_rate_hz': no '=' in it", "allowed: dotted.key=yaml_value"}},
    {"EmptyKey", "=50", {"is not a dotted key", "allowed: dotted.key=yaml_value"}},
    {"EmptySegment",
     "firmware..control_rate_hz=50",
     {"'firmware..control_rate_hz' is not a dotted key", "allowed: dotted.key=yaml_value"}},
    {"BadIndex",
     "vessels[x].offset_m=[0, 0]",
     {"has a bad list index", "allowed: an index of digits counting from 0"}},
    {"NoValue", "firmware.control_rate_hz=", {"no value after '='", "allowed: dotted.key=yaml_value"}},
    {"ValueNotYaml", "controller.k1_per_s=[5, 5", {"the value is not valid YAML", "allowed: a YAML value"}},
    {"UnknownKey",
     "firmware.control_rate=50",
     {"firmware.control_rate (override 'firmware.control_rate=50'): unknown key",
      "allowed: control_rate_hz, virtual_control, virtual_speed_limit"}},
    {"UnknownSection",
     "firmwear.control_rate_hz=50",
     {"firmwear (override 'firmwear.control_rate_hz=50'): unknown key", "allowed: name, duration_s,"}},
    {"OutOfRange",
     "firmware.control_rate_hz=5000",
     {"firmware.control_rate_hz (override 'firmware.control_rate_hz=5000'): 5000 is out of range",
      "allowed: [1, 2000]"}},
    {"WrongType",
     "controller.k1_per_s=fast",
     {"controller.k1_per_s (override 'controller.k1_per_s=fast'): found 'fast'",
      "allowed: a list of 3 numbers"}},
    {"IndexOutOfRange",
     "vessels[7].offset_m=[0, 0]",
     {"vessels is a list of 4 items, it has no element [7]", "allowed: an index in [0, 4)"}},
    {"KeyIntoAList",
     "vessels.offset_m=[0, 0]",
     {"vessels is a list of 4 items, not a map", "allowed: a key that names a map entry"}},
    {"KeyIntoANumber",
     "duration_s.value=3",
     {"duration_s is '120.0', not a map", "allowed: a key that names a map entry"}},
    {"BadNetwork",
     "fleet.network=vlan",
     {"fleet.network (override 'fleet.network=vlan'): found 'vlan'", "allowed: one of loopback, namespaces"}},
    {"BadSensorStaleAction",
     "fleet.sensor_stale_action=coast",
     {"fleet.sensor_stale_action (override 'fleet.sensor_stale_action=coast'): found 'coast'",
      "allowed: one of zero_thrust, hold_last_command"}},
    {"HoldTooLong",
     "fleet.hold_last_command_ms=20000",
     {"fleet.hold_last_command_ms (override 'fleet.hold_last_command_ms=20000'): 20000 is out of range",
      "allowed: [0, 10000]"}},
    {"PredictionTooLong",
     "fleet.neighbour_predict_ms=-1",
     {"fleet.neighbour_predict_ms (override 'fleet.neighbour_predict_ms=-1'): -1 is out of range",
      "allowed: [0, 60000]"}},
    {"ObstacleRadiusZero",
     "fleet.obstacle_radius_m=0",
     {"fleet.obstacle_radius_m (override 'fleet.obstacle_radius_m=0'): 0 is out of range", "allowed: [0.1, 100]"}},
    {"BadNeighbourhood",
     "fleet.neighbourhood=cell",
     {"fleet.neighbourhood (override 'fleet.neighbourhood=cell'): found 'cell'", "allowed: one of sensing, all"}},
    {"NeighbourhoodMarginTooSmall",
     "fleet.neighbourhood_margin_m=0.1",
     {"fleet.neighbourhood_margin_m (override 'fleet.neighbourhood_margin_m=0.1'): 0.1 is out of range",
      "allowed: [0.5, 100]"}},
    {"BadDiscovery",
     "fleet.discovery=multicast",
     {"fleet.discovery (override 'fleet.discovery=multicast'): found 'multicast'", "allowed: one of simple, server"}},
    {"DiscoveryServerWithSecurity",
     "fleet.discovery=server",
     {"fleet.discovery", "server with fleet.security on (Fast DDS 2.9.1's discovery server has no DDS Security)",
      "allowed: simple, or server with fleet.security off, fleet.transport udp or both, fleet.network loopback"}},
    {"VesselsPerHostZero",
     "fleet.vessels_per_host=0",
     {"fleet.vessels_per_host (override 'fleet.vessels_per_host=0'): 0 is out of range", "allowed: [1, 64]"}},
    {"VesselsPerHostFraction",
     "fleet.vessels_per_host=1.5",
     {"fleet.vessels_per_host (override 'fleet.vessels_per_host=1.5'): not a whole number",
      "allowed: a whole number in [1, 64]"}},
    {"VesselsPerHostOnLoopback",
     "fleet.vessels_per_host=2",
     {"fleet.vessels_per_host (override 'fleet.vessels_per_host=2'): hosts are made only with fleet.network namespaces "
      "(the network is loopback)",
      "allowed: 1 with fleet.network loopback; a whole number in [1, 64] with fleet.network namespaces"}},
    {"CommsCpuOutOfRange",
     "firmware.realtime.comms_cpu=-2",
     {"firmware.realtime.comms_cpu (override 'firmware.realtime.comms_cpu=-2'): -2 is out of range", "allowed: [-1, 1023]"}},
    {"ForgetBeforeTimeout",
     "fleet.neighbour_forget_s=0.05",
     {"fleet.neighbour_forget_s (override 'fleet.neighbour_forget_s=0.05'): 0.05 s is shorter than fleet.nav_timeout_ms 100",
      "allowed: [nav_timeout_ms / 1000, 3600]"}},
};

TEST_F(ScenarioFileTest, FailsafeAndSilentNeighbourPoliciesLoadWithTheirDefaults) {
  // GIVEN the paper's file WHEN loaded as is THEN zero thrust, 1 s of prediction, forgotten after 30 s
  const auto loaded_paper = load_variant("name: paper-section-iv", "name: paper-section-iv");
  ASSERT_TRUE(std::holds_alternative<Scenario>(loaded_paper)) << std::get<ConfigError>(loaded_paper).message;
  const Scenario& paper = std::get<Scenario>(loaded_paper);
  EXPECT_EQ(paper.fleet.sensor_stale_action, "zero_thrust");
  EXPECT_EQ(paper.fleet.neighbour_predict_ms, 1000.0);
  EXPECT_EQ(paper.fleet.neighbour_forget_s, 30.0);
  EXPECT_EQ(paper.fleet.network, "loopback");
  EXPECT_EQ(paper.firmware.realtime.comms_cpu, -1);
  EXPECT_TRUE(paper.firmware.realtime.lock_memory);
  EXPECT_FALSE(paper.firmware.realtime.lock_all_pages);  // pages locked as first touched
  EXPECT_FALSE(paper.plant.realtime.lock_all_pages);
  // WHEN overridden THEN the values are taken
  const auto loaded_held = load_variant(
      "name: paper-section-iv", "name: paper-section-iv",
      {"fleet.sensor_stale_action=hold_last_command", "fleet.hold_last_command_ms=300", "fleet.neighbour_predict_ms=0",
       "fleet.neighbour_forget_s=5", "fleet.network=namespaces", "fleet.vessels_per_host=2", "firmware.realtime.comms_cpu=0",
       "firmware.realtime.lock_all_pages=true", "plant.realtime.lock_all_pages=true"});
  ASSERT_TRUE(std::holds_alternative<Scenario>(loaded_held)) << std::get<ConfigError>(loaded_held).message;
  const Scenario& held = std::get<Scenario>(loaded_held);
  EXPECT_EQ(held.fleet.sensor_stale_action, "hold_last_command");
  EXPECT_EQ(held.fleet.hold_last_command_ms, 300.0);
  EXPECT_EQ(held.fleet.neighbour_predict_ms, 0.0);
  EXPECT_EQ(held.fleet.neighbour_forget_s, 5.0);
  EXPECT_EQ(held.fleet.network, "namespaces");
  EXPECT_EQ(held.fleet.vessels_per_host, 2);
  EXPECT_EQ(paper.fleet.vessels_per_host, 1);
  EXPECT_EQ(held.firmware.realtime.comms_cpu, 0);
  EXPECT_TRUE(held.firmware.realtime.lock_all_pages);
  EXPECT_TRUE(held.plant.realtime.lock_all_pages);
}

TEST_F(ScenarioFileTest, DiscoveryServerNeedsSecurityOffUdpAndLoopback) {
  // GIVEN the paper's file WHEN loaded as is THEN simple discovery
  const auto paper = load_variant("name: paper-section-iv", "name: paper-section-iv");
  ASSERT_TRUE(std::holds_alternative<Scenario>(paper)) << std::get<ConfigError>(paper).message;
  EXPECT_EQ(std::get<Scenario>(paper).fleet.discovery, "simple");
  // WHEN the servers are asked for with security off THEN they are taken
  const auto served = load_variant("name: paper-section-iv", "name: paper-section-iv",
                                   {"fleet.security=off", "fleet.discovery=server"});
  ASSERT_TRUE(std::holds_alternative<Scenario>(served)) << std::get<ConfigError>(served).message;
  EXPECT_EQ(std::get<Scenario>(served).fleet.discovery, "server");
  // WHEN with shared memory only, or in network namespaces THEN refused, naming the key and why
  for (const auto& [setting, why] : {std::pair<std::string, std::string>{"fleet.transport=shm", "server with fleet.transport shm"},
                                     {"fleet.network=namespaces", "server with fleet.network namespaces"}}) {
    const auto refused = load_variant("name: paper-section-iv", "name: paper-section-iv",
                                      {"fleet.security=off", setting, "fleet.discovery=server"});
    ASSERT_TRUE(std::holds_alternative<ConfigError>(refused)) << setting;
    const std::string& message = std::get<ConfigError>(refused).message;
    EXPECT_NE(message.find("fleet.discovery"), std::string::npos) << message;
    EXPECT_NE(message.find(why), std::string::npos) << message;
  }
}

INSTANTIATE_TEST_SUITE_P(ScenarioLoader, BadOverrideTest, ::testing::ValuesIn(kBadOverrides),
                         [](const ::testing::TestParamInfo<BadOverride>& param_info) {
                           return std::string(param_info.param.name);
                         });

}  // namespace
}  // namespace flotilla

// Tests of the fleet's water (plant/simulation/fleet_plant), built from the plant's slice of
// configs/paper.yaml (common/config/plant_slice.hpp; tested in plant_slice_test.cpp): time and
// tick arithmetic, RK4 substeps with the command held, the actuator watchdog, and the seeded
// sensor noise.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <variant>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <vector>

#include "common/config/plant_slice.hpp"
#include "common/config/scenario_loader.hpp"
#include "plant/simulation/fleet_plant.hpp"
#include "plant/simulation/plant_checkpoint.hpp"

namespace flotilla {
namespace {

constexpr int kNoiseSamples = 20000;
constexpr double kStdRelativeTolerance = 0.05;  // sample std within 5% of the configured one
constexpr double kMeanStandardErrors = 4.0;     // sample mean within 4 standard errors of zero

const Vector3 kTauA(1.5, -0.5, 0.2);
const Vector3 kTauB(-0.8, 1.0, -0.1);

class FleetPlantTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto loaded = load_scenario(std::string(FLOTILLA_SOURCE_DIR) + "/configs/paper.yaml");
    if (const ConfigError* error = std::get_if<ConfigError>(&loaded)) FAIL() << error->message;
    scenario_ = std::get<Scenario>(loaded);
    config_ = plant_config(scenario_, ClockMode::kRealtime);
  }

  PlantConfig noisy(std::uint32_t seed) const {
    Scenario s = scenario_;
    s.plant.sensor_noise = SensorNoiseSpec{seed, 0.05, 0.01, 0.02, 0.005};
    return plant_config(s, ClockMode::kRealtime);
  }

  // What vessel `index` reaches after `steps` RK4 steps of the plant's length from `from_step`,
  // tau held: the reference the plant must match bit for bit.
  VesselState integrate(VesselState state, long long from_step, long long steps, const Vector3& tau) const {
    const VesselDynamics dynamics(scenario_.vessel_model, scenario_.disturbance);
    const double step_hz = scenario_.plant.step_hz;
    for (long long k = from_step; k < from_step + steps; ++k) {
      state = dynamics.rk4_step(static_cast<double>(k) / step_hz, 1.0 / step_hz, state, tau);
    }
    return state;
  }

  double watchdog_timeout_s() const { return scenario_.plant.actuator_watchdog_ms * 1e-3; }

  Scenario scenario_;
  PlantConfig config_;  // its plant slice
};

void expect_same_state(const VesselState& actual, const VesselState& expected) {
  EXPECT_EQ(actual.eta, expected.eta) << "eta " << actual.eta.transpose() << " vs " << expected.eta.transpose();
  EXPECT_EQ(actual.nu, expected.nu) << "nu " << actual.nu.transpose() << " vs " << expected.nu.transpose();
}

TEST_F(FleetPlantTest, BuildsTheScenariosVesselsAtTheirInitialStates) {
  // GIVEN the paper's scenario WHEN a plant is built
  const FleetPlant plant(config_);
  // THEN it holds the four vessels, in order, at rest where the file puts them, and no command yet
  ASSERT_EQ(plant.vessel_count(), scenario_.vessels.size());
  ASSERT_EQ(plant.vessel_count(), 4u);
  for (std::size_t k = 0; k < plant.vessel_count(); ++k) {
    SCOPED_TRACE(k);
    const PlantVessel& v = plant.vessel(k);
    EXPECT_EQ(v.id, scenario_.vessels[k].id);
    EXPECT_EQ(plant.index_of(v.id), static_cast<int>(k));
    EXPECT_EQ(v.state.eta, scenario_.vessels[k].initial_pose);
    EXPECT_EQ(v.state.nu, scenario_.vessels[k].initial_velocity);
    EXPECT_TRUE(v.applied_tau_n.isZero(0.0));
    EXPECT_EQ(v.commands_received, 0u);
  }
  EXPECT_EQ(plant.vessel(1).state.eta, Pose(2.0, -3.0, 0.0));
  EXPECT_EQ(plant.index_of(99), -1);
  // AND its clock: 1000 Hz / 100 Hz = 10 substeps per tick, 120 s = 12000 ticks
  EXPECT_EQ(plant.substeps_per_tick(), 10);
  EXPECT_EQ(plant.final_tick(), 12000);
  EXPECT_EQ(plant.step_index(), 0);
  EXPECT_EQ(plant.tick(), 0);
  EXPECT_EQ(plant.time_s(), 0.0);
}

TEST_F(FleetPlantTest, TimeIsStepOverStepRateAndTickIsStepOverSubsteps) {
  // GIVEN a plant WHEN it is stepped one fine step at a time
  FleetPlant plant(config_);
  for (long long n = 1; n <= 1234; ++n) {
    plant.step();
    // THEN t = n / step_hz exactly (no accumulated sum) and tick = n / substeps, rounded down
    ASSERT_EQ(plant.step_index(), n);
    ASSERT_EQ(plant.time_s(), static_cast<double>(n) / scenario_.plant.step_hz) << n;
    ASSERT_EQ(plant.tick(), n / 10) << n;
  }
  // WHEN a whole tick is advanced from mid-tick THEN ten more steps are taken
  plant.advance_tick();
  EXPECT_EQ(plant.step_index(), 1244);
  EXPECT_EQ(plant.tick(), 124);
  EXPECT_EQ(plant.time_s(), 1.244);
}

TEST_F(FleetPlantTest, AdvanceTickIsSubstepsOfRk4WithTheCommandHeldBitForBit) {
  // GIVEN vessel index 1 commanded kTauA, the others never commanded
  FleetPlant plant(config_);
  std::array<VesselState, 4> expected;
  for (std::size_t k = 0; k < 4; ++k) expected[k] = plant.vessel(k).state;
  plant.apply_command(1, kTauA, 0.0);

  // WHEN three control ticks are advanced
  for (int tick = 0; tick < 3; ++tick) plant.advance_tick();

  // THEN each vessel is where 30 RK4 steps of 1 ms from t = k / step_hz take it, bit for bit
  for (std::size_t k = 0; k < 4; ++k) {
    SCOPED_TRACE(k);
    expected[k] = integrate(expected[k], 0, 30, k == 1 ? kTauA : Vector3::Zero());
    expect_same_state(plant.vessel(k).state, expected[k]);
  }
  // AND the command mattered: without it vessel index 1 would have drifted elsewhere
  const VesselState initial{scenario_.vessels[1].initial_pose, scenario_.vessels[1].initial_velocity};
  EXPECT_NE(plant.vessel(1).state.nu, integrate(initial, 0, 30, Vector3::Zero()).nu);
}

TEST_F(FleetPlantTest, TheLastCommandIsHeldUntilTheNextOne) {
  // GIVEN vessel index 0 commanded kTauA for one tick, then kTauB
  FleetPlant plant(config_);
  VesselState expected = plant.vessel(0).state;
  plant.apply_command(0, kTauA, 0.00);
  plant.advance_tick();
  plant.apply_command(0, kTauB, 0.01);

  // WHEN two more ticks pass without a command
  plant.advance_tick();
  plant.advance_tick();

  // THEN the first tick used kTauA and both later ticks kTauB (zero-order hold), bit for bit
  expected = integrate(expected, 0, 10, kTauA);
  expected = integrate(expected, 10, 20, kTauB);
  expect_same_state(plant.vessel(0).state, expected);
  EXPECT_EQ(plant.vessel(0).commanded_tau_n, kTauB);
  EXPECT_EQ(plant.vessel(0).applied_tau_n, kTauB);
  EXPECT_EQ(plant.vessel(0).commands_received, 2u);
  EXPECT_EQ(plant.vessel(0).last_command_s, 0.01);
}

TEST_F(FleetPlantTest, TheWatchdogZeroesASilentVesselAndANewCommandClearsIt) {
  // GIVEN the watchdog clock started at 0.25 s and vessel index 0 commanded kTauA then
  FleetPlant plant(config_);
  const double timeout_s = watchdog_timeout_s();
  ASSERT_EQ(timeout_s, 0.2);
  const double reset_s = 0.25;
  ASSERT_EQ((reset_s + timeout_s) - reset_s, timeout_s) << "the boundary below must be exact in doubles";
  plant.reset_watchdog_clock(reset_s);
  plant.apply_command(0, kTauA, reset_s);

  // WHEN the watchdog looks exactly one timeout later THEN nothing trips (the bound is inclusive), not even
  // the vessels that have not sent a command since the clock started
  plant.update_watchdog(reset_s + timeout_s, timeout_s);
  for (std::size_t k = 0; k < plant.vessel_count(); ++k) EXPECT_FALSE(plant.vessel(k).watchdog_tripped) << k;
  EXPECT_EQ(plant.vessel(0).applied_tau_n, kTauA);

  // WHEN it looks a little later
  plant.update_watchdog(reset_s + timeout_s + 1e-6, timeout_s);

  // THEN every vessel tripped: the applied thrust is zero, the last command is remembered
  for (std::size_t k = 0; k < plant.vessel_count(); ++k) {
    EXPECT_TRUE(plant.vessel(k).watchdog_tripped) << k;
    EXPECT_TRUE(plant.vessel(k).applied_tau_n.isZero(0.0)) << k;
  }
  EXPECT_EQ(plant.vessel(0).commanded_tau_n, kTauA);
  // AND the dynamics see zero thrust
  VesselState expected = plant.vessel(0).state;
  plant.advance_tick();
  expect_same_state(plant.vessel(0).state, integrate(expected, 0, 10, Vector3::Zero()));

  // WHEN vessel index 0 sends a new command
  plant.apply_command(0, kTauB, 1.5);

  // THEN its watchdog is cleared and the new thrust applies; the silent vessels stay tripped
  EXPECT_FALSE(plant.vessel(0).watchdog_tripped);
  EXPECT_EQ(plant.vessel(0).applied_tau_n, kTauB);
  EXPECT_TRUE(plant.vessel(1).watchdog_tripped);
  expected = plant.vessel(0).state;
  plant.advance_tick();
  expect_same_state(plant.vessel(0).state, integrate(expected, 10, 10, kTauB));
  // AND it trips again only after another full timeout of silence
  plant.update_watchdog(1.6, timeout_s);
  EXPECT_FALSE(plant.vessel(0).watchdog_tripped);
  plant.update_watchdog(1.8, timeout_s);
  EXPECT_TRUE(plant.vessel(0).watchdog_tripped);
}

// ---- sensor noise -------------------------------------------------------------------------------

TEST_F(FleetPlantTest, WithoutNoiseTheMeasurementIsTheTruthExactly) {
  // GIVEN the paper's scenario (no sensor noise) and vessels moved off their initial states
  ASSERT_FALSE(scenario_.plant.sensor_noise.enabled());
  FleetPlant plant(config_);
  for (std::size_t k = 0; k < plant.vessel_count(); ++k) plant.apply_command(k, kTauA * (1.0 + static_cast<double>(k)), 0.0);
  for (int tick = 0; tick < 5; ++tick) plant.advance_tick();
  // WHEN each vessel is measured THEN the measurement equals the true state bit for bit
  for (std::size_t k = 0; k < plant.vessel_count(); ++k) {
    SCOPED_TRACE(k);
    expect_same_state(plant.measure(k), plant.vessel(k).state);
  }
}

TEST_F(FleetPlantTest, TheSameSeedGivesTheSameMeasurements) {
  // GIVEN two plants with the same noise seed
  FleetPlant first(noisy(7));
  FleetPlant second(noisy(7));
  // WHEN both are measured in the same order THEN they measure the same, and not the truth
  for (int k = 0; k < 100; ++k) {
    const std::size_t index = static_cast<std::size_t>(k % 4);
    const VesselState a = first.measure(index);
    const VesselState b = second.measure(index);
    expect_same_state(a, b);
    EXPECT_NE(a.eta, first.vessel(index).state.eta);
  }
}

TEST_F(FleetPlantTest, DifferentSeedsGiveDifferentMeasurements) {
  // GIVEN two plants with different noise seeds
  FleetPlant first(noisy(7));
  FleetPlant second(noisy(8));
  // WHEN vessel index 0 is measured by both THEN every component differs
  const VesselState a = first.measure(0);
  const VesselState b = second.measure(0);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NE(a.eta(c), b.eta(c)) << c;
    EXPECT_NE(a.nu(c), b.nu(c)) << c;
  }
}

TEST_F(FleetPlantTest, NoiseHasZeroMeanAndTheConfiguredStd) {
  // GIVEN a plant with noise on every channel
  const PlantConfig config = noisy(11);
  const PlantSensorNoise& noise = config.sensor_noise;
  FleetPlant plant(config);
  const VesselState truth = plant.vessel(2).state;
  const std::array<double, 6> configured{noise.position_std_m,   noise.position_std_m,   noise.heading_std_rad,
                                         noise.velocity_std_mps, noise.velocity_std_mps, noise.yaw_rate_std_radps};

  // WHEN 20,000 measurements of the same vessel are taken
  std::array<double, 6> sum{}, sum_sq{};
  for (int n = 0; n < kNoiseSamples; ++n) {
    const VesselState m = plant.measure(2);
    for (int c = 0; c < 3; ++c) {
      const double eta_error = m.eta(c) - truth.eta(c);
      const double nu_error = m.nu(c) - truth.nu(c);
      sum[static_cast<std::size_t>(c)] += eta_error;
      sum_sq[static_cast<std::size_t>(c)] += eta_error * eta_error;
      sum[static_cast<std::size_t>(c + 3)] += nu_error;
      sum_sq[static_cast<std::size_t>(c + 3)] += nu_error * nu_error;
    }
  }

  // THEN each channel's error has mean ~0 and a std within 5% of its setting; the truth is untouched
  for (std::size_t c = 0; c < 6; ++c) {
    SCOPED_TRACE(c);
    const double mean = sum[c] / kNoiseSamples;
    const double std_dev = std::sqrt(sum_sq[c] / kNoiseSamples - mean * mean);
    EXPECT_LT(std::abs(mean), kMeanStandardErrors * configured[c] / std::sqrt(double{kNoiseSamples}));
    EXPECT_NEAR(std_dev / configured[c], 1.0, kStdRelativeTolerance);
  }
  expect_same_state(plant.vessel(2).state, truth);
}

// ---- checkpoint: a restarted plant resumes the water where it was ------------------------------

TEST_F(FleetPlantTest, ARestoredCheckpointContinuesBitForBitAsTheOriginal) {
  // GIVEN a plant run for 37 ticks under commands, checkpointed to a file
  FleetPlant original(config_);
  for (std::size_t i = 0; i < original.vessel_count(); ++i) original.apply_command(i, i % 2 ? kTauA : kTauB, 0.0);
  for (int k = 0; k < 37; ++k) original.advance_tick();
  const std::string path = (std::filesystem::temp_directory_path() / ("flotilla_plant_ckpt_test." + std::to_string(::getpid()) + ".ckpt")).string();
  std::string error;
  ASSERT_TRUE(write_plant_checkpoint(path, original.checkpoint(), error)) << error;

  // WHEN a fresh plant reads it back and both get the same commands for 20 more ticks
  std::vector<std::int32_t> ids;
  for (std::size_t i = 0; i < original.vessel_count(); ++i) ids.push_back(original.vessel(i).id);
  PlantCheckpoint read;
  std::string why;
  ASSERT_EQ(read_plant_checkpoint(path, ids, read, why), PlantCheckpointRead::kOk) << why;
  FleetPlant restarted(config_);
  restarted.restore(read);
  EXPECT_EQ(restarted.step_index(), original.step_index());
  EXPECT_EQ(restarted.tick(), 37);
  for (FleetPlant* p : {&original, &restarted}) {
    for (std::size_t i = 0; i < p->vessel_count(); ++i) p->apply_command(i, kTauA, 1.0);
    for (int k = 0; k < 20; ++k) p->advance_tick();
  }
  // THEN the two agree exactly
  for (std::size_t i = 0; i < original.vessel_count(); ++i) expect_same_state(restarted.vessel(i).state, original.vessel(i).state);
  std::remove(path.c_str());
}

TEST_F(FleetPlantTest, AMissingOrDamagedCheckpointIsRefused) {
  const FleetPlant plant(config_);
  std::vector<std::int32_t> ids;
  for (std::size_t i = 0; i < plant.vessel_count(); ++i) ids.push_back(plant.vessel(i).id);
  const std::string path = (std::filesystem::temp_directory_path() / ("flotilla_plant_ckpt_bad." + std::to_string(::getpid()) + ".ckpt")).string();
  std::remove(path.c_str());
  PlantCheckpoint out;
  std::string why;
  // GIVEN no file THEN missing
  EXPECT_EQ(read_plant_checkpoint(path, ids, out, why), PlantCheckpointRead::kMissing);
  std::string error;
  ASSERT_TRUE(write_plant_checkpoint(path, plant.checkpoint(), error)) << error;
  std::vector<char> bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  const auto write_bytes = [&](const std::vector<char>& b) { std::ofstream(path, std::ios::binary).write(b.data(), static_cast<std::streamsize>(b.size())); };
  // GIVEN one flipped bit THEN a CRC mismatch
  std::vector<char> flipped = bytes;
  flipped[30] = static_cast<char>(flipped[30] ^ 1);
  write_bytes(flipped);
  EXPECT_EQ(read_plant_checkpoint(path, ids, out, why), PlantCheckpointRead::kCorrupt);
  EXPECT_NE(why.find("CRC mismatch"), std::string::npos) << why;
  // GIVEN a torn file THEN its size is refused
  write_bytes(std::vector<char>(bytes.begin(), bytes.begin() + 40));
  EXPECT_EQ(read_plant_checkpoint(path, ids, out, why), PlantCheckpointRead::kCorrupt);
  EXPECT_NE(why.find("40 bytes"), std::string::npos) << why;
  // GIVEN a whole file of another fleet THEN refused too
  write_bytes(bytes);
  std::vector<std::int32_t> other = ids;
  other.back() = 9;
  EXPECT_EQ(read_plant_checkpoint(path, other, out, why), PlantCheckpointRead::kCorrupt);
  EXPECT_NE(why.find("expected 9"), std::string::npos) << why;
  // AND the intact file reads back
  EXPECT_EQ(read_plant_checkpoint(path, ids, out, why), PlantCheckpointRead::kOk) << why;
  std::remove(path.c_str());
}

TEST_F(FleetPlantTest, CommandsBeyondTheActuatorLimitsAreSaturatedAndCounted) {
  // GIVEN the paper's thrusters (plant.actuators: 20 N, 20 N, 5 N m)
  ASSERT_TRUE(scenario_.plant.actuators.enabled);
  FleetPlant plant(config_);
  // WHEN vessel 1 asks 8.6 kN of sway, then a command within the limits
  plant.apply_command(0, Vector3(3.0, 8600.0, -7.0), 0.0);
  // THEN the plant applies the limits, counts the command and names the axes
  EXPECT_EQ(plant.vessel(0).applied_tau_n, Vector3(3.0, 20.0, -5.0));
  EXPECT_EQ(plant.vessel(0).commanded_tau_n, Vector3(3.0, 8600.0, -7.0));
  EXPECT_EQ(plant.vessel(0).saturated_axes, 0x02 | 0x04);
  EXPECT_EQ(plant.vessel(0).commands_saturated, 1u);
  plant.apply_command(0, kTauA, 0.01);
  EXPECT_EQ(plant.vessel(0).applied_tau_n, kTauA);
  EXPECT_EQ(plant.vessel(0).saturated_axes, 0);
  EXPECT_EQ(plant.vessel(0).commands_saturated, 1u);
  // AND the water integrates the saturated thrust (the same state as 20 N integrated directly)
  plant.apply_command(0, Vector3(0.0, 1e6, 0.0), 0.02);
  const VesselState start = plant.vessel(0).state;
  plant.advance_tick();
  expect_same_state(plant.vessel(0).state, integrate(start, 0, plant.substeps_per_tick(), Vector3(0.0, 20.0, 0.0)));
}

TEST_F(FleetPlantTest, AVesselWhoseStateWouldLeaveItsBoundsIsLostHeldAndNeverNonFinite) {
  // GIVEN unbounded actuators and a thrust no vessel survives (the paper's start-up asks 5e5 N)
  Scenario s = scenario_;
  s.plant.actuators.enabled = false;
  FleetPlant plant(plant_config(s, ClockMode::kRealtime));
  plant.apply_command(1, Vector3(5e5, 0.0, 0.0), 0.0);
  plant.apply_command(0, kTauA, 0.0);
  // WHEN the water runs a second
  for (int k = 0; k < 100; ++k) plant.advance_tick();
  // THEN vessel 2 is lost (speed beyond 10 m/s), with its time, held at rest where it was lost
  const PlantVessel& lost = plant.vessel(1);
  EXPECT_EQ(lost.lost, VesselLoss::kSpeed);
  EXPECT_GT(lost.lost_s, 0.0);
  EXPECT_LT(lost.lost_s, 0.1);
  EXPECT_TRUE(lost.state.eta.allFinite());
  EXPECT_TRUE(lost.state.nu.isZero(0.0));
  EXPECT_TRUE(lost.applied_tau_n.isZero(0.0));
  const Pose held = lost.state.eta;
  plant.apply_command(1, Vector3(1.0, 1.0, 0.0), 1.0);  // commands to a lost vessel change nothing
  plant.advance_tick();
  EXPECT_EQ(plant.vessel(1).state.eta, held);
  EXPECT_EQ(plant.lost_count(), 1);
  // AND the others are still in the water
  EXPECT_EQ(plant.vessel(0).lost, VesselLoss::kNone);
  EXPECT_STREQ(vessel_loss_name(VesselLoss::kSpeed), "speed beyond bounds");
}

TEST_F(FleetPlantTest, TheStateBoundsNameEachCause) {
  const StateBounds bounds;
  VesselState s;
  EXPECT_EQ(check_state_bounds(s, bounds), VesselLoss::kNone);
  s.nu(2) = 11.0;
  EXPECT_EQ(check_state_bounds(s, bounds), VesselLoss::kYawRate);
  s.nu(2) = 0.0;
  s.eta(1) = -2e5;
  EXPECT_EQ(check_state_bounds(s, bounds), VesselLoss::kPosition);
  s.eta(1) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(check_state_bounds(s, bounds), VesselLoss::kNonFinite);
}

}  // namespace
}  // namespace flotilla

// The offline reproduction of the paper's Section IV, asserted against the figures of
// control-law.md sections 4 and 5 (and issue #2): the continuous-time law with the paper's
// gains, the paper-faithful options, and the firmware's sampled-data law at 100 and 50 Hz.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "common/config/scenario_loader.hpp"
#include "tools/reproduce/continuous_fleet.hpp"
#include "tools/reproduce/offline_fleet.hpp"

namespace flotilla {
namespace {

const std::string kPaperScenario = std::string(FLOTILLA_SOURCE_DIR) + "/configs/paper.yaml";

Scenario load(const std::vector<std::string>& overrides = {}) {
  auto loaded = load_scenario(kPaperScenario, overrides);
  if (const auto* error = std::get_if<ConfigError>(&loaded)) {
    ADD_FAILURE() << error->message;
    return Scenario{};
  }
  return std::get<Scenario>(loaded);
}

std::vector<double> metric(const std::vector<Metric>& metrics, const std::string& name) {
  const auto found = std::find_if(metrics.begin(), metrics.end(), [&](const Metric& m) { return m.name == name; });
  if (found == metrics.end()) {
    ADD_FAILURE() << "no metric " << name;
    return {std::nan("")};
  }
  return found->values;
}
double scalar(const std::vector<Metric>& metrics, const std::string& name) { return metric(metrics, name).at(0); }

std::vector<Metric> run(const Scenario& scenario, bool continuous) {
  RunRecorder recorder(scenario.formation);
  if (continuous) {
    run_continuous(scenario, ContinuousOptions{}, recorder, nullptr);
  } else {
    run_sampled(scenario, recorder, nullptr);
  }
  // THEN one row per vessel at every multiple of the sample period, and at the end
  const std::size_t samples = static_cast<std::size_t>(std::llround(scenario.duration_s / scenario.sample_period_s)) + 1;
  EXPECT_EQ(recorder.rows().size(), samples * scenario.vessels.size());
  return recorder.metrics();
}

TEST(Reproduction, ContinuousPaperScenarioMeetsThePaperFigures) {
  // GIVEN the paper's scenario, continuous-time law, 120 s
  const std::vector<Metric> m = run(load(), true);
  // THEN the figures of issue #2
  EXPECT_GE(scalar(m, "min_pairwise_distance_m"), 3.5);
  EXPECT_LE(scalar(m, "max_pos_error_after_10s_m"), 0.10);
  EXPECT_LE(scalar(m, "max_pos_error_after_60s_m"), 0.07);
  EXPECT_LE(scalar(m, "max_heading_error_after_10s_rad"), 0.15);
  EXPECT_LE(scalar(m, "final_pos_error_m"), 0.02);
  EXPECT_LE(scalar(m, "max_formation_error_after_10s_m"), 0.10);
  const std::vector<double> distances = metric(m, "final_distances_from_vessel1_m");
  const double expected[] = {4.472, 7.211, 4.000};
  ASSERT_EQ(distances.size(), 3u);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(distances[static_cast<std::size_t>(k)], expected[k], 0.05);
  // AND V2 never increases by more than 1e-6 V2(0) between samples
  EXPECT_LE(scalar(m, "lyapunov_max_increase"), 1e-6 * scalar(m, "lyapunov_initial"));
}

TEST(Reproduction, PaperFaithfulOptionsMeetTheFirstThreeFigures) {
  // GIVEN heading in the potential and sigma as printed in the paper
  const std::vector<Metric> m =
      run(load({"controller.sigma_form=faithful", "controller.potential.include_heading=true"}), true);
  EXPECT_GE(scalar(m, "min_pairwise_distance_m"), 3.5);
  EXPECT_LE(scalar(m, "max_pos_error_after_10s_m"), 0.10);
  EXPECT_LE(scalar(m, "max_pos_error_after_60s_m"), 0.07);
}

TEST(Reproduction, SampledLawAt100HzWithBoundedVirtualControl) {
  // GIVEN the firmware's law at 100 Hz, neighbours one tick late
  const Scenario scenario = load();
  ASSERT_EQ(scenario.firmware.control_rate_hz, 100.0);
  ASSERT_EQ(scenario.firmware.controller.virtual_control, VirtualControl::kBounded);
  const std::vector<Metric> m = run(scenario, false);
  EXPECT_GE(scalar(m, "min_pairwise_distance_m"), 3.5);
  EXPECT_LE(scalar(m, "max_pos_error_after_30s_m"), 0.02);
}

TEST(Reproduction, SampledLawAt50HzWithK1Of5) {
  const std::vector<Metric> m = run(load({"firmware.control_rate_hz=50", "controller.k1_per_s=[5, 5, 5]"}), false);
  EXPECT_GE(scalar(m, "min_pairwise_distance_m"), 3.5);
  EXPECT_LE(scalar(m, "max_pos_error_after_30s_m"), 0.05);
}

TEST(Reproduction, SampledLawAt50HzWithPaperGainsDivergesAndTheMetricsSaySo) {
  // control-law.md section 5: at 50 Hz, K1 = 25 diverges, with every tau delivered and the law
  // started at once (no re-entry ramp). The metrics must not hide it.
  const std::vector<Metric> m = run(load({"firmware.control_rate_hz=50", "plant.actuators={enabled: false}",
                                          "firmware.reentry={enabled: false}"}),
                                    false);
  EXPECT_FALSE(scalar(m, "max_pos_error_after_30s_m") <= 0.05);  // NaN or large
}

TEST(Reproduction, SampledLawAt50HzWithPaperGainsHoldsWithTheFirmwaresSaturationOrItsReentryRamp) {
  // The divergence above is the start-up's: the law saturated to the actuator limits (without a
  // ramp), or started on a shaped reference (with unbounded actuators), holds at 50 Hz.
  for (const std::vector<std::string>& overrides :
       {std::vector<std::string>{"firmware.control_rate_hz=50", "firmware.reentry={enabled: false}"},
        std::vector<std::string>{"firmware.control_rate_hz=50", "plant.actuators={enabled: false}"}}) {
    SCOPED_TRACE(overrides.back());
    const std::vector<Metric> m = run(load(overrides), false);
    EXPECT_GE(scalar(m, "min_pairwise_distance_m"), 3.5);
    EXPECT_LE(scalar(m, "max_pos_error_after_30s_m"), 0.01);
  }
}

// The paper's fleet 0.05 s into its start-up (explicit Euler, 1 us steps: any state of the
// transient will do).
FleetStateVector state_in_the_start_up(ContinuousFleet& fleet) {
  FleetStateVector x = fleet.initial_state();
  FleetStateVector dxdt(x.size());
  for (int k = 0; k < 50000; ++k) {
    fleet(x, dxdt, k * 1e-6);
    for (std::size_t r = 0; r < x.size(); ++r) x[r] += 1e-6 * dxdt[r];
  }
  return x;
}

// The paper's fleet at that state, with f0 = f(x, t).
struct FleetInItsStartUp {
  Scenario scenario = load();
  ContinuousFleet fleet{scenario};
  double t_s = 0.05;
  FleetStateVector x = state_in_the_start_up(fleet);
  FleetStateVector f0 = FleetStateVector(x.size());
  FleetInItsStartUp() { fleet(x, f0, t_s); }
};

TEST(Reproduction, RosenbrockJacobianGroupedColumnsEqualOneColumnAtATime) {
  // GIVEN the paper's fleet 0.05 s into its start-up (speeds of tens of m/s, Theta_hat large)
  FleetInItsStartUp start;
  ContinuousFleet& fleet = start.fleet;
  const FleetStateVector& x = start.x;
  const FleetStateVector& f0 = start.f0;
  const double t_s = start.t_s;
  const std::size_t n = x.size();
  FleetStateVector f1(n), dfdt;
  // WHEN the Jacobian is formed with Theta_hat's columns grouped across vessels
  std::vector<double> grouped;
  const long long before = fleet.rhs_calls();
  fleet.jacobian(x, t_s, f0, grouped, dfdt);
  // THEN it costs 6 N + 19 + 1 evaluations, and equals forward differences one column at a time
  EXPECT_EQ(fleet.rhs_calls() - before, 6 * fleet.count() + kParameterCount + 1);
  double worst = 0.0, scale = 0.0;
  for (std::size_t c = 0; c < n; ++c) {
    FleetStateVector xp = x;
    const double h = 1.5e-8 * std::max(1.0, std::abs(x[c]));
    xp[c] += h;
    fleet(xp, f1, t_s);
    for (std::size_t r = 0; r < n; ++r) {
      const double single = (f1[r] - f0[r]) / h;
      worst = std::max(worst, std::abs(single - grouped[r * n + c]));
      scale = std::max(scale, std::abs(single));
    }
  }
  EXPECT_GT(scale, 1.0);
  EXPECT_LE(worst, 1e-9 * scale);
}

TEST(Reproduction, VelocityBlocksAreEachVesselsNuRowsSummedOverTheFleetsNuColumns) {
  // GIVEN the fleet in its start-up and its Jacobian, column by column
  FleetInItsStartUp start;
  ContinuousFleet& fleet = start.fleet;
  const std::size_t n = start.x.size();
  std::vector<double> jacobian;
  FleetStateVector dfdt;
  fleet.jacobian(start.x, start.t_s, start.f0, jacobian, dfdt);
  // WHEN the velocity blocks are formed
  std::vector<Matrix3> blocks;
  const long long before = fleet.rhs_calls();
  fleet.velocity_blocks(start.x, start.t_s, start.f0, blocks);
  // THEN they cost 3 evaluations, and block i (r, k) = sum over vessels j of d nu_dot_i,r / d nu_j,k
  EXPECT_EQ(fleet.rhs_calls() - before, 3);
  ASSERT_EQ(blocks.size(), static_cast<std::size_t>(fleet.count()));
  double worst = 0.0, scale = 0.0;
  for (int i = 0; i < fleet.count(); ++i) {
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) {
        const std::size_t row = ContinuousFleet::offset(i) + 3 + static_cast<std::size_t>(r);
        double sum = 0.0;
        for (int j = 0; j < fleet.count(); ++j) sum += jacobian[row * n + ContinuousFleet::offset(j) + 3 + static_cast<std::size_t>(k)];
        worst = std::max(worst, std::abs(blocks[static_cast<std::size_t>(i)](r, k) - sum));
        scale = std::max(scale, std::abs(sum));
      }
    }
  }
  EXPECT_GT(scale, 100.0);  // stiff: the start-up's blocks reach thousands per second
  EXPECT_LE(worst, 1e-6 * scale);
}

TEST(Reproduction, SwitchingIntegratorKeepsDopri5sPositionsWithAThirdOfItsEvaluations) {
  // GIVEN the paper's 120 s, once with dopri5 alone and once with the switching integrator
  const Scenario scenario = load();
  RunRecorder dopri5_record(scenario.formation), switching_record(scenario.formation);
  ContinuousOptions dopri5;
  dopri5.integrator = ContinuousIntegrator::kDopri5;
  const OfflineRunStats alone = run_continuous(scenario, dopri5, dopri5_record, nullptr);
  const OfflineRunStats switching = run_continuous(scenario, ContinuousOptions{}, switching_record, nullptr);
  // THEN the default switched to the exponential method (once: the paper's run stays stiff) and
  // took most of its steps there
  EXPECT_EQ(switching.switching.switches, 1);
  EXPECT_GT(switching.switching.exponential_steps, 0);
  EXPECT_GT(switching.switching.explicit_steps, 0);
  EXPECT_EQ(switching.steps, switching.switching.explicit_steps + switching.switching.exponential_steps);
  // AND it used at most a third of dopri5's right-hand sides (issue 13, item 9)
  EXPECT_LE(3 * switching.rhs_calls, alone.rhs_calls) << switching.rhs_calls << " against " << alone.rhs_calls;
  // AND every vessel is within 1e-6 m of dopri5's position at 10, 60 and 120 s
  for (double t_s : {10.0, 60.0, 120.0}) {
    const std::vector<Vector2> a = dopri5_record.positions_at(t_s), b = switching_record.positions_at(t_s);
    ASSERT_EQ(a.size(), scenario.vessels.size());
    ASSERT_EQ(b.size(), a.size());
    for (std::size_t v = 0; v < a.size(); ++v) EXPECT_LE((a[v] - b[v]).norm(), 1e-6) << "vessel " << v + 1 << " at " << t_s << " s";
  }
}

}  // namespace
}  // namespace flotilla

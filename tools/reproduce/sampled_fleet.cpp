// The firmware's sampled-data closed loop of the whole fleet, offline: each vessel is the very
// VesselExecutive its process runs (modes, neighbour ageing, failsafes, the sampled law), handed
// what the lockstep fleet hands it at each tick (its own sample of tick k, its neighbours'
// NavStates of tick k - 1, the mission), and the plant is the same VesselDynamics and
// ActuatorState the plant process steps. A lockstep run equals this one to the bit.
#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "common/config/vessel_slice.hpp"
#include "tools/reproduce/fleet_lyapunov.hpp"
#include "tools/reproduce/offline_fleet.hpp"

namespace flotilla {
namespace {

// The running mission as the gateway's FormationCommand gives it to every vessel.
MissionSnapshot mission_of(const Scenario& scenario) {
  MissionSnapshot m;
  m.valid = true;
  m.epoch = 1;
  m.state = 1;  // running
  m.vessel_count = static_cast<int>(scenario.vessels.size());
  m.duration_s = scenario.duration_s;
  m.reference = scenario.reference;
  m.formation = scenario.formation;
  m.formation.vessel_count = m.vessel_count;
  return m;
}

// What vessel i takes in at tick k: its own state of tick k, fresh, and every other vessel's
// NavState of tick k - 1 (of tick 0 at the first tick), received one period before the tick.
void tick_inputs(const std::vector<NeighbourSample>& published, std::size_t i, const VesselState& state,
                 std::uint64_t tick, double t_s, std::int64_t period_ns, SensorSample& sensor, NeighbourSnapshot& neighbours) {
  sensor = SensorSample{true, true, tick, t_s, 0, static_cast<std::int64_t>(tick) * period_ns, state.eta, state.nu, tick};
  neighbours.count = 0;
  for (std::size_t j = 0; j < published.size(); ++j) {
    if (j != i) neighbours.entries[static_cast<std::size_t>(neighbours.count++)] = published[j];
  }
}

// The vessels' computers of the fleet, stepped as the lockstep fleet steps them.
struct FleetComputers {
  std::vector<std::unique_ptr<VesselExecutive>> executives;
  std::vector<NeighbourSample> published;  // each vessel's NavState of the previous tick
  MissionSnapshot mission;
  std::int64_t period_ns = 0;
  std::unique_ptr<SensorSample> sensor = std::make_unique<SensorSample>();
  std::unique_ptr<NeighbourSnapshot> neighbours = std::make_unique<NeighbourSnapshot>();

  explicit FleetComputers(const Scenario& scenario) : mission(mission_of(scenario)) {
    for (const VesselSpec& spec : scenario.vessels) {
      const VesselConfig config = vessel_config(scenario, spec.id, ClockMode::kLockstep);
      period_ns = config.loop.period_ns;
      executives.push_back(std::make_unique<VesselExecutive>(config.executive));
      published.push_back(NeighbourSample{spec.id, 0, 0.0, 0, spec.initial_pose, spec.initial_velocity});
    }
  }

  // One control tick of every vessel: their commands into the thrusters.
  void tick(std::uint64_t tick, double t_s, const std::vector<VesselState>& states, std::vector<ActuatorState>& actuators,
            std::vector<VesselLyapunovInput>& lyapunov_inputs, OfflineRunStats& stats) {
    std::vector<NeighbourSample> next(executives.size());
    const std::int64_t now_ns = static_cast<std::int64_t>(tick) * period_ns;
    for (std::size_t i = 0; i < executives.size(); ++i) {
      tick_inputs(published, i, states[i], tick, t_s, period_ns, *sensor, *neighbours);
      const ParameterVector theta_before = executives[i]->controller().theta_hat();
      const StepReport report = executives[i]->step(*sensor, *neighbours, mission, now_ns);
      actuators[i].command(report.tau_n);
      stats.theta_hat_max_norm = std::max(stats.theta_hat_max_norm, report.theta_hat.norm());
      if (report.diagnostics.saturated_axes != 0) ++stats.saturated_steps;
      if (report.diagnostics.faults != 0) ++stats.controller_fault_ticks;
      lyapunov_inputs[i] = VesselLyapunovInput{report.diagnostics, theta_before};
      next[i] = NeighbourSample{published[i].vessel_id, tick, report.stamp_s, now_ns, report.eta, report.nu};
    }
    published = next;
    ++stats.steps;
  }
};

}  // namespace

OfflineRunStats run_sampled(const Scenario& scenario, RunRecorder& recorder, const ProgressFn& progress) {
  const std::size_t count = scenario.vessels.size();
  const double step_hz = scenario.plant.step_hz;
  const long long substeps = std::llround(step_hz / scenario.firmware.control_rate_hz);
  const long long total_steps = std::llround(scenario.duration_s * step_hz);
  const long long sample_every = std::llround(scenario.sample_period_s * step_hz);
  const long long lyapunov_every = std::max(1LL, std::llround(0.01 * step_hz));
  const long long progress_every = std::llround(10.0 * step_hz);

  const VesselDynamics dynamics(scenario.vessel_model, scenario.disturbance);
  const ParameterVector theta_true = parameter_vector(scenario.vessel_model);
  FleetComputers computers(scenario);
  std::vector<VesselState> states;
  for (const VesselSpec& spec : scenario.vessels) states.push_back(VesselState{spec.initial_pose, spec.initial_velocity});
  // The plant's thrusters (plant.actuators), stepped as FleetPlant steps them.
  std::vector<ActuatorState> actuators(count, ActuatorState(scenario.plant.actuators));
  std::vector<Vector2> positions(count);
  std::vector<VesselLyapunovInput> lyapunov_inputs(count);
  OfflineRunStats stats;
  for (long long n = 0;; ++n) {
    const double t_s = static_cast<double>(n) / step_hz;
    for (std::size_t i = 0; i < count; ++i) positions[i] = states[i].eta.head<2>();
    recorder.track_separation(positions);
    if (n % substeps == 0 && n < total_steps) {  // a control tick
      computers.tick(static_cast<std::uint64_t>(n / substeps), t_s, states, actuators, lyapunov_inputs, stats);
      if (n % lyapunov_every == 0)
        recorder.add_lyapunov(t_s, fleet_lyapunov(lyapunov_inputs, scenario.firmware.controller, dynamics.mass(), theta_true, t_s));
    }
    if (n % sample_every == 0 || n == total_steps) {
      const ReferenceState origin = evaluate_reference(scenario.reference, t_s);
      for (std::size_t i = 0; i < count; ++i) {
        const VesselSpec& spec = scenario.vessels[i];
        recorder.add_row(TrajectoryRow{t_s, spec.id, states[i].eta, states[i].nu,
                                       reference_for_offset(origin, scenario.formation.offset(spec.id, t_s)).eta_d,
                                       actuators[i].delivered()});
      }
    }
    if (progress && n % progress_every == 0) progress(t_s);
    if (n == total_steps) break;
    for (std::size_t i = 0; i < count; ++i)
      states[i] = dynamics.rk4_step(t_s, 1.0 / step_hz, states[i], actuators[i].step(1.0 / step_hz));
    ++stats.rhs_calls;
  }
  return stats;
}

}  // namespace flotilla

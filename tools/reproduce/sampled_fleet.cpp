// The firmware's sampled-data closed loop of the whole fleet, offline: the same
// SampledFormationController and VesselDynamics that the vessel and plant processes run.
#include <algorithm>
#include <cmath>
#include <vector>

#include "tools/reproduce/fleet_lyapunov.hpp"
#include "tools/reproduce/offline_fleet.hpp"

namespace flotilla {

OfflineRunStats run_sampled(const Scenario& scenario, RunRecorder& recorder, const ProgressFn& progress) {
  const std::size_t count = scenario.vessels.size();
  const double step_hz = scenario.plant.step_hz;
  const long long substeps = std::llround(step_hz / scenario.firmware.control_rate_hz);
  const double control_dt_s = static_cast<double>(substeps) / step_hz;
  const long long total_steps = std::llround(scenario.duration_s * step_hz);
  const long long sample_every = std::llround(scenario.sample_period_s * step_hz);
  const long long lyapunov_every = std::max(1LL, std::llround(0.01 * step_hz));
  const long long progress_every = std::llround(10.0 * step_hz);

  const VesselDynamics dynamics(scenario.vessel_model, scenario.disturbance);
  const ParameterVector theta_true = parameter_vector(scenario.vessel_model);
  std::vector<VesselState> states(count);
  std::vector<SampledFormationController> controllers;
  std::vector<NeighbourEntry> published(count);  // each vessel's NavState of the previous tick
  std::vector<Vector3> tau(count, Vector3::Zero());
  // The plant's thrusters (plant.actuators), stepped as FleetPlant steps them: the lockstep fleet
  // equals this run to the bit.
  std::vector<ActuatorState> actuators(count, ActuatorState(scenario.plant.actuators));
  std::vector<Vector2> positions(count);
  std::vector<VesselLyapunovInput> lyapunov_inputs(count);
  NeighbourTable table;
  controllers.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    const VesselSpec& spec = scenario.vessels[i];
    states[i] = VesselState{spec.initial_pose, spec.initial_velocity};
    controllers.emplace_back(scenario.firmware.controller, scenario.theta_hat_initial);
    published[i] = NeighbourEntry{spec.id, spec.initial_pose, spec.initial_velocity, spec.offset_m, 0.0};
  }

  OfflineRunStats stats;
  for (long long n = 0;; ++n) {
    const double t_s = static_cast<double>(n) / step_hz;
    for (std::size_t i = 0; i < count; ++i) positions[i] = states[i].eta.head<2>();
    recorder.track_separation(positions);

    if (n % substeps == 0 && n < total_steps) {  // a control tick
      const ReferenceState origin = evaluate_reference(scenario.reference, t_s);
      const bool record_lyapunov = n % lyapunov_every == 0;
      for (std::size_t i = 0; i < count; ++i) {
        const VesselSpec& spec = scenario.vessels[i];
        table.clear();
        for (std::size_t j = 0; j < count; ++j) {
          if (j == i) continue;
          NeighbourEntry entry = published[j];
          entry.offset_m = scenario.formation.offset(entry.vessel_id, t_s);  // the offsets in force now
          table.upsert(entry);
        }
        ControllerInput input;
        input.t_s = t_s;
        input.vessel_id = spec.id;
        input.eta = states[i].eta;
        input.nu = states[i].nu;
        input.offset_m = scenario.formation.offset(spec.id, t_s);
        input.reference = reference_for_offset(origin, input.offset_m);
        input.neighbours = &table;
        const ParameterVector theta_before = controllers[i].theta_hat();
        const ControllerOutput out = controllers[i].step(input, control_dt_s);
        tau[i] = out.tau_n;
        actuators[i].command(tau[i]);
        stats.theta_hat_max_norm = std::max(stats.theta_hat_max_norm, controllers[i].theta_hat().norm());
        if (out.diagnostics.saturated_axes != 0) ++stats.saturated_steps;
        if (out.diagnostics.faults != 0) ++stats.controller_fault_ticks;
        if (record_lyapunov) lyapunov_inputs[i] = VesselLyapunovInput{out.diagnostics, theta_before};
      }
      for (std::size_t i = 0; i < count; ++i) {
        published[i] = NeighbourEntry{scenario.vessels[i].id, states[i].eta, states[i].nu,
                                      scenario.vessels[i].offset_m, t_s};
      }
      if (record_lyapunov) {
        recorder.add_lyapunov(t_s, fleet_lyapunov(lyapunov_inputs, scenario.firmware.controller,
                                                  dynamics.mass(), theta_true, t_s));
      }
      ++stats.steps;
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

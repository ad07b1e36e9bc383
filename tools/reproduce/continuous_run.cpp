// The paper's continuous-time reproduction (offline_fleet.hpp): the fleet's ODE integrated
// with dense output onto a 1 ms observation grid.
#include <boost/numeric/odeint.hpp>
#include <algorithm>
#include <cmath>
#include <vector>

#include "tools/reproduce/continuous_fleet.hpp"
#include "tools/reproduce/fleet_lyapunov.hpp"
#include "tools/reproduce/offline_fleet.hpp"

namespace flotilla {

namespace odeint = boost::numeric::odeint;

namespace {

namespace ublas = boost::numeric::ublas;
using UblasVector = ublas::vector<double>;
using UblasMatrix = ublas::matrix<double>;

// The fleet's ODE and its Jacobian in the ublas types odeint's rosenbrock4 takes.
struct UblasRhs {
  ContinuousFleet* fleet;
  FleetStateVector x, dxdt;
  void operator()(const UblasVector& in, UblasVector& out, double t_s) {
    x.assign(in.begin(), in.end());
    dxdt.resize(x.size());
    (*fleet)(x, dxdt, t_s);
    std::copy(dxdt.begin(), dxdt.end(), out.begin());
  }
};

struct UblasJacobian {
  ContinuousFleet* fleet;
  long long* calls;
  FleetStateVector x, f0, dfdt;
  std::vector<double> dfdx;
  void operator()(const UblasVector& in, UblasMatrix& jac, double t_s, UblasVector& dfdt_out) {
    ++*calls;
    x.assign(in.begin(), in.end());
    f0.resize(x.size());
    (*fleet)(x, f0, t_s);
    fleet->jacobian(x, t_s, f0, dfdx, dfdt);
    const std::size_t n = x.size();
    for (std::size_t r = 0; r < n; ++r) {
      for (std::size_t c = 0; c < n; ++c) jac(r, c) = dfdx[r * n + c];
      dfdt_out[r] = dfdt[r];
    }
  }
};

// Integrates onto `times`, calling observe(state, t) at each; returns the steps taken.
template <typename Observe>
long long integrate_fleet(ContinuousFleet& fleet, const ContinuousOptions& options, const std::vector<double>& times,
                          long long& jacobian_calls, SwitchingCounts& switching, Observe observe) {
  if (options.integrator == ContinuousIntegrator::kSwitching) {
    switching = integrate_switching(fleet, options.switching, times, observe);
    return switching.explicit_steps + switching.exponential_steps;
  }
  FleetStateVector x = fleet.initial_state();
  if (options.integrator == ContinuousIntegrator::kDopri5) {
    auto stepper = odeint::make_dense_output(options.abs_tolerance, options.rel_tolerance,
                                             odeint::runge_kutta_dopri5<FleetStateVector>());
    return static_cast<long long>(
        odeint::integrate_times(stepper, std::ref(fleet), x, times.begin(), times.end(), 1e-6, observe));
  }
  UblasVector u(x.size());
  std::copy(x.begin(), x.end(), u.begin());
  FleetStateVector seen(x.size());
  auto stepper = odeint::make_dense_output(options.rosenbrock_abs_tolerance, options.rosenbrock_rel_tolerance,
                                           odeint::rosenbrock4<double>());
  auto system = std::make_pair(UblasRhs{&fleet, {}, {}}, UblasJacobian{&fleet, &jacobian_calls, {}, {}, {}, {}});
  return static_cast<long long>(odeint::integrate_times(
      stepper, system, u, times.begin(), times.end(), 1e-6, [&](const UblasVector& state, double t_s) {
        std::copy(state.begin(), state.end(), seen.begin());
        observe(seen, t_s);
      }));
}

}  // namespace

namespace {
// Observation grid: 1 ms for separation, every 10th point for V2, and the sample times.
constexpr double kFineStep_s = 1e-3;
std::vector<double> observation_times(const Scenario& scenario) {
  const long long fine_count = static_cast<long long>(std::floor(scenario.duration_s / kFineStep_s + 1e-9));
  std::vector<double> times;
  times.reserve(static_cast<std::size_t>(fine_count + 2));
  for (long long k = 0; k <= fine_count; ++k) times.push_back(static_cast<double>(k) * kFineStep_s);
  if (std::abs(times.back() - scenario.duration_s) >= 1e-12) times.push_back(scenario.duration_s);
  return times;
}
}  // namespace

OfflineRunStats run_continuous(const Scenario& scenario, const ContinuousOptions& options,
                               RunRecorder& recorder, const ProgressFn& progress) {
  ContinuousFleet fleet(scenario);
  const std::vector<double> times = observation_times(scenario);
  const long long sample_every = std::llround(scenario.sample_period_s / kFineStep_s);

  const ParameterVector theta_true = parameter_vector(scenario.vessel_model);
  std::vector<ControllerOutput> outputs;
  std::vector<Vector2> positions(static_cast<std::size_t>(fleet.count()));
  std::vector<VesselLyapunovInput> lyapunov_inputs(static_cast<std::size_t>(fleet.count()));
  long long observed = 0;
  OfflineRunStats stats;

  auto observe = [&](const FleetStateVector& state, double t_s) {
    const long long index = observed++;
    for (int i = 0; i < fleet.count(); ++i) {
      positions[static_cast<std::size_t>(i)] = ContinuousFleet::eta(state, i).head<2>();
    }
    recorder.track_separation(positions);
    const bool is_sample = index % sample_every == 0 || index == static_cast<long long>(times.size()) - 1;
    const bool is_lyapunov = index % 10 == 0 || is_sample;
    if (!is_sample && !is_lyapunov) return;
    fleet.evaluate(state, t_s, outputs);
    if (is_lyapunov) {
      for (int i = 0; i < fleet.count(); ++i) {
        lyapunov_inputs[static_cast<std::size_t>(i)] =
            VesselLyapunovInput{outputs[static_cast<std::size_t>(i)].diagnostics, ContinuousFleet::theta_hat(state, i)};
      }
      recorder.add_lyapunov(t_s, fleet_lyapunov(lyapunov_inputs, scenario.controller, fleet.dynamics().mass(),
                                                theta_true, t_s));
    }
    if (is_sample) {
      const ReferenceState origin = evaluate_reference(scenario.reference, t_s);
      for (int i = 0; i < fleet.count(); ++i) {
        const VesselSpec& spec = scenario.vessels[static_cast<std::size_t>(i)];
        TrajectoryRow row;
        row.t_s = t_s;
        row.vessel = spec.id;
        row.eta = ContinuousFleet::eta(state, i);
        row.nu = ContinuousFleet::nu(state, i);
        row.eta_d = reference_for_offset(origin, scenario.formation.offset(spec.id, t_s)).eta_d;
        row.tau_n = outputs[static_cast<std::size_t>(i)].tau_n;
        recorder.add_row(row);
      }
      if (progress && index % (sample_every * 20) == 0) progress(t_s);
    }
  };

  stats.steps = integrate_fleet(fleet, options, times, stats.jacobian_calls, stats.switching, observe);
  stats.rhs_calls = fleet.rhs_calls();
  stats.controller_fault_ticks = fleet.fault_evaluations();
  return stats;
}

}  // namespace flotilla

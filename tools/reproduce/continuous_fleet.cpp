// The continuous-time closed loop of the whole fleet as one ODE, for Boost.Odeint.
#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <vector>

#include "tools/reproduce/fleet_lyapunov.hpp"
#include "tools/reproduce/offline_fleet.hpp"

namespace flotilla {
namespace {

namespace odeint = boost::numeric::odeint;
using StateVector = std::vector<double>;

// Per vessel: eta (3), nu (3), Theta_hat (19).
constexpr int kStatesPerVessel = 6 + kParameterCount;

class ContinuousFleet {
 public:
  explicit ContinuousFleet(const Scenario& scenario)
      : scenario_(scenario),
        law_(scenario.controller),
        dynamics_(scenario.vessel_model, scenario.disturbance),
        count_(static_cast<int>(scenario.vessels.size())),
        tables_(scenario.vessels.size()) {}

  StateVector initial_state() const {
    StateVector x(static_cast<std::size_t>(count_ * kStatesPerVessel), 0.0);
    for (int i = 0; i < count_; ++i) {
      const VesselSpec& v = scenario_.vessels[static_cast<std::size_t>(i)];
      eta(x, i) = v.initial_pose;
      nu(x, i) = v.initial_velocity;
      theta_hat(x, i) = scenario_.theta_hat_initial;
    }
    return x;
  }

  // Evaluates every vessel's controller at state x and time t.
  void evaluate(const StateVector& x, double t_s, std::vector<ControllerOutput>& outputs) {
    const ReferenceState origin = evaluate_reference(scenario_.reference, t_s);
    outputs.resize(static_cast<std::size_t>(count_));
    for (int i = 0; i < count_; ++i) {
      NeighbourTable& table = tables_[static_cast<std::size_t>(i)];
      table.clear();
      for (int j = 0; j < count_; ++j) {
        if (j == i) continue;
        NeighbourEntry entry;
        entry.vessel_id = scenario_.vessels[static_cast<std::size_t>(j)].id;
        entry.eta = eta(x, j);
        entry.nu = nu(x, j);
        entry.offset_m = scenario_.formation.offset(entry.vessel_id, t_s);
        entry.stamp_s = t_s;
        table.upsert(entry);
      }
      const VesselSpec& spec = scenario_.vessels[static_cast<std::size_t>(i)];
      ControllerInput input;
      input.t_s = t_s;
      input.vessel_id = spec.id;
      input.eta = eta(x, i);
      input.nu = nu(x, i);
      input.offset_m = scenario_.formation.offset(spec.id, t_s);
      input.reference = reference_for_offset(origin, input.offset_m);
      input.neighbours = &table;
      outputs[static_cast<std::size_t>(i)] = law_.compute(input, theta_hat(x, i));
    }
  }

  void operator()(const StateVector& x, StateVector& dxdt, double t_s) {
    ++rhs_calls_;
    evaluate(x, t_s, outputs_);
    for (int i = 0; i < count_; ++i) {
      const ControllerOutput& out = outputs_[static_cast<std::size_t>(i)];
      if (out.diagnostics.faults != 0) ++fault_evaluations_;
      VesselState state{eta(x, i), nu(x, i)};
      const VesselStateRate rate = dynamics_.derivative(t_s, state, out.tau_n);
      eta(dxdt, i) = rate.eta_dot;
      nu(dxdt, i) = rate.nu_dot;
      theta_hat(dxdt, i) = out.theta_hat_dot;
    }
  }

  static Eigen::Map<Vector3> eta(StateVector& x, int i) { return Eigen::Map<Vector3>(&x[offset(i)]); }
  static Eigen::Map<const Vector3> eta(const StateVector& x, int i) { return Eigen::Map<const Vector3>(&x[offset(i)]); }
  static Eigen::Map<Vector3> nu(StateVector& x, int i) { return Eigen::Map<Vector3>(&x[offset(i) + 3]); }
  static Eigen::Map<const Vector3> nu(const StateVector& x, int i) { return Eigen::Map<const Vector3>(&x[offset(i) + 3]); }
  static Eigen::Map<ParameterVector> theta_hat(StateVector& x, int i) { return Eigen::Map<ParameterVector>(&x[offset(i) + 6]); }
  static Eigen::Map<const ParameterVector> theta_hat(const StateVector& x, int i) {
    return Eigen::Map<const ParameterVector>(&x[offset(i) + 6]);
  }

  int count() const { return count_; }
  long long rhs_calls() const { return rhs_calls_; }
  int fault_evaluations() const { return fault_evaluations_; }
  const VesselDynamics& dynamics() const { return dynamics_; }
  const FormationController& law() const { return law_; }

 private:
  static std::size_t offset(int i) { return static_cast<std::size_t>(i * kStatesPerVessel); }

  const Scenario& scenario_;
  FormationController law_;
  VesselDynamics dynamics_;
  int count_;
  std::vector<NeighbourTable> tables_;
  std::vector<ControllerOutput> outputs_;
  long long rhs_calls_ = 0;
  int fault_evaluations_ = 0;
};

}  // namespace

OfflineRunStats run_continuous(const Scenario& scenario, const ContinuousOptions& options,
                               RunRecorder& recorder, const ProgressFn& progress) {
  ContinuousFleet fleet(scenario);
  StateVector x = fleet.initial_state();

  // Observation grid: 1 ms for separation, every 10th point for V2, and the sample times.
  constexpr double kFineStep_s = 1e-3;
  const long long fine_count = static_cast<long long>(std::floor(scenario.duration_s / kFineStep_s + 1e-9));
  const long long sample_every = std::llround(scenario.sample_period_s / kFineStep_s);
  std::vector<double> times;
  times.reserve(static_cast<std::size_t>(fine_count + 2));
  for (long long k = 0; k <= fine_count; ++k) times.push_back(static_cast<double>(k) * kFineStep_s);
  const bool end_on_grid = std::abs(times.back() - scenario.duration_s) < 1e-12;
  if (!end_on_grid) times.push_back(scenario.duration_s);

  const ParameterVector theta_true = parameter_vector(scenario.vessel_model);
  std::vector<ControllerOutput> outputs;
  std::vector<Vector2> positions(static_cast<std::size_t>(fleet.count()));
  std::vector<VesselLyapunovInput> lyapunov_inputs(static_cast<std::size_t>(fleet.count()));
  long long observed = 0;
  OfflineRunStats stats;

  auto observe = [&](const StateVector& state, double t_s) {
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

  auto stepper = odeint::make_dense_output(options.abs_tolerance, options.rel_tolerance,
                                           odeint::runge_kutta_dopri5<StateVector>());
  stats.steps = static_cast<long long>(
      odeint::integrate_times(stepper, std::ref(fleet), x, times.begin(), times.end(), 1e-6, observe));
  stats.rhs_calls = fleet.rhs_calls();
  stats.controller_fault_ticks = fleet.fault_evaluations();
  return stats;
}

}  // namespace flotilla

// The two offline closed loops of `flotilla reproduce`: every vessel of a scenario in one
// process. Both record into a RunRecorder: trajectory rows every sample period, the fleet's
// separation on a 1 ms grid, and V2 on a 10 ms grid.
#pragma once

#include <functional>
#include <string>

#include "common/config/scenario.hpp"
#include "common/results/run_recorder.hpp"
#include "tools/reproduce/switching_integrator.hpp"

namespace flotilla {

// Called now and then with the simulated time, for progress lines.
using ProgressFn = std::function<void(double t_s)>;

// The continuous reproduction's integrator (tools/reproduce/README.md has all three measured).
enum class ContinuousIntegrator {
  kSwitching,    // dopri5 where the ODE is not stiff, exponential RK4 where it is (the default)
  kDopri5,       // explicit Dormand-Prince 5(4), dense output
  kRosenbrock4,  // linearly implicit Rosenbrock 4(3) with a finite-difference Jacobian
};

struct ContinuousOptions {
  ContinuousIntegrator integrator = ContinuousIntegrator::kSwitching;
  SwitchingOptions switching;
  double abs_tolerance = 1e-9;  // dopri5 alone; Rosenbrock4 uses its own two below
  double rel_tolerance = 1e-9;
  double rosenbrock_abs_tolerance = 1e-8;
  double rosenbrock_rel_tolerance = 1e-8;
};

struct OfflineRunStats {
  long long steps = 0;       // integrator steps (continuous) or control ticks (sampled)
  long long rhs_calls = 0;   // right-hand-side evaluations (continuous) or plant RK4 steps (sampled),
                             // those of the finite-difference Jacobians included
  long long jacobian_calls = 0;  // continuous, Rosenbrock4: Jacobians formed (each rhs_calls too)
  SwitchingCounts switching;     // continuous, the switching integrator: steps by method, switches
  int controller_fault_ticks = 0;  // evaluations with any controller fault bit
  long long saturated_steps = 0;   // sampled: vessel steps whose tau the firmware saturated
  double theta_hat_max_norm = 0.0; // sampled: the largest |Theta_hat| of any vessel at any tick
};

// The paper's continuous-time closed loop (plant + law + adaptation as one ODE), integrated by
// options.integrator with dense output (Boost.Odeint).
OfflineRunStats run_continuous(const Scenario& scenario, const ContinuousOptions& options,
                               RunRecorder& recorder, const ProgressFn& progress);

// The firmware's sampled-data law at scenario.firmware.control_rate_hz: tau held between ticks,
// the plant integrated by RK4 at scenario.plant.step_hz, and each vessel seeing its neighbours'
// states one control tick late, as over the network.
OfflineRunStats run_sampled(const Scenario& scenario, RunRecorder& recorder, const ProgressFn& progress);

}  // namespace flotilla

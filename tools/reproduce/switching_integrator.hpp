// The continuous reproduction's default integrator: Dormand-Prince 5(4) (Boost.Odeint, dense
// output) while the fleet's ODE is not stiff, and the fourth-order exponential Runge-Kutta method
// (exponential_rk4.hpp, L = every vessel's d nu_dot / d nu) while it is. The paper's run is both:
// a start-up transient of fast dynamics that needs small steps anyway, then 119 s where dopri5 is
// held at about 1.4 ms by stability alone (eigenvalues down to -2400 /s, tools/reproduce/README.md).
//
// The switch, both ways, compares the step with L's spectral radius rho: dopri5 counts as bound
// by stability when its step h has h rho >= enter_stiff (its real-axis limit is about 3.3) at two
// checks in a row; the exponential method hands back when h rho < leave_stiff at three updates of
// L in a row (dopri5 could then take its steps as stably, at a higher order).
#pragma once

#include <functional>
#include <vector>

#include "tools/reproduce/continuous_fleet.hpp"

namespace flotilla {

struct SwitchingOptions {
  double explicit_tolerance = 1e-9;     // dopri5's absolute and relative tolerance (dopri5 alone's)
  double exponential_tolerance = 3e-7;  // the exponential method's (its estimate is third order)
  int explicit_check_steps = 50;        // dopri5 steps between two stiffness checks
  int block_update_steps = 10;          // exponential steps between two updates of L
  double enter_stiff = 2.0;             // h rho at which dopri5 counts as bound by stability
  double leave_stiff = 1.0;             // h rho below which the exponential method hands back
};

struct SwitchingCounts {
  long long explicit_steps = 0;       // dopri5's accepted steps
  long long exponential_steps = 0;    // the exponential method's accepted steps
  long long exponential_rejected = 0;
  long long block_updates = 0;        // estimates of L (3 right-hand sides each)
  int switches = 0;                   // changes of method, either way
};

using ObserveFn = std::function<void(const FleetStateVector& x, double t_s)>;

// Integrates the fleet from its initial state onto `times` (ascending), calling observe at each;
// between the exponential method's steps the state is cubic Hermite (both ends' x and f).
SwitchingCounts integrate_switching(ContinuousFleet& fleet, const SwitchingOptions& options,
                                    const std::vector<double>& times, const ObserveFn& observe);

}  // namespace flotilla

// The continuous-time closed loop of the whole fleet as one ODE (plant + law + adaptation),
// in the form Boost.Odeint integrates: x' = f(x, t), x = per vessel [eta (3), nu (3),
// Theta_hat (19)]. Offline only (tools/reproduce): it counts its right-hand-side evaluations.
#pragma once

#include <cstddef>
#include <vector>

#include "common/config/scenario.hpp"
#include "firmware/control/formation_controller.hpp"
#include "model/vessel_dynamics.hpp"

namespace flotilla {

using FleetStateVector = std::vector<double>;

// Per vessel: eta (3), nu (3), Theta_hat (19).
inline constexpr int kStatesPerVessel = 6 + kParameterCount;

class ContinuousFleet {
 public:
  explicit ContinuousFleet(const Scenario& scenario);

  FleetStateVector initial_state() const;

  // Every vessel's controller at state x and time t (not counted as an evaluation).
  void evaluate(const FleetStateVector& x, double t_s, std::vector<ControllerOutput>& outputs);

  // dxdt = f(x, t): one right-hand-side evaluation.
  void operator()(const FleetStateVector& x, FleetStateVector& dxdt, double t_s);

  // The Jacobian df/dx (row-major, size() x size()) and df/dt at (x, t) by forward differences,
  // f0 = f(x, t) given. Vessel i's rate depends on its own Theta_hat only, so one perturbation of
  // parameter p in every vessel at once gives all of parameter p's columns: 6 N + 19 + 1
  // evaluations per Jacobian, each counted in rhs_calls().
  void jacobian(const FleetStateVector& x, double t_s, const FleetStateVector& f0, std::vector<double>& dfdx,
                FleetStateVector& dfdt);

  // Vessel i's d nu_dot_i / d nu, by forward differences at (x, t), f0 = f(x, t) given: 3
  // evaluations, each moving nu_k of every vessel at once by one step, so that block i (r, k) is
  // the sum over vessels j of d nu_dot_i,r / d nu_j,k: its own column and its neighbours' (those
  // about 20x smaller in the paper's fleet). Counted in rhs_calls().
  void velocity_blocks(const FleetStateVector& x, double t_s, const FleetStateVector& f0, std::vector<Matrix3>& blocks);

  static Eigen::Map<Vector3> eta(FleetStateVector& x, int i) { return Eigen::Map<Vector3>(&x[offset(i)]); }
  static Eigen::Map<const Vector3> eta(const FleetStateVector& x, int i) {
    return Eigen::Map<const Vector3>(&x[offset(i)]);
  }
  static Eigen::Map<Vector3> nu(FleetStateVector& x, int i) { return Eigen::Map<Vector3>(&x[offset(i) + 3]); }
  static Eigen::Map<const Vector3> nu(const FleetStateVector& x, int i) {
    return Eigen::Map<const Vector3>(&x[offset(i) + 3]);
  }
  static Eigen::Map<ParameterVector> theta_hat(FleetStateVector& x, int i) {
    return Eigen::Map<ParameterVector>(&x[offset(i) + 6]);
  }
  static Eigen::Map<const ParameterVector> theta_hat(const FleetStateVector& x, int i) {
    return Eigen::Map<const ParameterVector>(&x[offset(i) + 6]);
  }
  static std::size_t offset(int i) { return static_cast<std::size_t>(i * kStatesPerVessel); }

  int count() const { return count_; }
  std::size_t size() const { return static_cast<std::size_t>(count_ * kStatesPerVessel); }
  long long rhs_calls() const { return rhs_calls_; }
  int fault_evaluations() const { return fault_evaluations_; }
  const VesselDynamics& dynamics() const { return dynamics_; }
  const FormationController& law() const { return law_; }

 private:
  const Scenario& scenario_;
  FormationController law_;
  VesselDynamics dynamics_;
  int count_;
  std::vector<NeighbourTable> tables_;
  std::vector<ControllerOutput> outputs_;
  FleetStateVector perturbed_, f1_;
  long long rhs_calls_ = 0;
  int fault_evaluations_ = 0;
};

}  // namespace flotilla

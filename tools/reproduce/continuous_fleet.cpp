// The continuous-time closed loop of the whole fleet as one ODE (continuous_fleet.hpp).
#include "tools/reproduce/continuous_fleet.hpp"

#include <algorithm>
#include <cmath>

#include "firmware/control/reference.hpp"

namespace flotilla {

ContinuousFleet::ContinuousFleet(const Scenario& scenario)
    : scenario_(scenario),
      law_(scenario.controller),
      dynamics_(scenario.vessel_model, scenario.disturbance),
      count_(static_cast<int>(scenario.vessels.size())),
      tables_(scenario.vessels.size()) {}

FleetStateVector ContinuousFleet::initial_state() const {
  FleetStateVector x(size(), 0.0);
  for (int i = 0; i < count_; ++i) {
    const VesselSpec& v = scenario_.vessels[static_cast<std::size_t>(i)];
    eta(x, i) = v.initial_pose;
    nu(x, i) = v.initial_velocity;
    theta_hat(x, i) = scenario_.theta_hat_initial;
  }
  return x;
}

void ContinuousFleet::evaluate(const FleetStateVector& x, double t_s, std::vector<ControllerOutput>& outputs) {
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

void ContinuousFleet::operator()(const FleetStateVector& x, FleetStateVector& dxdt, double t_s) {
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

namespace {
// Forward-difference step for a value of magnitude |v|: sqrt(machine epsilon) relative.
double difference_step(double v) { return 1.5e-8 * std::max(1.0, std::abs(v)); }
}  // namespace

void ContinuousFleet::jacobian(const FleetStateVector& x, double t_s, const FleetStateVector& f0,
                               std::vector<double>& dfdx, FleetStateVector& dfdt) {
  const std::size_t n = size();
  dfdx.assign(n * n, 0.0);
  dfdt.resize(n);
  f1_.resize(n);
  perturbed_ = x;
  // eta and nu of each vessel: a full column each (the neighbours' laws see them).
  for (int j = 0; j < count_; ++j) {
    for (int k = 0; k < 6; ++k) {
      const std::size_t col = offset(j) + static_cast<std::size_t>(k);
      const double h = difference_step(x[col]);
      perturbed_[col] = x[col] + h;
      (*this)(perturbed_, f1_, t_s);
      perturbed_[col] = x[col];
      for (std::size_t row = 0; row < n; ++row) dfdx[row * n + col] = (f1_[row] - f0[row]) / h;
    }
  }
  // Theta_hat parameter p of every vessel at once: vessel i's rows take vessel i's column.
  for (int p = 0; p < kParameterCount; ++p) {
    std::vector<double> steps(static_cast<std::size_t>(count_));
    for (int i = 0; i < count_; ++i) {
      const std::size_t col = offset(i) + 6 + static_cast<std::size_t>(p);
      steps[static_cast<std::size_t>(i)] = difference_step(x[col]);
      perturbed_[col] = x[col] + steps[static_cast<std::size_t>(i)];
    }
    (*this)(perturbed_, f1_, t_s);
    for (int i = 0; i < count_; ++i) {
      const std::size_t col = offset(i) + 6 + static_cast<std::size_t>(p);
      perturbed_[col] = x[col];
      for (std::size_t row = offset(i); row < offset(i + 1); ++row) {
        dfdx[row * n + col] = (f1_[row] - f0[row]) / steps[static_cast<std::size_t>(i)];
      }
    }
  }
  const double ht = difference_step(t_s);
  (*this)(x, f1_, t_s + ht);
  for (std::size_t row = 0; row < n; ++row) dfdt[row] = (f1_[row] - f0[row]) / ht;
}

void ContinuousFleet::velocity_blocks(const FleetStateVector& x, double t_s, const FleetStateVector& f0,
                                      std::vector<Matrix3>& blocks) {
  blocks.resize(static_cast<std::size_t>(count_));
  f1_.resize(size());
  for (int k = 0; k < 3; ++k) {
    // One step for every vessel's nu_k, so that each block takes the plain sum of the fleet's columns.
    double largest = 0.0;
    for (int i = 0; i < count_; ++i) largest = std::max(largest, std::abs(x[offset(i) + 3 + static_cast<std::size_t>(k)]));
    const double h = difference_step(largest);
    perturbed_ = x;
    for (int i = 0; i < count_; ++i) perturbed_[offset(i) + 3 + static_cast<std::size_t>(k)] += h;
    (*this)(perturbed_, f1_, t_s);
    for (int i = 0; i < count_; ++i) {
      for (int r = 0; r < 3; ++r) {
        const std::size_t row = offset(i) + 3 + static_cast<std::size_t>(r);
        blocks[static_cast<std::size_t>(i)](r, k) = (f1_[row] - f0[row]) / h;
      }
    }
  }
}

}  // namespace flotilla

// The Lyapunov function V2 of control-law.md section 3, evaluated for a whole fleet from the
// controllers' diagnostics and the true model (offline only: a vessel never knows Theta).
#pragma once

#include <vector>

#include "firmware/control/formation_controller.hpp"

namespace flotilla {

struct VesselLyapunovInput {
  ControllerDiagnostics diagnostics;
  ParameterVector theta_hat = ParameterVector::Zero();
};

// V2 = sum_i [0.5 z1^T z1 + 0.5 sum_j U_ob,ij + 0.5 sigma^T M sigma
//             + 0.5 (Theta - Theta_hat)^T Gamma^-1 (Theta - Theta_hat)] + N (eps/alpha) e^(-alpha t)
double fleet_lyapunov(const std::vector<VesselLyapunovInput>& vessels, const ControllerConfig& config,
                      const Matrix3& mass, const ParameterVector& theta_true, double t_s);

}  // namespace flotilla

#include "tools/reproduce/fleet_lyapunov.hpp"

#include <cmath>

namespace flotilla {

double fleet_lyapunov(const std::vector<VesselLyapunovInput>& vessels, const ControllerConfig& config,
                      const Matrix3& mass, const ParameterVector& theta_true, double t_s) {
  double v2 = 0.0;
  for (const VesselLyapunovInput& v : vessels) {
    const ControllerDiagnostics& d = v.diagnostics;
    const ParameterVector tilde = theta_true - v.theta_hat;
    v2 += 0.5 * d.z1.squaredNorm() + 0.5 * d.potential_sum + 0.5 * d.sigma.dot(mass * d.sigma) +
          0.5 * tilde.dot(tilde.cwiseQuotient(config.gains.gamma));
  }
  if (config.robust.enabled && config.robust.alpha_per_s > 0.0) {
    v2 += static_cast<double>(vessels.size()) * (config.robust.epsilon_w / config.robust.alpha_per_s) *
          std::exp(-config.robust.alpha_per_s * t_s);
  }
  return v2;
}

}  // namespace flotilla

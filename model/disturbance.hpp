// The environmental disturbance of the paper's eq. (37): an earth-frame force
//   f(t) = [ sum_k (b_k + a_k sin(c_k t)), 0, 0 ],   tau_d = J^T(psi) f(t).
#pragma once

#include <array>

#include "model/kinematics.hpp"

namespace flotilla {

struct DisturbanceTerm {
  double bias_n = 0.0;
  double amplitude_n = 0.0;
  double frequency_radps = 0.0;
};

struct DisturbanceSpec {
  static constexpr int kMaxTerms = 4;
  std::array<DisturbanceTerm, kMaxTerms> earth_force_x_terms{};
  int term_count = 0;
};

// Earth-frame surge-direction force f_x(t).
double disturbance_earth_force_x_n(const DisturbanceSpec& spec, double t_s) noexcept;

// Body-frame disturbance tau_d = J^T(psi) [f_x(t), 0, 0].
Vector3 disturbance_body_force(const DisturbanceSpec& spec, double t_s, double heading_rad) noexcept;

}  // namespace flotilla

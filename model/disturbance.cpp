#include "model/disturbance.hpp"

#include <cmath>

#include "model/portable_math.hpp"

namespace flotilla {

double disturbance_earth_force_x_n(const DisturbanceSpec& spec, double t_s) noexcept {
  double force_n = 0.0;
  for (int k = 0; k < spec.term_count; ++k) {
    const DisturbanceTerm& term = spec.earth_force_x_terms[static_cast<std::size_t>(k)];
    force_n += term.bias_n + term.amplitude_n * pmath::sin(term.frequency_radps * t_s);
  }
  return force_n;
}

Vector3 disturbance_body_force(const DisturbanceSpec& spec, double t_s, double heading_rad) noexcept {
  const Vector3 earth_force(disturbance_earth_force_x_n(spec, t_s), 0.0, 0.0);
  return rotation_body_to_earth(heading_rad).transpose() * earth_force;
}

}  // namespace flotilla

#include "firmware/control/formation_potential.hpp"

namespace flotilla {

PotentialValue evaluate_potential(const PotentialSpec& spec, double u, double desired_u) noexcept {
  PotentialValue p;
  switch (spec.kind) {
    case PotentialKind::kGlobal: {
      const double inv_l2 = 1.0 / (desired_u * desired_u);
      p.value = 1.0 / u + u * inv_l2;
      p.first = -1.0 / (u * u) + inv_l2;
      p.second = 2.0 / (u * u * u);
      break;
    }
    case PotentialKind::kLocal: {
      const double ur = 0.5 * spec.sensing_radius_m * spec.sensing_radius_m;
      if (u >= ur) break;  // flat beyond the sensing radius
      const double a = ur - u;
      const double b = 2.0 * u + ur;
      const double scale = 1.0 / (ur * ur);
      p.value = scale * a * a * a / u;
      p.first = -scale * a * a * b / (u * u);
      p.second = scale * (2.0 * a * b / (u * u) - 2.0 * a * a / (u * u) + 2.0 * a * a * b / (u * u * u));
      break;
    }
  }
  return p;
}

}  // namespace flotilla

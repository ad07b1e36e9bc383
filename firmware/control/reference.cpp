#include "firmware/control/reference.hpp"

#include <cmath>

#include "model/portable_math.hpp"

namespace flotilla {

PathPoint evaluate_path(const ReferenceSpec& spec, double t_s) noexcept {
  PathPoint point;
  switch (spec.kind) {
    case ReferenceKind::kSinusoid: {
      const double w = spec.angular_frequency_radps;
      const double a = spec.amplitude_m;
      const double s = pmath::sin(w * t_s);
      const double c = pmath::cos(w * t_s);
      point.position_m = spec.origin_m + Vector2(spec.speed_mps * t_s, a * s);
      point.velocity_mps = Vector2(spec.speed_mps, a * w * c);
      point.acceleration_mps2 = Vector2(0.0, -a * w * w * s);
      point.jerk_mps3 = Vector2(0.0, -a * w * w * w * c);
      break;
    }
    case ReferenceKind::kStraightLine: {
      const Vector2 direction(pmath::cos(spec.course_rad), pmath::sin(spec.course_rad));
      point.position_m = spec.origin_m + spec.speed_mps * t_s * direction;
      point.velocity_mps = spec.speed_mps * direction;
      break;
    }
    case ReferenceKind::kCircle: {
      const double w = spec.angular_frequency_radps;
      const double rad = spec.radius_m;
      const double s = pmath::sin(w * t_s);
      const double c = pmath::cos(w * t_s);
      point.position_m = spec.origin_m + rad * Vector2(s, -c);
      point.velocity_mps = rad * w * Vector2(c, s);
      point.acceleration_mps2 = rad * w * w * Vector2(-s, c);
      point.jerk_mps3 = rad * w * w * w * Vector2(-c, -s);
      break;
    }
  }
  return point;
}

ReferenceState evaluate_reference(const ReferenceSpec& spec, double t_s) noexcept {
  const PathPoint p = evaluate_path(spec, t_s);
  const Vector2& v = p.velocity_mps;
  const Vector2& a = p.acceleration_mps2;
  const Vector2& j = p.jerk_mps3;
  // psi_d = atan2(vy, vx); psi_d_dot = n / q with n = vx ay - vy ax, q = |v|^2.
  const double n = v(0) * a(1) - v(1) * a(0);
  const double q = v.squaredNorm();
  const double n_dot = v(0) * j(1) - v(1) * j(0);
  const double q_dot = 2.0 * v.dot(a);

  ReferenceState ref;
  ref.eta_d << p.position_m, pmath::atan2(v(1), v(0));
  ref.eta_d_dot << v, n / q;
  ref.eta_d_ddot << a, (n_dot * q - n * q_dot) / (q * q);
  return ref;
}

ReferenceState reference_for_offset(const ReferenceState& origin, const Vector2& offset_m) noexcept {
  ReferenceState ref = origin;
  ref.eta_d.head<2>() += offset_m;
  return ref;
}

}  // namespace flotilla

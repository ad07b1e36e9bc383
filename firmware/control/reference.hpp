// The common reference p_od(t) of the formation, its heading psi_d = atan2(y_od', x_od') and
// their time derivatives, and each vessel's reference eta_di = [p_od + l_i; psi_d].
// Smooth references only (derivatives up to the third of p_od exist). Pure, no heap.
#pragma once

#include "model/kinematics.hpp"

namespace flotilla {

enum class ReferenceKind {
  kSinusoid,      // p_od = p0 + [speed t, amplitude sin(omega t)]  (the paper's Section IV)
  kStraightLine,  // p_od = p0 + speed [cos(course), sin(course)] t
  kCircle,        // p_od = centre + radius [sin(omega t), -cos(omega t)]  (counter-clockwise for omega > 0)
};

struct ReferenceSpec {
  ReferenceKind kind = ReferenceKind::kSinusoid;
  Vector2 origin_m = Vector2::Zero();   // p0, or the circle's centre
  double speed_mps = 0.1 * 1.4142135623730951;  // sinusoid: along x; straight line: along the course
  double amplitude_m = 10.0;            // sinusoid
  double angular_frequency_radps = 0.1; // sinusoid and circle
  double course_rad = 0.0;              // straight line
  double radius_m = 10.0;               // circle
};

// p_od and its first three time derivatives.
struct PathPoint {
  Vector2 position_m = Vector2::Zero();
  Vector2 velocity_mps = Vector2::Zero();
  Vector2 acceleration_mps2 = Vector2::Zero();
  Vector2 jerk_mps3 = Vector2::Zero();
};

// eta_d and its first two time derivatives (the same rates for every vessel of the formation).
struct ReferenceState {
  Pose eta_d = Pose::Zero();
  Vector3 eta_d_dot = Vector3::Zero();
  Vector3 eta_d_ddot = Vector3::Zero();
};

PathPoint evaluate_path(const ReferenceSpec& spec, double t_s) noexcept;

// The reference of the formation's origin (offset l = 0): [p_od; psi_d] and its derivatives.
ReferenceState evaluate_reference(const ReferenceSpec& spec, double t_s) noexcept;

// The reference of a vessel with formation offset l_i (earth frame, m).
ReferenceState reference_for_offset(const ReferenceState& origin, const Vector2& offset_m) noexcept;

}  // namespace flotilla

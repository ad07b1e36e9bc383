// Tests of the reference: p_od(t) and psi_d(t) derivatives by finite differences, for every kind.
#include <gtest/gtest.h>

#include <cmath>

#include "firmware/control/reference.hpp"

namespace flotilla {
namespace {

constexpr double kStep_s = 1e-5;
constexpr double kDerivativeTolerance = 1e-6;

std::vector<ReferenceSpec> all_kinds() {
  ReferenceSpec sinusoid;  // the paper's defaults
  ReferenceSpec line;
  line.kind = ReferenceKind::kStraightLine;
  line.speed_mps = 0.3;
  line.course_rad = 0.6;
  line.origin_m = Vector2(1.0, -2.0);
  ReferenceSpec circle;
  circle.kind = ReferenceKind::kCircle;
  circle.radius_m = 12.0;
  circle.angular_frequency_radps = 0.05;
  circle.origin_m = Vector2(-3.0, 4.0);
  return {sinusoid, line, circle};
}

TEST(Reference, PaperSinusoidMatchesSectionIV) {
  const ReferenceSpec spec;
  for (const double t : {0.0, 7.0, 33.3, 120.0}) {
    const ReferenceState ref = evaluate_reference(spec, t);
    EXPECT_NEAR(ref.eta_d(0), 0.1 * std::sqrt(2.0) * t, 1e-12);
    EXPECT_NEAR(ref.eta_d(1), 10.0 * std::sin(0.1 * t), 1e-12);
    EXPECT_NEAR(ref.eta_d(2), std::atan2(std::cos(0.1 * t), 0.1 * std::sqrt(2.0)), 1e-12);
  }
}

TEST(Reference, DerivativesMatchFiniteDifferencesForEveryKind) {
  for (const ReferenceSpec& spec : all_kinds()) {
    for (const double t : {0.5, 13.0, 47.2, 101.0}) {
      // GIVEN the reference at t - h, t, t + h
      const ReferenceState before = evaluate_reference(spec, t - kStep_s);
      const ReferenceState now = evaluate_reference(spec, t);
      const ReferenceState after = evaluate_reference(spec, t + kStep_s);
      // WHEN differentiated numerically (heading difference wrapped)
      Vector3 numeric_rate = (after.eta_d - before.eta_d) / (2.0 * kStep_s);
      numeric_rate(2) = wrap_angle_rad(after.eta_d(2) - before.eta_d(2)) / (2.0 * kStep_s);
      const Vector3 numeric_accel = (after.eta_d_dot - before.eta_d_dot) / (2.0 * kStep_s);
      // THEN eta_d_dot and eta_d_ddot agree
      EXPECT_LT((numeric_rate - now.eta_d_dot).cwiseAbs().maxCoeff(), kDerivativeTolerance)
          << "kind " << static_cast<int>(spec.kind) << " t " << t;
      EXPECT_LT((numeric_accel - now.eta_d_ddot).cwiseAbs().maxCoeff(), kDerivativeTolerance)
          << "kind " << static_cast<int>(spec.kind) << " t " << t;
      // AND the jerk used for psi_d_ddot is the derivative of the acceleration
      const PathPoint pb = evaluate_path(spec, t - kStep_s), pa = evaluate_path(spec, t + kStep_s);
      const Vector2 numeric_jerk = (pa.acceleration_mps2 - pb.acceleration_mps2) / (2.0 * kStep_s);
      EXPECT_LT((numeric_jerk - evaluate_path(spec, t).jerk_mps3).cwiseAbs().maxCoeff(), kDerivativeTolerance);
    }
  }
}

TEST(Reference, OffsetShiftsOnlyThePosition) {
  const ReferenceState origin = evaluate_reference(ReferenceSpec{}, 12.0);
  const ReferenceState shifted = reference_for_offset(origin, Vector2(3.0, 2.0));
  EXPECT_NEAR(shifted.eta_d(0) - origin.eta_d(0), 3.0, 1e-12);
  EXPECT_NEAR(shifted.eta_d(1) - origin.eta_d(1), 2.0, 1e-12);
  EXPECT_EQ(shifted.eta_d(2), origin.eta_d(2));
  EXPECT_EQ(shifted.eta_d_dot, origin.eta_d_dot);
  EXPECT_EQ(shifted.eta_d_ddot, origin.eta_d_ddot);
}

}  // namespace
}  // namespace flotilla

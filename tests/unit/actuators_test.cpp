// Tests of the thrusters' model (model/actuators) and of the sampled-data law's survival of
// them (firmware/control/formation_controller: output saturation, adaptation frozen while
// saturated, projection of Theta_hat, the re-entry ramp).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "firmware/control/formation_controller.hpp"

namespace flotilla {
namespace {

constexpr double kExact = 0.0;
constexpr double kDerivativeStepS = 1e-5;        // central differences of the shaped reference
constexpr double kDerivativeTolerance = 1e-6;    // relative to the derivative's scale
const ActuatorLimits kLimits{true, Vector3(20.0, 20.0, 5.0), Vector3::Zero()};

// ---- actuators -------------------------------------------------------------------------------

TEST(Actuators, SaturationClampsEachAxisAndNamesIt) {
  SaturatedAxes clamped = 0;
  EXPECT_EQ(saturate(kLimits, Vector3(25.0, -3.0, -6.0), clamped), Vector3(20.0, -3.0, -5.0));
  EXPECT_EQ(clamped, 0x01 | 0x04);
  EXPECT_EQ(saturate(kLimits, Vector3(20.0, -20.0, 5.0), clamped), Vector3(20.0, -20.0, 5.0));
  EXPECT_EQ(clamped, 0);
}

TEST(Actuators, DisabledLimitsDeliverEveryFiniteTauAndNoneGivesNaN) {
  SaturatedAxes clamped = 0;
  const ActuatorLimits unbounded{};
  EXPECT_FALSE(unbounded.enabled);
  EXPECT_EQ(saturate(unbounded, Vector3(5e5, -5e5, 1e4), clamped), Vector3(5e5, -5e5, 1e4));
  EXPECT_EQ(clamped, 0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const ActuatorLimits& limits : {unbounded, kLimits}) {
    EXPECT_EQ(saturate(limits, Vector3(1.0, nan, 0.0), clamped), Vector3::Zero());
    EXPECT_EQ(clamped, 0x07);
  }
}

TEST(Actuators, TheRateLimitRampsTheDeliveredThrustAndAnUnlimitedAxisDeliversAtOnce) {
  // GIVEN a 10 N/s rate limit on surge only
  ActuatorState thrusters(ActuatorLimits{true, Vector3(20.0, 20.0, 5.0), Vector3(10.0, 0.0, 0.0)});
  // WHEN 30 N surge and 4 N sway are asked
  EXPECT_EQ(thrusters.command(Vector3(30.0, 4.0, 0.0)), 0x01);
  // THEN sway is there at once, surge climbs 10 N/s towards its 20 N limit
  EXPECT_EQ(thrusters.delivered()(1), 4.0);
  EXPECT_EQ(thrusters.delivered()(0), 0.0);
  for (int k = 0; k < 1000; ++k) thrusters.step(0.001);
  EXPECT_NEAR(thrusters.delivered()(0), 10.0, 1e-9);
  for (int k = 0; k < 2000; ++k) thrusters.step(0.001);
  EXPECT_EQ(thrusters.delivered()(0), 20.0);
  EXPECT_EQ(thrusters.commanded()(0), 30.0);
  thrusters.cut();
  EXPECT_TRUE(thrusters.delivered().isZero(kExact));
}

// ---- the sampled-data law against real actuators ---------------------------------------------

ControllerConfig firmware_config() {
  ControllerConfig config;
  config.virtual_control = VirtualControl::kBounded;
  config.output_limits = kLimits;
  config.adaptation = AdaptationSpec{120.0, true};
  config.reentry = ReentrySpec{true, 0.5, 0.1, 0.5, 0.5, 1.0, 20.0};
  return config;
}

// A vessel `distance_m` from its slot on the paper's path, at rest, heading 0.
ControllerInput input_at(double t_s, double distance_m) {
  ControllerInput in;
  in.t_s = t_s;
  in.vessel_id = 1;
  in.offset_m = Vector2(3.0, 2.0);
  in.reference = reference_for_offset(evaluate_reference(ReferenceSpec{}, t_s), in.offset_m);
  in.eta = in.reference.eta_d + Vector3(distance_m, 0.0, -in.reference.eta_d(2));
  in.nu = BodyVelocity::Zero();
  return in;
}

TEST(SampledLawSurvival, ItsOutputNeverLeavesTheActuatorLimitsAndItDoesNotAdaptWhileSaturated) {
  // GIVEN the law without a re-entry ramp, 5 m from its slot (it asks far more than 20 N)
  ControllerConfig config = firmware_config();
  config.reentry.enabled = false;
  SampledFormationController law(config, ParameterVector::Zero());
  // WHEN it steps
  const ControllerOutput out = law.step(input_at(0.0, 5.0), 0.01);
  // THEN its tau is the saturated one, the unsaturated one is reported, and Theta_hat did not move
  EXPECT_GT(out.diagnostics.tau_unsaturated_n.cwiseAbs().maxCoeff(), 20.0);
  EXPECT_LE(out.tau_n.cwiseAbs().maxCoeff(), 20.0);
  EXPECT_LE(std::abs(out.tau_n(2)), 5.0);
  EXPECT_NE(out.diagnostics.saturated_axes, 0);
  EXPECT_TRUE(out.diagnostics.adaptation_frozen);
  EXPECT_TRUE(law.theta_hat().isZero(kExact));
  // AND without the freeze it would have adapted (the freeze is what kept it still)
  config.adaptation.freeze_when_saturated = false;
  SampledFormationController adapting(config, ParameterVector::Zero());
  adapting.step(input_at(0.0, 5.0), 0.01);
  EXPECT_GT(adapting.theta_hat().norm(), 0.0);
}

TEST(SampledLawSurvival, TheEstimateStaysOnItsBallHoweverLongTheErrorLasts) {
  // GIVEN no freeze and a small ball, and an error the thrusters never remove (the plant is not
  // simulated: the same state every step, as with a lost thruster axis)
  ControllerConfig config = firmware_config();
  config.adaptation = AdaptationSpec{3.0, false};
  config.reentry.enabled = false;
  SampledFormationController law(config, ParameterVector::Constant(10.0));  // starts outside: projected
  EXPECT_NEAR(law.theta_hat().norm(), 3.0, 1e-12);
  ControllerInput in = input_at(0.0, 0.5);
  in.nu = BodyVelocity(0.3, 0.1, 0.05);
  bool projected = false;
  for (int k = 0; k < 20000; ++k) projected = law.step(in, 0.01).diagnostics.theta_hat_projected || projected;
  EXPECT_TRUE(projected);
  EXPECT_LE(law.theta_hat().norm(), 3.0 * (1.0 + 1e-12));
  // AND without projection the same run leaves the ball far behind (the test can fail)
  config.adaptation.theta_hat_max_norm = 0.0;
  SampledFormationController free_law(config, ParameterVector::Zero());
  for (int k = 0; k < 20000; ++k) free_law.step(in, 0.01);
  EXPECT_GT(free_law.theta_hat().norm(), 30.0);
}

TEST(SampledLawSurvival, ReentryStartsWithPsiAndSigmaAtZeroAndTheThrustWithinTheLimitsWherePlainStartSaturates) {
  // GIVEN a vessel 5 m from its slot, at rest, heading 0 (the reference heads about 1.43 rad)
  const ControllerInput in = input_at(0.0, 5.0);
  ControllerConfig plain = firmware_config();
  plain.reentry.enabled = false;
  SampledFormationController without_ramp(plain, ParameterVector::Zero());
  SampledFormationController with_ramp(firmware_config(), ParameterVector::Zero());
  // WHEN each takes its first step
  const ControllerOutput a = without_ramp.step(in, 0.01);
  const ControllerOutput b = with_ramp.step(in, 0.01);
  // THEN the plain start saturates, the re-entry starts from zero error and asks no thrust
  EXPECT_NE(a.diagnostics.saturated_axes, 0);
  EXPECT_LT(b.diagnostics.psi.norm(), 1e-12);
  EXPECT_LT(b.diagnostics.sigma.norm(), 1e-12);
  EXPECT_LT(b.tau_n.norm(), 1e-9);  // Theta_hat = 0: no feed-forward either
  EXPECT_EQ(b.diagnostics.saturated_axes, 0);
  EXPECT_EQ(with_ramp.reentries(), 1u);
  EXPECT_GT(b.diagnostics.reentry_left_s, 10.0);  // 5 m at 0.1 m/s^2 and 0.5 m/s takes time
  EXPECT_LE(b.diagnostics.reentry_left_s, 20.0);
}

TEST(SampledLawSurvival, TheShapedReferenceIsContinuousItsDerivativesAreConsistentAndItEndsOnTheTrueOne) {
  // GIVEN a ramp from a position, heading and velocity offset
  const ReentrySpec spec{true, 0.5, 0.1, 0.5, 0.5, 1.0, 20.0};
  const ReentryRamp ramp = make_reentry_ramp(spec, 3.0, Vector3(2.0, -1.0, 0.8), Vector3(-0.2, 0.5, 0.1));
  EXPECT_GT(ramp.end_s(), 3.0 + spec.min_duration_s);
  EXPECT_LE(ramp.end_s(), 3.0 + spec.max_duration_s);
  const ReferenceSpec path{};
  auto shaped = [&](double t) { return ramp.shape(evaluate_reference(path, t), t); };
  // THEN at its start it is offset by c0 with the velocity offset c1
  const ReferenceState true_start = evaluate_reference(path, 3.0);
  EXPECT_NEAR((shaped(3.0).eta_d - true_start.eta_d - Vector3(2.0, -1.0, 0.8)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((shaped(3.0).eta_d_dot - true_start.eta_d_dot - Vector3(-0.2, 0.5, 0.1)).norm(), 0.0, 1e-12);
  // AND its derivatives are those of its value (central differences along the ramp)
  for (double t = 3.05; t < ramp.end_s(); t += 0.37) {
    SCOPED_TRACE(t);
    const ReferenceState here = shaped(t), before = shaped(t - kDerivativeStepS), after = shaped(t + kDerivativeStepS);
    const Vector3 d_eta = (after.eta_d - before.eta_d) / (2.0 * kDerivativeStepS);
    const Vector3 d_rate = (after.eta_d_dot - before.eta_d_dot) / (2.0 * kDerivativeStepS);
    EXPECT_LE((d_eta - here.eta_d_dot).norm(), kDerivativeTolerance * (1.0 + here.eta_d_dot.norm()));
    EXPECT_LE((d_rate - here.eta_d_ddot).norm(), kDerivativeTolerance * (1.0 + here.eta_d_ddot.norm()) * 10.0);
  }
  // AND it ends on the true reference, and stays there
  for (double t : {ramp.end_s() - 1e-9, ramp.end_s(), ramp.end_s() + 5.0}) {
    const ReferenceState truth = evaluate_reference(path, t);
    EXPECT_NEAR((shaped(t).eta_d - truth.eta_d).norm(), 0.0, 1e-9);
    EXPECT_NEAR((shaped(t).eta_d_dot - truth.eta_d_dot).norm(), 0.0, 1e-6);
  }
}

TEST(SampledLawSurvival, ARequestedReentryRampsAgainFromWhereTheVesselIsThen) {
  SampledFormationController law(firmware_config(), ParameterVector::Zero());
  law.step(input_at(0.0, 0.0), 0.01);
  EXPECT_EQ(law.reentries(), 1u);
  for (int k = 1; k < 100; ++k) law.step(input_at(0.01 * k, 0.0), 0.01);
  EXPECT_EQ(law.reentries(), 1u);  // no gap, no new ramp
  // WHEN the executive says the law was not flown (failsafe) and the vessel is 3 m off
  law.request_reentry();
  const ControllerOutput out = law.step(input_at(5.0, 3.0), 0.01);
  // THEN a new ramp starts there, from zero error
  EXPECT_EQ(law.reentries(), 2u);
  EXPECT_LT(out.diagnostics.psi.norm(), 1e-12);
  EXPECT_GT(out.diagnostics.reentry_left_s, 1.0);
}

TEST(SampledLawSurvival, AReentryDuringARampShapesOnTopOfItInsteadOfStartingTheLongRampAgain) {
  // GIVEN a vessel 5 m off at t = 0 (a long ramp) that at t = 2 s is exactly on its shaped
  // reference, with its velocity, when a short failsafe ends (a re-entry is requested)
  SampledFormationController law(firmware_config(), ParameterVector::Zero());
  law.step(input_at(0.0, 5.0), 0.01);
  const ReferenceSpec path{};
  const double t_s = 2.0;
  auto true_reference = [&](double t) { return reference_for_offset(evaluate_reference(path, t), Vector2(3.0, 2.0)); };
  const ReferenceState before = law.shaped_reference(true_reference(t_s), t_s);
  ControllerInput in = input_at(t_s, 0.0);
  in.eta = before.eta_d;
  in.nu = rotation_body_to_earth(in.eta(2)).transpose() * before.eta_d_dot;
  law.request_reentry();
  const ControllerOutput out = law.step(in, 0.01);
  EXPECT_EQ(law.reentries(), 2u);
  EXPECT_LT(out.diagnostics.psi.norm(), 1e-9);
  // THEN the reference it follows from then on is the one it was following (the new ramp is
  // empty), not a new 5 m ramp from the true reference
  for (double t = t_s; t < t_s + 15.0; t += 0.5) {
    SCOPED_TRACE(t);
    SampledFormationController fresh(firmware_config(), ParameterVector::Zero());
    fresh.step(input_at(0.0, 5.0), 0.01);  // the same first ramp, never re-entered
    EXPECT_NEAR((law.shaped_reference(true_reference(t), t).eta_d - fresh.shaped_reference(true_reference(t), t).eta_d).norm(),
                0.0, 1e-9);
  }
  // AND a third re-entry at once starts afresh from the true reference (at most two layers)
  law.request_reentry();
  in = input_at(t_s + 0.01, 0.0);
  in.eta = in.reference.eta_d + Vector3(1.0, 0.0, 0.0);
  law.step(in, 0.01);
  const ReferenceState third = law.shaped_reference(true_reference(in.t_s), in.t_s);
  EXPECT_NEAR((third.eta_d - in.eta).head<2>().norm(), 0.0, 1e-9);
}

}  // namespace
}  // namespace flotilla

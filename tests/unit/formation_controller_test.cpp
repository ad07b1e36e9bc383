// Tests of the formation controller and its potentials: derivatives by finite differences,
// the fleet-wide cancellation of the pair terms, and the fault paths.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "firmware/control/formation_controller.hpp"

namespace flotilla {
namespace {

constexpr double kStep = 1e-6;
constexpr double kFdTolerance = 1e-5;  // relative to the magnitude of the derivative

double relative_error(const Vector3& numeric, const Vector3& analytic) {
  return (numeric - analytic).cwiseAbs().maxCoeff() / (1.0 + analytic.cwiseAbs().maxCoeff());
}

std::vector<PotentialSpec> potential_variants() {
  PotentialSpec global;
  PotentialSpec global_heading;
  global_heading.include_heading = true;
  PotentialSpec local;
  local.kind = PotentialKind::kLocal;
  local.sensing_radius_m = 3.0;
  return {global, global_heading, local};
}

// U_ob of vessel i against one neighbour, as a function of eta_i.
double pair_potential(const PotentialSpec& spec, const Pose& eta_i, const Pose& eta_j, double desired_u) {
  const double w = spec.include_heading ? 1.0 : 0.0;
  const Vector3 g(eta_i(0) - eta_j(0), eta_i(1) - eta_j(1), w * wrap_angle_rad(eta_i(2) - eta_j(2)));
  return evaluate_potential(spec, 0.5 * g.squaredNorm(), desired_u).value;
}

TEST(Potential, FirstAndSecondDerivativesMatchFiniteDifferences) {
  for (const PotentialSpec& spec : potential_variants()) {
    const double desired_u = 0.5 * 20.0;
    for (const double u : {0.3, 1.1, 2.5, 4.0, 9.0, 30.0}) {
      const PotentialValue p = evaluate_potential(spec, u, desired_u);
      const PotentialValue lo = evaluate_potential(spec, u - kStep, desired_u);
      const PotentialValue hi = evaluate_potential(spec, u + kStep, desired_u);
      EXPECT_NEAR((hi.value - lo.value) / (2 * kStep), p.first, kFdTolerance * (1 + std::abs(p.first))) << u;
      EXPECT_NEAR((hi.first - lo.first) / (2 * kStep), p.second, kFdTolerance * (1 + std::abs(p.second))) << u;
    }
  }
}

TEST(Potential, GlobalHasItsMinimumAtTheDesiredSpacingAndLocalIsFlatBeyondRadius) {
  const PotentialSpec global;
  EXPECT_NEAR(evaluate_potential(global, 10.0, 10.0).first, 0.0, 1e-15);
  EXPECT_GT(evaluate_potential(global, 1e-4, 10.0).value, 1e3);  // infinite at contact
  PotentialSpec local;
  local.kind = PotentialKind::kLocal;
  local.sensing_radius_m = 3.0;
  const double ur = 4.5;
  const PotentialValue beyond = evaluate_potential(local, ur + 0.1, 10.0);
  EXPECT_EQ(beyond.value, 0.0);
  EXPECT_EQ(beyond.first, 0.0);
  const PotentialValue edge = evaluate_potential(local, ur - 1e-9, 10.0);  // C2 at the radius
  EXPECT_NEAR(edge.value, 0.0, 1e-12);
  EXPECT_NEAR(edge.first, 0.0, 1e-9);
  EXPECT_NEAR(edge.second, 0.0, 1e-6);
  EXPECT_GT(evaluate_potential(local, 1e-4, 10.0).value, 1e3);
}

TEST(Potential, GradientAndHessianInEtaMatchFiniteDifferences) {
  // GIVEN vessel i and a neighbour j, WHEN U_ob is differentiated in eta_i numerically,
  // THEN the gradient is U' g and the Hessian U' E + U'' g g^T.
  const Pose eta_j(1.0, -0.5, 0.3);
  const Pose eta_i(2.2, 0.4, -0.2);
  for (const PotentialSpec& spec : potential_variants()) {
    const double desired_u = 0.5 * 8.0;
    const double w = spec.include_heading ? 1.0 : 0.0;
    const Vector3 g(eta_i(0) - eta_j(0), eta_i(1) - eta_j(1), w * (eta_i(2) - eta_j(2)));
    const PotentialValue p = evaluate_potential(spec, 0.5 * g.squaredNorm(), desired_u);
    const Vector3 gradient = p.first * g;
    const Matrix3 e = Vector3(1.0, 1.0, w).asDiagonal();
    const Matrix3 hessian = p.first * e + p.second * g * g.transpose();
    constexpr double h = 1e-5;
    for (int a = 0; a < 3; ++a) {
      const Vector3 da = h * Vector3::Unit(a);
      const double numeric_grad =
          (pair_potential(spec, eta_i + da, eta_j, desired_u) - pair_potential(spec, eta_i - da, eta_j, desired_u)) / (2 * h);
      EXPECT_NEAR(numeric_grad, gradient(a), 1e-6 * (1 + std::abs(gradient(a))));
      for (int b = 0; b < 3; ++b) {
        const Vector3 db = h * Vector3::Unit(b);
        const double numeric_hess = (pair_potential(spec, eta_i + da + db, eta_j, desired_u) -
                                     pair_potential(spec, eta_i + da - db, eta_j, desired_u) -
                                     pair_potential(spec, eta_i - da + db, eta_j, desired_u) +
                                     pair_potential(spec, eta_i - da - db, eta_j, desired_u)) /
                                    (4 * h * h);
        EXPECT_NEAR(numeric_hess, hessian(a, b), 1e-4 * (1 + std::abs(hessian(a, b))));
      }
    }
  }
}

// A small fleet with random states near a formation.
struct FleetFixture {
  std::vector<std::int32_t> ids{1, 2, 3, 4, 5};
  std::vector<Vector2> offsets{{3, 2}, {1, -2}, {-3, -2}, {-1, 2}, {0, 5}};
  std::vector<Pose> eta;
  std::vector<BodyVelocity> nu;
  ReferenceSpec reference;

  explicit FleetFixture(unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> jitter(-0.8, 0.8);
    for (std::size_t i = 0; i < ids.size(); ++i) {
      eta.emplace_back(offsets[i](0) + 5.0 + jitter(rng), offsets[i](1) + jitter(rng), 0.5 * jitter(rng));
      nu.emplace_back(jitter(rng), 0.5 * jitter(rng), jitter(rng));
    }
  }

  NeighbourTable table_for(std::size_t i, const std::vector<Pose>& etas) const {
    NeighbourTable table;
    for (std::size_t j = 0; j < ids.size(); ++j) {
      if (j != i) table.upsert(NeighbourEntry{ids[j], etas[j], nu[j], offsets[j], 0.0});
    }
    return table;
  }

  ControllerOutput evaluate(const FormationController& law, std::size_t i, double t, const std::vector<Pose>& etas,
                            const ParameterVector& theta_hat = ParameterVector::Zero()) const {
    const NeighbourTable table = table_for(i, etas);
    ControllerInput in;
    in.t_s = t;
    in.vessel_id = ids[i];
    in.eta = etas[i];
    in.nu = nu[i];
    in.offset_m = offsets[i];
    in.reference = reference_for_offset(evaluate_reference(reference, t), offsets[i]);
    in.neighbours = &table;
    return law.compute(in, theta_hat);
  }

  // All poses moved along their rates eta_dot = J(psi) nu by dt.
  std::vector<Pose> advanced(double dt) const {
    std::vector<Pose> out;
    for (std::size_t i = 0; i < ids.size(); ++i) out.push_back(eta[i] + dt * rotation_body_to_earth(eta[i](2)) * nu[i]);
    return out;
  }
};

std::vector<ControllerConfig> controller_variants() {
  std::vector<ControllerConfig> out;
  for (const PotentialSpec& potential : potential_variants()) {
    for (const VirtualControl virtual_control : {VirtualControl::kUnbounded, VirtualControl::kBounded}) {
      for (const SigmaForm sigma_form : {SigmaForm::kBody, SigmaForm::kFaithful}) {
        ControllerConfig c;
        c.potential = potential;
        c.virtual_control = virtual_control;
        c.sigma_form = sigma_form;
        if (potential.kind == PotentialKind::kLocal) c.potential.sensing_radius_m = 3.0;
        out.push_back(c);
      }
    }
  }
  return out;
}

TEST(FormationController, PsiDotAndAlpha1DotMatchFiniteDifferences) {
  const FleetFixture fleet(3);
  constexpr double t = 17.0;
  for (const ControllerConfig& config : controller_variants()) {
    const FormationController law(config);
    for (std::size_t i = 0; i < fleet.ids.size(); ++i) {
      // GIVEN the fleet at t WHEN it moves by +-h along its rates
      const ControllerOutput now = fleet.evaluate(law, i, t, fleet.eta);
      const ControllerOutput after = fleet.evaluate(law, i, t + kStep, fleet.advanced(kStep));
      const ControllerOutput before = fleet.evaluate(law, i, t - kStep, fleet.advanced(-kStep));
      // THEN Psi_dot and alpha_1_dot are the central differences of Psi and alpha_1
      const Vector3 psi_rate = (after.diagnostics.psi - before.diagnostics.psi) / (2 * kStep);
      const Vector3 alpha_rate = (after.diagnostics.alpha1 - before.diagnostics.alpha1) / (2 * kStep);
      EXPECT_LT(relative_error(psi_rate, now.diagnostics.psi_dot), kFdTolerance) << "vessel " << i;
      EXPECT_LT(relative_error(alpha_rate, now.diagnostics.alpha1_dot), kFdTolerance) << "vessel " << i;
      EXPECT_EQ(now.diagnostics.faults, 0u);
    }
  }
}

TEST(FormationController, PairTermsCancelOverTheFleet) {
  // GIVEN a fleet WHEN every vessel evaluates its Psi THEN sum_i (Psi_i - z1_i) = sum_i sum_j U'_ij g_ij = 0
  for (const unsigned seed : {1u, 2u, 3u}) {
    const FleetFixture fleet(seed);
    for (const ControllerConfig& config : controller_variants()) {
      const FormationController law(config);
      Vector3 total = Vector3::Zero();
      double scale = 0.0;
      for (std::size_t i = 0; i < fleet.ids.size(); ++i) {
        const ControllerDiagnostics d = fleet.evaluate(law, i, 5.0, fleet.eta).diagnostics;
        total += d.psi - d.z1;
        scale += (d.psi - d.z1).norm();
      }
      EXPECT_LT(total.norm(), 1e-12 * (1.0 + scale));
    }
  }
}

TEST(FormationController, RobustGainGrowsAndIsCapped) {
  RobustTermSpec spec;
  EXPECT_NEAR(robust_gain(spec, 0.0), 60.5 / 4.0, 1e-12);
  EXPECT_NEAR(robust_gain(spec, 100.0), std::exp(1.0) * 60.5 / 4.0, 1e-9);
  spec.gain_cap = 2.0;
  EXPECT_NEAR(robust_gain(spec, 100.0), 2.0 * 60.5 / 4.0, 1e-12);
  spec.cap_enabled = false;
  EXPECT_NEAR(robust_gain(spec, 100.0), std::exp(1.0) * 60.5 / 4.0, 1e-9);
  spec.enabled = false;
  EXPECT_EQ(robust_gain(spec, 10.0), 0.0);
}

class ControllerFaults : public ::testing::Test {
 protected:
  FleetFixture fleet{9};
  ControllerConfig config;
  ControllerInput input_for(std::size_t i, const NeighbourTable* table) const {
    ControllerInput in;
    in.t_s = 3.0;
    in.vessel_id = fleet.ids[i];
    in.eta = fleet.eta[i];
    in.nu = fleet.nu[i];
    in.offset_m = fleet.offsets[i];
    in.reference = reference_for_offset(evaluate_reference(fleet.reference, 3.0), fleet.offsets[i]);
    in.neighbours = table;
    return in;
  }
};

TEST_F(ControllerFaults, NonFiniteOwnStateGivesZeroThrustAndAFault) {
  const FormationController law(config);
  const NeighbourTable table = fleet.table_for(0, fleet.eta);
  for (const double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    ControllerInput in = input_for(0, &table);
    in.eta(1) = bad;
    const ControllerOutput out = law.compute(in, ParameterVector::Zero());
    EXPECT_TRUE(out.diagnostics.faults & fault_bit(ControllerFault::kOwnStateInvalid));
    EXPECT_EQ(out.tau_n, Vector3::Zero());
    EXPECT_EQ(out.theta_hat_dot, ParameterVector::Zero());
  }
}

TEST_F(ControllerFaults, ImpossibleSpeedIsRejected) {
  const FormationController law(config);
  ControllerInput in = input_for(0, nullptr);
  in.nu(0) = 2.0 * config.limits.max_speed_mps;
  const ControllerOutput out = law.compute(in, ParameterVector::Zero());
  EXPECT_TRUE(out.diagnostics.faults & fault_bit(ControllerFault::kOwnStateInvalid));
  EXPECT_EQ(out.tau_n, Vector3::Zero());
}

TEST_F(ControllerFaults, BadNeighbourIsSkippedAndTheOutputIsUnchanged) {
  // GIVEN the output with the good neighbours only
  const FormationController law(config);
  const NeighbourTable good = fleet.table_for(0, fleet.eta);
  const ControllerOutput reference_out = law.compute(input_for(0, &good), ParameterVector::Zero());
  // WHEN a NaN neighbour, an impossible one and one claiming our own id are added
  NeighbourTable polluted = good;
  NeighbourEntry nan_entry{42, Pose(std::numeric_limits<double>::quiet_NaN(), 0, 0), BodyVelocity::Zero(), Vector2(9, 9), 0};
  NeighbourEntry fast_entry{43, Pose(20, 20, 0), BodyVelocity(1e4, 0, 0), Vector2(9, -9), 0};
  NeighbourEntry self_entry{fleet.ids[0], Pose(20, -20, 0), BodyVelocity::Zero(), Vector2(-9, 9), 0};
  ASSERT_TRUE(polluted.upsert(nan_entry));
  ASSERT_TRUE(polluted.upsert(fast_entry));
  ASSERT_TRUE(polluted.upsert(self_entry));
  const ControllerOutput out = law.compute(input_for(0, &polluted), ParameterVector::Zero());
  // THEN they are rejected, flagged, and tau is exactly what the good neighbours give
  EXPECT_TRUE(out.diagnostics.faults & fault_bit(ControllerFault::kNeighbourRejected));
  EXPECT_EQ(out.diagnostics.neighbours_used, good.size());
  EXPECT_EQ(out.tau_n, reference_out.tau_n);
}

TEST_F(ControllerFaults, ContactKeepsTheOutputFinite) {
  const FormationController law(config);
  NeighbourTable table;
  table.upsert(NeighbourEntry{2, fleet.eta[0], fleet.nu[1], fleet.offsets[1], 0.0});
  const ControllerOutput out = law.compute(input_for(0, &table), ParameterVector::Zero());
  EXPECT_TRUE(out.diagnostics.faults & fault_bit(ControllerFault::kContact));
  EXPECT_TRUE(out.tau_n.allFinite());
}

TEST_F(ControllerFaults, NonFiniteEstimateIsHeldAndGivesZeroThrust) {
  ParameterVector theta = ParameterVector::Constant(1.0);
  theta(4) = std::numeric_limits<double>::quiet_NaN();
  SampledFormationController sampled(config, theta);
  const ControllerOutput out = sampled.step(input_for(0, nullptr), 0.01);
  EXPECT_TRUE(out.diagnostics.faults & fault_bit(ControllerFault::kThetaHatInvalid));
  EXPECT_EQ(out.tau_n, Vector3::Zero());
  EXPECT_EQ(sampled.theta_hat()(0), 1.0);  // held, not integrated
}

TEST_F(ControllerFaults, SampledStepIntegratesTheEstimateByEuler) {
  const FormationController law(config);
  const ControllerInput in = input_for(1, nullptr);
  const ControllerOutput expected = law.compute(in, ParameterVector::Zero());
  SampledFormationController sampled(config, ParameterVector::Zero());
  const ControllerOutput out = sampled.step(in, 0.01);
  EXPECT_EQ(out.tau_n, expected.tau_n);
  EXPECT_LT((sampled.theta_hat() - 0.01 * expected.theta_hat_dot).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(FormationController, AnObstacleOnlyNeighbourRepelsWithinItsRadiusAndNeverAttracts) {
  // GIVEN vessel 1 and vessel 2 with formation offsets 4 m apart (the paper's global potential) and
  // an obstacle radius of 2 m
  ControllerConfig config;
  config.obstacle_radius_m = 2.0;
  const FormationController law{config};
  const auto pair_term = [&](double distance_m, bool obstacle_only) {
    NeighbourTable table;
    table.upsert(NeighbourEntry{2, Pose(distance_m, 0.0, 0.0), BodyVelocity(0.1, 0.0, 0.0), Vector2(4.0, 0.0), 0.0,
                                obstacle_only});
    ControllerInput in;
    in.t_s = 1.0;
    in.vessel_id = 1;
    in.eta = Pose::Zero();
    in.nu = BodyVelocity::Zero();
    in.offset_m = Vector2::Zero();
    in.reference = reference_for_offset(evaluate_reference(ReferenceSpec{}, in.t_s), in.offset_m);
    in.neighbours = &table;
    const ControllerDiagnostics d = law.compute(in, ParameterVector::Zero()).diagnostics;
    EXPECT_EQ(d.neighbours_used, 1);
    EXPECT_EQ(d.faults, 0u);
    return Vector3(d.psi - d.z1);
  };
  // WHEN the neighbour is farther than its formation spacing (8 m) THEN as a formation neighbour
  // it pulls (pair term < 0 in x: driven towards it), as an obstacle it does nothing
  EXPECT_LT(pair_term(8.0, false)(0), 0.0);
  EXPECT_TRUE(pair_term(8.0, true).isZero(0.0));
  // WHEN it is closer than the spacing but beyond the obstacle radius (3 m) THEN only the
  // formation neighbour repels
  EXPECT_GT(pair_term(3.0, false)(0), 0.0);
  EXPECT_TRUE(pair_term(3.0, true).isZero(0.0));
  // WHEN it is within the obstacle radius (1.5 m) THEN the obstacle repels too, harder closer in
  const Vector3 near = pair_term(1.5, true);
  EXPECT_GT(near(0), 0.0);
  EXPECT_GT(pair_term(1.0, true)(0), near(0));
}

TEST(NeighbourTableTest, HoldsUpToItsCapacityAndReplacesById) {
  NeighbourTable table;
  for (int k = 0; k < kMaxNeighbours; ++k) ASSERT_TRUE(table.upsert(NeighbourEntry{k + 1, Pose::Zero(), BodyVelocity::Zero(), Vector2::Zero(), 0}));
  EXPECT_FALSE(table.upsert(NeighbourEntry{99, Pose::Zero(), BodyVelocity::Zero(), Vector2::Zero(), 0}));
  EXPECT_TRUE(table.upsert(NeighbourEntry{3, Pose(1, 2, 3), BodyVelocity::Zero(), Vector2::Zero(), 5.0}));
  EXPECT_EQ(table.size(), kMaxNeighbours);
  EXPECT_TRUE(table.remove(3));
  EXPECT_FALSE(table.remove(3));
  EXPECT_EQ(table.size(), kMaxNeighbours - 1);
}

}  // namespace
}  // namespace flotilla

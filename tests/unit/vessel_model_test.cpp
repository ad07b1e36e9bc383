// Tests of the pure vessel model: the regressor, the kinematics, energy, and the RK4 integrator.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "model/cybership_model.hpp"
#include "model/vessel_dynamics.hpp"

namespace flotilla {
namespace {

constexpr double kRegressorTolerance = 1e-12;

TEST(Regressor, ReproducesTheModelForRandomInputs) {
  // GIVEN the CyberShip II parameters and random velocities and accelerations
  const VesselParameters p;
  const Matrix3 m = mass_matrix(p);
  const ParameterVector theta = parameter_vector(p);
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> uniform(-3.0, 3.0);
  for (int trial = 0; trial < 1000; ++trial) {
    const BodyVelocity nu(uniform(rng), uniform(rng), uniform(rng));
    const Vector3 a(uniform(rng), uniform(rng), uniform(rng));
    // WHEN the regressor multiplies the parameter vector
    const Vector3 lhs = regressor(nu, a) * theta;
    const Vector3 rhs = m * a + coriolis_force(p, nu) + damping_force(p, nu);
    // THEN it equals M a + C(nu) nu + D(nu) nu
    EXPECT_LT((lhs - rhs).cwiseAbs().maxCoeff(), kRegressorTolerance * (1.0 + rhs.cwiseAbs().maxCoeff()))
        << "trial " << trial;
  }
}

TEST(Model, MassMatrixHasThePublishedEntries) {
  const Matrix3 m = mass_matrix(VesselParameters{});
  EXPECT_NEAR(m(0, 0), 25.8, 1e-12);
  EXPECT_NEAR(m(1, 1), 33.8, 1e-12);
  EXPECT_NEAR(m(1, 2), 1.0948, 1e-12);
  EXPECT_NEAR(m(2, 1), 1.0948, 1e-12);
  EXPECT_NEAR(m(2, 2), 2.76, 1e-12);
}

TEST(Model, CoriolisDoesNoWork) {
  // GIVEN C(nu) skew-symmetric in the sense nu^T C(nu) nu = 0
  const VesselParameters p;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uniform(-2.0, 2.0);
  for (int trial = 0; trial < 100; ++trial) {
    const BodyVelocity nu(uniform(rng), uniform(rng), uniform(rng));
    EXPECT_NEAR(nu.dot(coriolis_force(p, nu)), 0.0, 1e-12);
  }
}

TEST(Kinematics, TransposeRotationDerivativeIsMinusRSJt) {
  // GIVEN a heading trajectory psi(t) with rate r
  constexpr double kStep = 1e-6;
  constexpr double kTolerance = 1e-8;
  for (const double psi : {-2.5, -0.3, 0.0, 0.7, 3.0}) {
    for (const double r : {-1.3, 0.4, 2.0}) {
      // WHEN d/dt J^T is taken by central differences
      const Matrix3 numeric = (rotation_body_to_earth(psi + r * kStep).transpose() -
                               rotation_body_to_earth(psi - r * kStep).transpose()) /
                              (2.0 * kStep);
      // THEN it equals -r S J^T
      const Matrix3 analytic = -r * skew_yaw() * rotation_body_to_earth(psi).transpose();
      EXPECT_LT((numeric - analytic).cwiseAbs().maxCoeff(), kTolerance);
    }
  }
}

TEST(Kinematics, WrapAngleStaysInHalfOpenInterval) {
  EXPECT_NEAR(wrap_angle_rad(3.0 * kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_angle_rad(-kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_angle_rad(0.25), 0.25, 1e-15);
  EXPECT_NEAR(wrap_angle_rad(2.0 * kPi + 0.25), 0.25, 1e-12);
  EXPECT_NEAR(wrap_angle_rad(-2.0 * kPi - 0.25), -0.25, 1e-12);
}

TEST(Dynamics, EnergyDecaysWithoutThrustOrDisturbance) {
  // GIVEN a vessel moving with no thrust and no disturbance
  const VesselDynamics dynamics(VesselParameters{}, DisturbanceSpec{});
  VesselState state;
  state.nu = BodyVelocity(1.5, -0.4, 0.8);
  double energy = kinetic_energy_j(dynamics.mass(), state.nu);
  const double initial_energy = energy;
  // WHEN it coasts for 120 s (the slowest mode, surge, has a time constant of m11 / -X_u = 36 s)
  for (int k = 0; k < 120000; ++k) {
    state = dynamics.rk4_step(k * 1e-3, 1e-3, state, Vector3::Zero());
    const double next = kinetic_energy_j(dynamics.mass(), state.nu);
    // THEN its kinetic energy never increases, and ends near zero
    ASSERT_LE(next, energy + 1e-15) << "step " << k;
    energy = next;
  }
  EXPECT_LT(energy, 1e-2 * initial_energy);
}

TEST(Dynamics, DisturbanceIsTheEarthFrameForceRotatedIntoTheBody) {
  DisturbanceSpec spec;
  spec.term_count = 1;
  spec.earth_force_x_terms[0] = DisturbanceTerm{4.0, 1.5, 0.2};
  EXPECT_NEAR(disturbance_earth_force_x_n(spec, 0.0), 4.0, 1e-12);
  EXPECT_NEAR(disturbance_earth_force_x_n(spec, 2.5), 4.0 + 1.5 * std::sin(0.5), 1e-12);
  const Vector3 body = disturbance_body_force(spec, 0.0, kPi / 2.0);  // heading north: force on the starboard side
  EXPECT_NEAR(body(0), 0.0, 1e-12);
  EXPECT_NEAR(body(1), -4.0, 1e-12);
  EXPECT_NEAR(body(2), 0.0, 1e-12);
}

// A surge-only vessel with linear damping has a known solution:
//   u(t) = u_inf + (u0 - u_inf) e^(-t/T),  x(t) = u_inf t + (u0 - u_inf) T (1 - e^(-t/T)),
//   T = m11 / d, u_inf = tau / d.
double rk4_surge_error(double dt_s) {
  VesselParameters p{};
  p.x_absu_u = p.x_uuu = 0.0;
  p.y_v = -1.0;
  p.y_absv_v = p.y_absr_v = p.y_r = p.y_absv_r = p.y_absr_r = 0.0;
  p.n_v = p.n_absv_v = p.n_absr_v = p.n_absv_r = p.n_absr_r = 0.0;
  p.n_r = -1.0;
  const VesselDynamics dynamics(p, DisturbanceSpec{});
  const double d = -p.x_u, m11 = p.mass_kg - p.x_udot, tau = 3.0, u0 = 0.2, t_end = 4.0;
  VesselState state;
  state.nu(0) = u0;
  const int steps = static_cast<int>(std::lround(t_end / dt_s));
  for (int k = 0; k < steps; ++k) state = dynamics.rk4_step(k * dt_s, dt_s, state, Vector3(tau, 0.0, 0.0));
  const double time_constant = m11 / d, u_inf = tau / d;
  const double x_exact = u_inf * t_end + (u0 - u_inf) * time_constant * (1.0 - std::exp(-t_end / time_constant));
  return std::abs(state.eta(0) - x_exact);
}

TEST(Dynamics, Rk4IsFourthOrderOnAKnownSolution) {
  // GIVEN the surge-only problem WHEN the step is halved THEN the error falls ~16x
  const double e1 = rk4_surge_error(0.4);
  const double e2 = rk4_surge_error(0.2);
  const double e3 = rk4_surge_error(0.1);
  const double order12 = std::log2(e1 / e2);
  const double order23 = std::log2(e2 / e3);
  EXPECT_NEAR(order12, 4.0, 0.3);
  EXPECT_NEAR(order23, 4.0, 0.3);
  EXPECT_LT(rk4_surge_error(1e-3), 1e-12);
}

}  // namespace
}  // namespace flotilla

// The exponential Runge-Kutta method of the continuous reproduction (tools/reproduce/exponential_rk4.hpp):
// its phi functions, exactness on the linear part, its order on a stiff semilinear problem, and
// the fallback for a block that cannot be diagonalised.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <complex>
#include <vector>

#include "tools/reproduce/exponential_rk4.hpp"

namespace flotilla {
namespace {

using State = std::vector<double>;

TEST(PhiFunctions, MatchTheirDefinitionsOnBothSidesOfTheSeriesSwitch) {
  // GIVEN z near zero, on both sides of |z| = 0.5, large, complex, and stiff
  const std::complex<double> zs[] = {1e-3, 0.3, {0.3, 0.35}, 0.499, 0.501, -0.7, {-2.0, 3.0}, -40.0, -2400.0};
  for (const std::complex<double> z : zs) {
    SCOPED_TRACE(std::to_string(z.real()) + " + " + std::to_string(z.imag()) + " i");
    const auto phi = phi_functions(z);
    // THEN phi_0 = e^z and each phi_{j+1} z = phi_j - 1/j!, to rounding
    EXPECT_NEAR(std::abs(phi[0] - std::exp(z)), 0.0, 1e-15 * std::max(1.0, std::abs(std::exp(z))));
    const double inverse_factorial[3] = {1.0, 1.0, 0.5};
    for (int j = 0; j < 3; ++j) {
      const std::complex<double> lhs = phi[static_cast<std::size_t>(j + 1)] * z;
      const std::complex<double> rhs = phi[static_cast<std::size_t>(j)] - inverse_factorial[j];
      EXPECT_NEAR(std::abs(lhs - rhs), 0.0, 1e-14 * std::max(1.0, std::abs(rhs))) << "phi_" << j + 1;
    }
  }
  // AND phi_j(0) = 1 / j!
  const auto at_zero = phi_functions(0.0);
  EXPECT_DOUBLE_EQ(at_zero[1].real(), 1.0);
  EXPECT_DOUBLE_EQ(at_zero[2].real(), 0.5);
  EXPECT_DOUBLE_EQ(at_zero[3].real(), 1.0 / 6.0);
}

// L = S D S^-1 with D = diag(-5000, [[-3, w], [-w, -3]]): stiff, with a complex pair -3 +- w i.
Matrix3 stiff_block(double w_radps) {
  Matrix3 s;
  s << 1.0, 0.2, -0.3, 0.1, 1.0, 0.4, -0.2, 0.3, 1.0;
  Matrix3 d;
  d << -5000.0, 0.0, 0.0, 0.0, -3.0, w_radps, 0.0, -w_radps, -3.0;
  return s * d * s.inverse();
}

TEST(ExponentialRk4, IntegratesTheLinearPartExactlyInOneLongStep) {
  // GIVEN x' = L x on states 1..3 of 5 (0 and 4 outside the block, at rest), L stiff
  const Matrix3 l = stiff_block(40.0);
  ExponentialRk4 method(5, {1});
  method.set_block(0, l);
  const ExponentialRk4::Rhs f = [&](const State& x, State& dxdt, double) {
    dxdt.assign(5, 0.0);
    const Vector3 v = l * Vector3(x[1], x[2], x[3]);
    for (int k = 0; k < 3; ++k) dxdt[static_cast<std::size_t>(k + 1)] = v(k);
  };
  const State x = {2.0, 1.0, -0.5, 0.25, -1.0};
  State f0, next;
  f(x, f0, 0.0);
  // WHEN one step of 0.1 s is taken (h |lambda| = 500)
  const double error = method.step(f, x, f0, 0.0, 0.1, 1e-9, 1e-9, next);
  // THEN it is e^{h L} x (here from the eigen-decomposition of the 2 x 2 rotation and the real mode)
  Matrix3 s;
  s << 1.0, 0.2, -0.3, 0.1, 1.0, 0.4, -0.2, 0.3, 1.0;
  const double h = 0.1, decay = std::exp(-3.0 * h);
  Matrix3 e_hd;
  e_hd << std::exp(-5000.0 * h), 0.0, 0.0, 0.0, decay * std::cos(40.0 * h), decay * std::sin(40.0 * h), 0.0,
      -decay * std::sin(40.0 * h), decay * std::cos(40.0 * h);
  const Vector3 expected = s * e_hd * s.inverse() * Vector3(1.0, -0.5, 0.25);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(next[static_cast<std::size_t>(k + 1)], expected(k), 1e-13);
  EXPECT_EQ(next[0], 2.0);
  EXPECT_EQ(next[4], -1.0);
  // AND the error estimate sees nothing to correct, and L's spectral radius is |-5000|
  EXPECT_LT(error, 1e-6);
  EXPECT_NEAR(method.spectral_radius_per_s(), 5000.0, 1e-6);
  EXPECT_FALSE(method.diagonal_only(0));
}

// A stiff semilinear problem: states 1..3 in the block (x' = l x + ...), coupled non-linearly to
// each other and to states 0 and 4 outside it.
struct SemilinearProblem {
  Matrix3 l;
  void operator()(const State& x, State& dxdt, double t) const {
    dxdt.resize(5);
    const Vector3 v = l * Vector3(x[1], x[2], x[3]);
    dxdt[0] = -0.5 * x[0] + std::sin(x[2]) + std::cos(t);
    dxdt[1] = v(0) + 3.0 * std::sin(x[0]) + x[4] * x[4];
    dxdt[2] = v(1) + std::cos(x[4] + t);
    dxdt[3] = v(2) + 0.5 * x[0] * x[1];
    dxdt[4] = 0.2 * x[1] - 0.1 * x[4] * x[4] * x[4];
  }
};

namespace odeint = boost::numeric::odeint;

// The problem's state after 0.05 s (dopri5 at 1e-13): past the initial layer of its fastest
// mode, where N(x(t)) varies on that mode's time scale and no step beyond it is accurate.
State settled_start(const SemilinearProblem& problem) {
  State x = {0.5, 1.0, -1.0, 0.5, 0.3};
  odeint::integrate_adaptive(odeint::make_controlled(1e-13, 1e-13, odeint::runge_kutta_dopri5<State>()), problem, x,
                             0.0, 0.05, 1e-6);
  return x;
}

State reference_solution(const SemilinearProblem& problem, const State& x0, double t_end) {
  State x = x0;
  odeint::integrate_adaptive(odeint::make_controlled(1e-13, 1e-13, odeint::runge_kutta_dopri5<State>()), problem, x,
                             0.0, t_end, 1e-6);
  return x;
}

// The method's end state after `steps` fixed steps with block_l as L.
State fixed_steps(const Matrix3& block_l, const SemilinearProblem& problem, const State& x0, double t_end, int steps) {
  ExponentialRk4 method(5, {1});
  method.set_block(0, block_l);
  const ExponentialRk4::Rhs f = std::cref(problem);
  State x = x0, fx, next;
  const double h = t_end / steps;
  for (int k = 0; k < steps; ++k) {
    f(x, fx, k * h);
    method.step(f, x, fx, k * h, h, 1.0, 1.0, next);
    x = next;
  }
  return x;
}

double max_difference(const State& a, const State& b) {
  double worst = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) worst = std::max(worst, std::abs(a[k] - b[k]));
  return worst;  // NaN in a or b gives NaN
}

TEST(ExponentialRk4, IsFourthOrderOnAStiffSemilinearProblemWithStepsFarBeyondExplicitStability) {
  // GIVEN the stiff problem (eigenvalues -5000 and -3 +- 5i) over 2 s, L its linear part
  const SemilinearProblem problem{stiff_block(5.0)};
  const State x0 = settled_start(problem);
  const State reference = reference_solution(problem, x0, 2.0);
  // WHEN it is integrated with 20, 40 and 80 fixed steps (h |lambda| = 500, 250, 125)
  const double e20 = max_difference(fixed_steps(problem.l, problem, x0, 2.0, 20), reference);
  const double e40 = max_difference(fixed_steps(problem.l, problem, x0, 2.0, 40), reference);
  const double e80 = max_difference(fixed_steps(problem.l, problem, x0, 2.0, 80), reference);
  // THEN it is stable and each halving divides the error by about 16 (at least 2^3.5)
  EXPECT_LT(e20, 1e-4);
  EXPECT_GT(e20 / e40, 11.3) << e20 << " " << e40;
  EXPECT_GT(e40 / e80, 11.3) << e40 << " " << e80;
}

// A block of eigenvalue -50 (three times) coupled by ones above the diagonal: a Jordan block.
Matrix3 jordan_block() {
  Matrix3 jordan;
  jordan << -50.0, 1.0, 0.0, 0.0, -50.0, 1.0, 0.0, 0.0, -50.0;
  return jordan;
}

TEST(ExponentialRk4, AnLThatLeavesSomeCouplingOutStillConvergesAtFourthOrder) {
  // GIVEN the problem with the Jordan block, and L only its diagonal (the ones left to N, as the
  // fleet's blocks leave out the neighbours' terms)
  const SemilinearProblem problem{jordan_block()};
  const Matrix3 diagonal = Matrix3(problem.l.diagonal().asDiagonal());
  const State x0 = settled_start(problem);
  const State reference = reference_solution(problem, x0, 2.0);
  // WHEN integrated with 40, 80 and 160 steps
  const double e40 = max_difference(fixed_steps(diagonal, problem, x0, 2.0, 40), reference);
  const double e80 = max_difference(fixed_steps(diagonal, problem, x0, 2.0, 80), reference);
  const double e160 = max_difference(fixed_steps(diagonal, problem, x0, 2.0, 160), reference);
  // THEN it converges at fourth order all the same
  EXPECT_LT(e40, 1e-4);
  EXPECT_GT(e40 / e80, 11.3) << e40 << " " << e80;
  EXPECT_GT(e80 / e160, 11.3) << e80 << " " << e160;
}

TEST(ExponentialRk4, ADefectiveBlockFallsBackToItsDiagonal) {
  // GIVEN the Jordan block as L (one eigenvector only: no eigen-decomposition)
  ExponentialRk4 method(5, {1});
  method.set_block(0, jordan_block());
  // THEN the method says it uses the diagonal, and L's spectral radius is still the block's
  EXPECT_TRUE(method.diagonal_only(0));
  EXPECT_NEAR(method.spectral_radius_per_s(), 50.0, 1e-3);
  // AND its steps are those of the diagonal given as L (the off-diagonal ones left to N)
  const SemilinearProblem problem{jordan_block()};
  const State x0 = settled_start(problem);
  const State with_jordan = fixed_steps(jordan_block(), problem, x0, 2.0, 80);
  const State with_diagonal = fixed_steps(Matrix3(jordan_block().diagonal().asDiagonal()), problem, x0, 2.0, 80);
  EXPECT_LT(max_difference(with_jordan, with_diagonal), 1e-12);
  EXPECT_LT(max_difference(with_jordan, reference_solution(problem, x0, 2.0)), 1e-6);
}

}  // namespace
}  // namespace flotilla

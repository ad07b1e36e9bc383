// A fourth-order exponential Runge-Kutta method for x' = L x + N(x, t), the stiff part of the
// fleet's ODE treated exactly: Hochbruck and Ostermann, "Explicit exponential Runge-Kutta methods
// for semilinear parabolic problems", SIAM J. Numer. Anal. 43 (2005), eq. (5.19): five stages,
// stiff order 4. L is block diagonal: 3 x 3 blocks at given offsets of x (a vessel's nu), zero
// elsewhere; N = f - L x is whatever the blocks leave out, so any L gives a valid method, and an L
// that holds the stiff modes lets the step follow accuracy rather than stability. The embedded
// third-order solution (weights 2 phi_2 - 4 phi_3 on stages 2 and 3 instead of stage 5's, as in Cox
// and Matthews' ETDRK4) gives the error estimate. Offline only (tools/reproduce).
#pragma once

#include <array>
#include <complex>
#include <cstddef>
#include <functional>
#include <vector>

#include "model/kinematics.hpp"

namespace flotilla {

// phi_0 .. phi_3 of z: phi_0 = e^z, phi_{j+1}(z) = (phi_j(z) - 1/j!) / z (a Taylor series near 0).
std::array<std::complex<double>, 4> phi_functions(std::complex<double> z);

// One 3 x 3 block of L, its eigen-decomposition, and the method's coefficients for a step.
class LinearBlock {
 public:
  // Decomposes l (L = V diag(lambda) V^-1); if V is ill-conditioned, L is l's diagonal instead.
  void set(const Matrix3& l);
  // The method's coefficient matrices for a step of h_s (phi_j(c h L), c = 1/2 and 1).
  void set_step(double h_s);
  double spectral_radius_per_s() const { return spectral_radius_per_s_; }
  const Matrix3& l() const { return l_; }
  bool diagonal_only() const { return diagonal_only_; }

  // a[row][j]: stage rows 2..5 (index 0..3) and the weights b (index 4), on stage j's N.
  std::array<std::array<Matrix3, 5>, 5> a;
  std::array<Matrix3, 2> exp_c;  // e^{c h L}, c = 1/2 (index 0) and 1 (index 1)

 private:
  Matrix3 l_ = Matrix3::Zero();
  Eigen::Matrix3cd v_, v_inv_;
  Eigen::Vector3cd lambda_;
  bool diagonal_only_ = false;
  double spectral_radius_per_s_ = 0.0;
};

class ExponentialRk4 {
 public:
  using Rhs = std::function<void(const std::vector<double>& x, std::vector<double>& dxdt, double t_s)>;

  // n states; a 3 x 3 block of L at each of block_offsets (zero until set_block).
  ExponentialRk4(std::size_t n, std::vector<std::size_t> block_offsets);

  std::size_t block_count() const { return blocks_.size(); }
  void set_block(std::size_t b, const Matrix3& l);
  // The largest |eigenvalue| of L, 1/s.
  double spectral_radius_per_s() const;
  // Whether block b could not be diagonalised, so that its diagonal stands for it.
  bool diagonal_only(std::size_t b) const { return blocks_[b].diagonal_only(); }

  // One step of h_s from x at t_s (f0 = f(x, t_s)) into x_next. Returns the error estimate's
  // weighted max norm, |err_k| / (abs_tol + rel_tol max(|x_k|, |x_next_k|)): accept if <= 1.
  double step(const Rhs& f, const std::vector<double>& x, const std::vector<double>& f0, double t_s, double h_s,
              double abs_tol, double rel_tol, std::vector<double>& x_next);

 private:
  void residual(const std::vector<double>& x, const std::vector<double>& fx, std::vector<double>& out) const;
  void combine(int row, int c_index, const std::vector<double>& x, double h_s, std::vector<double>& out) const;

  std::size_t n_;
  std::vector<std::size_t> offsets_;
  std::vector<LinearBlock> blocks_;
  std::vector<bool> in_block_;
  LinearBlock zero_block_;  // L = 0: the scalar coefficients of the states outside the blocks
  double step_set_s_ = -1.0;
  std::array<std::vector<double>, 5> stage_n_;  // N at the five stages
  std::vector<double> stage_x_, stage_f_;
};

}  // namespace flotilla

// The fourth-order exponential Runge-Kutta method (exponential_rk4.hpp).
#include "tools/reproduce/exponential_rk4.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace flotilla {

std::array<std::complex<double>, 4> phi_functions(std::complex<double> z) {
  std::array<std::complex<double>, 4> phi;
  if (std::abs(z) < 0.5) {
    // phi_j(z) = sum_k z^k / (k + j)!: 18 terms leave less than 0.5^18 / 18! of the sum.
    double first = 1.0;  // 1 / j!
    for (int j = 0; j < 4; ++j) {
      if (j > 0) first /= j;
      std::complex<double> term = first, sum = 0.0;
      for (int k = 0; k < 18; ++k) {
        sum += term;
        term *= z / static_cast<double>(k + j + 1);
      }
      phi[static_cast<std::size_t>(j)] = sum;
    }
    return phi;
  }
  phi[0] = std::exp(z);
  phi[1] = (phi[0] - 1.0) / z;
  phi[2] = (phi[1] - 1.0) / z;
  phi[3] = (phi[2] - 0.5) / z;
  return phi;
}

void LinearBlock::set(const Matrix3& l) {
  l_ = l;
  Eigen::EigenSolver<Matrix3> solver(l);
  lambda_ = solver.eigenvalues();
  v_ = solver.eigenvectors();
  v_inv_ = v_.inverse();
  const double condition = v_.norm() * v_inv_.norm();
  diagonal_only_ = solver.info() != Eigen::Success || !(condition < 1e6) || !v_inv_.allFinite();
  spectral_radius_per_s_ = lambda_.cwiseAbs().maxCoeff();
  if (diagonal_only_) l_ = Matrix3(l.diagonal().asDiagonal());  // N takes the rest
}

void LinearBlock::set_step(double h_s) {
  // phi[c][j] = phi_j(c h L) for c = 1/2 (index 0) and 1 (index 1).
  std::array<std::array<Matrix3, 4>, 2> phi;
  for (int ci = 0; ci < 2; ++ci) {
    const double c_h = (ci == 0 ? 0.5 : 1.0) * h_s;
    if (diagonal_only_) {
      for (auto& m : phi[static_cast<std::size_t>(ci)]) m.setZero();
      for (int k = 0; k < 3; ++k) {
        const auto values = phi_functions(c_h * l_(k, k));
        for (std::size_t j = 0; j < 4; ++j) phi[static_cast<std::size_t>(ci)][j](k, k) = values[j].real();
      }
      continue;
    }
    std::array<std::array<std::complex<double>, 4>, 3> values;
    for (int k = 0; k < 3; ++k) values[static_cast<std::size_t>(k)] = phi_functions(c_h * lambda_(k));
    for (std::size_t j = 0; j < 4; ++j) {
      const Eigen::Vector3cd d(values[0][j], values[1][j], values[2][j]);
      phi[static_cast<std::size_t>(ci)][j] = (v_ * d.asDiagonal() * v_inv_).real();
    }
  }
  const auto& half = phi[0];
  const auto& one = phi[1];
  for (auto& row : a) {
    for (auto& m : row) m.setZero();
  }
  exp_c = {half[0], one[0]};
  a[0][0] = 0.5 * half[1];  // stage 2, c = 1/2
  a[1][0] = 0.5 * half[1] - half[2];  // stage 3, c = 1/2
  a[1][1] = half[2];
  a[2][0] = one[1] - 2.0 * one[2];  // stage 4, c = 1
  a[2][1] = a[2][2] = one[2];
  const Matrix3 a52 = 0.5 * half[2] - one[3] + 0.25 * one[2] - 0.5 * half[3];  // stage 5, c = 1/2
  const Matrix3 a54 = 0.25 * half[2] - a52;
  a[3][0] = 0.5 * half[1] - 2.0 * a52 - a54;
  a[3][1] = a[3][2] = a52;
  a[3][3] = a54;
  a[4][0] = one[1] - 3.0 * one[2] + 4.0 * one[3];  // the weights b
  a[4][3] = -one[2] + 4.0 * one[3];
  a[4][4] = 4.0 * one[2] - 8.0 * one[3];
}

namespace {
constexpr int kRowCIndex[5] = {0, 0, 1, 0, 1};  // stages 2..5 at c = 1/2, 1/2, 1, 1/2; the step at 1
}

ExponentialRk4::ExponentialRk4(std::size_t n, std::vector<std::size_t> block_offsets)
    : n_(n), offsets_(std::move(block_offsets)), blocks_(offsets_.size()), in_block_(n, false) {
  for (std::size_t offset : offsets_) {
    for (std::size_t k = 0; k < 3; ++k) in_block_[offset + k] = true;
  }
  for (LinearBlock& block : blocks_) block.set(Matrix3::Zero());
  zero_block_.set(Matrix3::Zero());
  zero_block_.set_step(1.0);  // phi_j(0) = 1 / j! whatever the step
  for (auto& v : stage_n_) v.resize(n);
  stage_x_.resize(n);
  stage_f_.resize(n);
}

void ExponentialRk4::set_block(std::size_t b, const Matrix3& l) {
  blocks_[b].set(l);
  step_set_s_ = -1.0;
}

double ExponentialRk4::spectral_radius_per_s() const {
  double radius = 0.0;
  for (const LinearBlock& block : blocks_) radius = std::max(radius, block.spectral_radius_per_s());
  return radius;
}

void ExponentialRk4::residual(const std::vector<double>& x, const std::vector<double>& fx, std::vector<double>& out) const {
  out = fx;
  for (std::size_t b = 0; b < blocks_.size(); ++b) {
    const std::size_t o = offsets_[b];
    const Vector3 lx = blocks_[b].l() * Vector3(x[o], x[o + 1], x[o + 2]);
    for (std::size_t k = 0; k < 3; ++k) out[o + k] -= lx(static_cast<Eigen::Index>(k));
  }
}

// out = e^{c h L} x + h sum_j a[row][j] N_j
void ExponentialRk4::combine(int row, int c_index, const std::vector<double>& x, double h_s, std::vector<double>& out) const {
  const auto r = static_cast<std::size_t>(row);
  const int stages = row + 1;  // row r combines stages 1 .. r + 1
  for (std::size_t k = 0; k < n_; ++k) {
    if (in_block_[k]) continue;
    double sum = x[k];
    for (int j = 0; j < stages; ++j) {
      sum += h_s * zero_block_.a[r][static_cast<std::size_t>(j)](0, 0) * stage_n_[static_cast<std::size_t>(j)][k];
    }
    out[k] = sum;
  }
  for (std::size_t b = 0; b < blocks_.size(); ++b) {
    const LinearBlock& block = blocks_[b];
    const std::size_t o = offsets_[b];
    Vector3 sum = block.exp_c[static_cast<std::size_t>(c_index)] * Vector3(x[o], x[o + 1], x[o + 2]);
    for (int j = 0; j < stages; ++j) {
      const std::vector<double>& nj = stage_n_[static_cast<std::size_t>(j)];
      sum += h_s * (block.a[r][static_cast<std::size_t>(j)] * Vector3(nj[o], nj[o + 1], nj[o + 2]));
    }
    for (std::size_t k = 0; k < 3; ++k) out[o + k] = sum(static_cast<Eigen::Index>(k));
  }
}

double ExponentialRk4::step(const Rhs& f, const std::vector<double>& x, const std::vector<double>& f0, double t_s,
                            double h_s, double abs_tol, double rel_tol, std::vector<double>& x_next) {
  if (h_s != step_set_s_) {
    for (LinearBlock& block : blocks_) block.set_step(h_s);
    step_set_s_ = h_s;
  }
  residual(x, f0, stage_n_[0]);
  for (int row = 0; row < 4; ++row) {  // stages 2..5
    const int c_index = kRowCIndex[row];
    combine(row, c_index, x, h_s, stage_x_);
    f(stage_x_, stage_f_, t_s + (c_index == 0 ? 0.5 : 1.0) * h_s);
    residual(stage_x_, stage_f_, stage_n_[static_cast<std::size_t>(row + 1)]);
  }
  x_next.resize(n_);
  combine(4, 1, x, h_s, x_next);
  // err = x_next - (the third-order solution) = h b_5 (N_5 - (N_2 + N_3) / 2)
  std::vector<double>& d = stage_x_;
  for (std::size_t k = 0; k < n_; ++k) d[k] = stage_n_[4][k] - 0.5 * (stage_n_[1][k] + stage_n_[2][k]);
  const double b5_outside = zero_block_.a[4][4](0, 0);
  double worst = 0.0;
  auto weigh = [&](std::size_t k, double err) {
    const double scale = abs_tol + rel_tol * std::max(std::abs(x[k]), std::abs(x_next[k]));
    worst = std::max(worst, std::abs(err) / scale);
  };
  for (std::size_t k = 0; k < n_; ++k) {
    if (!in_block_[k]) weigh(k, h_s * b5_outside * d[k]);
  }
  for (std::size_t b = 0; b < blocks_.size(); ++b) {
    const std::size_t o = offsets_[b];
    const Vector3 err = h_s * (blocks_[b].a[4][4] * Vector3(d[o], d[o + 1], d[o + 2]));
    for (std::size_t k = 0; k < 3; ++k) weigh(o + k, err(static_cast<Eigen::Index>(k)));
  }
  return std::isfinite(worst) ? worst : std::numeric_limits<double>::infinity();
}

}  // namespace flotilla

// dopri5 where the fleet is not stiff, the exponential RK4 where it is (switching_integrator.hpp).
#include "tools/reproduce/switching_integrator.hpp"

#include <boost/numeric/odeint.hpp>
#include <algorithm>
#include <cmath>

#include "tools/reproduce/exponential_rk4.hpp"

namespace flotilla {

namespace odeint = boost::numeric::odeint;

namespace {

// x(t0 + theta h) from both ends' states and rates.
void hermite(const FleetStateVector& x0, const FleetStateVector& f0, const FleetStateVector& x1,
             const FleetStateVector& f1, double h_s, double theta, FleetStateVector& out) {
  const double t2 = theta * theta, t3 = t2 * theta;
  const double h00 = 2.0 * t3 - 3.0 * t2 + 1.0, h10 = t3 - 2.0 * t2 + theta, h01 = 3.0 * t2 - 2.0 * t3, h11 = t3 - t2;
  for (std::size_t k = 0; k < x0.size(); ++k) {
    out[k] = h00 * x0[k] + h10 * h_s * f0[k] + h01 * x1[k] + h11 * h_s * f1[k];
  }
}

class Switcher {
 public:
  Switcher(ContinuousFleet& fleet, const SwitchingOptions& options, const std::vector<double>& times,
           const ObserveFn& observe)
      : fleet_(fleet), options_(options), times_(times), observe_(observe), n_(fleet.size()),
        exponential_(n_, velocity_offsets(fleet)),
        dopri_(odeint::make_dense_output(options.explicit_tolerance, options.explicit_tolerance,
                                         odeint::runge_kutta_dopri5<FleetStateVector>())),
        rhs_(std::ref(fleet)), x_(fleet.initial_state()), f_(n_), x_next_(n_), f_next_(n_), seen_(n_) {}

  SwitchingCounts run() {
    if (times_.empty()) return counts_;
    t_ = times_.front();
    observe_(x_, t_);
    next_ = 1;
    dopri_.initialize(x_, t_, 1e-6);
    while (next_ < times_.size()) {
      if (stiff_) {
        exponential_step();
      } else {
        explicit_step();
      }
    }
    return counts_;
  }

 private:
  static std::vector<std::size_t> velocity_offsets(const ContinuousFleet& fleet) {
    std::vector<std::size_t> offsets;
    for (int i = 0; i < fleet.count(); ++i) offsets.push_back(ContinuousFleet::offset(i) + 3);
    return offsets;
  }

  // L from the fleet at (x_, t_); f_ = f(x_, t_) must be current.
  void update_blocks() {
    fleet_.velocity_blocks(x_, t_, f_, blocks_);
    for (std::size_t b = 0; b < blocks_.size(); ++b) exponential_.set_block(b, blocks_[b]);
    ++counts_.block_updates;
    since_update_ = 0;
  }

  void explicit_step() {
    const std::pair<double, double> span = dopri_.do_step(std::ref(fleet_));
    ++counts_.explicit_steps;
    for (; next_ < times_.size() && times_[next_] <= span.second; ++next_) {
      dopri_.calc_state(times_[next_], seen_);
      observe_(seen_, times_[next_]);
    }
    if (counts_.explicit_steps % options_.explicit_check_steps != 0) return;
    x_ = dopri_.current_state();
    t_ = span.second;
    fleet_(x_, f_, t_);
    update_blocks();
    const double h_rho = (span.second - span.first) * exponential_.spectral_radius_per_s();
    votes_ = h_rho >= options_.enter_stiff ? votes_ + 1 : 0;
    if (votes_ < 2) return;
    stiff_ = true;
    votes_ = 0;
    h_s_ = span.second - span.first;
    ++counts_.switches;
  }

  void exponential_step() {
    if (since_update_ >= options_.block_update_steps) {
      update_blocks();
      votes_ = h_s_ * exponential_.spectral_radius_per_s() < options_.leave_stiff ? votes_ + 1 : 0;
      if (votes_ >= 3) {
        stiff_ = false;
        votes_ = 0;
        dopri_.initialize(x_, t_, h_s_);
        ++counts_.switches;
        return;
      }
    }
    const double t_end = times_.back();
    const double h = std::min(h_s_, t_end - t_);
    const double tol = options_.exponential_tolerance;
    const double error = exponential_.step(rhs_, x_, f_, t_, h, tol, tol, x_next_);
    const double factor = error > 0.0 ? 0.9 * std::pow(error, -0.25) : 5.0;
    if (!(error <= 1.0)) {
      ++counts_.exponential_rejected;
      h_s_ = h * std::max(0.2, std::min(factor, 0.9));
      return;
    }
    const double t_next = h < t_end - t_ ? t_ + h : t_end;
    fleet_(x_next_, f_next_, t_next);
    for (; next_ < times_.size() && times_[next_] <= t_next; ++next_) {
      hermite(x_, f_, x_next_, f_next_, h, std::clamp((times_[next_] - t_) / h, 0.0, 1.0), seen_);
      observe_(seen_, times_[next_]);
    }
    x_.swap(x_next_);
    f_.swap(f_next_);
    t_ = t_next;
    ++counts_.exponential_steps;
    ++since_update_;
    if (h == h_s_) h_s_ = h * std::min(5.0, std::max(0.2, factor));  // a step cut short by the end keeps h_s_
  }

  ContinuousFleet& fleet_;
  const SwitchingOptions& options_;
  const std::vector<double>& times_;
  const ObserveFn& observe_;
  std::size_t n_;
  ExponentialRk4 exponential_;
  odeint::dense_output_runge_kutta<odeint::controlled_runge_kutta<odeint::runge_kutta_dopri5<FleetStateVector>>> dopri_;
  ExponentialRk4::Rhs rhs_;
  FleetStateVector x_, f_, x_next_, f_next_, seen_;
  std::vector<Matrix3> blocks_;
  double t_ = 0.0, h_s_ = 0.0;
  std::size_t next_ = 0;
  bool stiff_ = false;
  int votes_ = 0, since_update_ = 0;
  SwitchingCounts counts_;
};

}  // namespace

SwitchingCounts integrate_switching(ContinuousFleet& fleet, const SwitchingOptions& options,
                                    const std::vector<double>& times, const ObserveFn& observe) {
  return Switcher(fleet, options, times, observe).run();
}

}  // namespace flotilla

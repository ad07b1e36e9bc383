#include "model/actuators.hpp"

#include <algorithm>
#include <cmath>

namespace flotilla {

Vector3 saturate(const ActuatorLimits& limits, const Vector3& tau, SaturatedAxes& clamped) noexcept {
  clamped = 0;
  if (!(std::isfinite(tau(0)) && std::isfinite(tau(1)) && std::isfinite(tau(2)))) {
    clamped = 0x07;
    return Vector3::Zero();
  }
  if (!limits.enabled) return tau;
  Vector3 out = tau;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(tau(a)) > limits.max_abs(a)) {
      out(a) = std::copysign(limits.max_abs(a), tau(a));
      clamped = static_cast<SaturatedAxes>(clamped | (1u << a));
    }
  }
  return out;
}

SaturatedAxes ActuatorState::command(const Vector3& tau_n) noexcept {
  SaturatedAxes clamped = 0;
  target_ = saturate(limits_, tau_n, clamped);
  commanded_ = tau_n;
  step(0.0);  // an axis without a rate limit delivers at once
  return clamped;
}

const Vector3& ActuatorState::step(double dt_s) noexcept {
  for (int a = 0; a < 3; ++a) {
    const double rate = limits_.enabled ? limits_.max_rate_per_s(a) : 0.0;
    if (rate <= 0.0) {
      delivered_(a) = target_(a);
    } else {
      const double max_change = rate * dt_s;
      delivered_(a) += std::clamp(target_(a) - delivered_(a), -max_change, max_change);
    }
  }
  return delivered_;
}

void ActuatorState::cut() noexcept {
  commanded_.setZero();
  target_.setZero();
  delivered_.setZero();
}

}  // namespace flotilla

// The fields of the tick record, in their order on the wire (tick_record.hpp): one visitor per
// structure, used by the encoder and the decoder alike, so the two cannot disagree. Private to
// tick_record.cpp. Little-endian, IEEE 754 doubles as their bits, no padding.
#pragma once

#include <cstring>
#include <type_traits>

#include "firmware/executive/tick_record.hpp"

namespace flotilla::record::detail {

// Writes values into a fixed buffer; `ok` turns false once it would overflow.
class Encoder {
 public:
  Encoder(std::uint8_t* data, std::size_t capacity) noexcept : data_(data), capacity_(capacity) {}
  template <typename T>
  void scalar(const T& value) noexcept {
    static_assert(std::is_arithmetic_v<T>, "scalars only");
    if (size_ + sizeof(T) > capacity_) {
      ok = false;
      return;
    }
    std::memcpy(data_ + size_, &value, sizeof(T));  // the targets are little-endian (checked in tick_record.cpp)
    size_ += sizeof(T);
  }
  std::size_t size() const noexcept { return size_; }
  bool ok = true;

 private:
  std::uint8_t* data_;
  std::size_t capacity_;
  std::size_t size_ = 0;
};

// Reads values from a buffer; `ok` turns false once it would read past its end.
class Decoder {
 public:
  Decoder(const std::uint8_t* data, std::size_t size) noexcept : data_(data), size_(size) {}
  template <typename T>
  void scalar(T& value) noexcept {
    static_assert(std::is_arithmetic_v<T>, "scalars only");
    if (position_ + sizeof(T) > size_) {
      ok = false;
      value = T{};
      return;
    }
    std::memcpy(&value, data_ + position_, sizeof(T));
    position_ += sizeof(T);
  }
  bool at_end() const noexcept { return position_ == size_; }
  bool ok = true;

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t position_ = 0;
};

// One field of any kind, through the coder: scalars as they are, bool as one byte, enums as their
// underlying type, fixed-size Eigen values coefficient by coefficient.
template <typename Coder, typename T>
void field(Coder& c, T& value) noexcept {
  using V = std::remove_const_t<T>;
  if constexpr (std::is_same_v<V, bool>) {
    std::uint8_t b = value ? 1 : 0;
    c.scalar(b);
    if constexpr (!std::is_const_v<T>) value = b != 0;
  } else if constexpr (std::is_enum_v<V>) {
    auto raw = static_cast<std::underlying_type_t<V>>(value);
    c.scalar(raw);
    if constexpr (!std::is_const_v<T>) value = static_cast<V>(raw);
  } else if constexpr (std::is_arithmetic_v<V>) {
    c.scalar(const_cast<V&>(value));
  } else {  // a fixed-size Eigen matrix of doubles
    for (Eigen::Index k = 0; k < value.size(); ++k) {
      if constexpr (std::is_const_v<T>) {
        const double v = value.coeff(k);
        c.scalar(v);
      } else {
        c.scalar(value.coeffRef(k));
      }
    }
  }
}

template <typename Coder, typename C>
void controller_fields(Coder& c, C& k) noexcept {
  field(c, k.gains.k1_per_s); field(c, k.gains.w_n_s_per_m); field(c, k.gains.k_sigma_n);
  field(c, k.gains.gamma); field(c, k.gains.delta_per_s);
  field(c, k.sigma_form);
  field(c, k.potential.kind); field(c, k.potential.include_heading); field(c, k.potential.sensing_radius_m);
  field(c, k.robust.enabled); field(c, k.robust.epsilon_w); field(c, k.robust.alpha_per_s);
  field(c, k.robust.cap_enabled); field(c, k.robust.gain_cap); field(c, k.robust.chi_n);
  field(c, k.virtual_control); field(c, k.virtual_speed_limit);
  field(c, k.limits.max_speed_mps); field(c, k.limits.max_yaw_rate_radps);
  field(c, k.limits.max_abs_position_m); field(c, k.limits.min_separation_m);
  field(c, k.obstacle_radius_m);
  field(c, k.output_limits.enabled); field(c, k.output_limits.max_abs); field(c, k.output_limits.max_rate_per_s);
  field(c, k.adaptation.theta_hat_max_norm); field(c, k.adaptation.freeze_when_saturated);
  field(c, k.reentry.enabled); field(c, k.reentry.max_speed_mps); field(c, k.reentry.max_accel_mps2);
  field(c, k.reentry.max_yaw_rate_radps); field(c, k.reentry.max_yaw_accel_radps2);
  field(c, k.reentry.min_duration_s); field(c, k.reentry.max_duration_s);
}

template <typename Coder, typename C>
void config_fields(Coder& c, C& e) noexcept {
  field(c, e.vessel_id);
  controller_fields(c, e.controller);
  field(c, e.theta_hat_initial); field(c, e.control_period_s);
  field(c, e.sensor_timeout_ns); field(c, e.nav_timeout_ns);
  field(c, e.neighbour_predict_ns); field(c, e.neighbour_forget_ns);
  field(c, e.neighbourhood.table_radius_m); field(c, e.neighbourhood.margin_m);
  field(c, e.hold_last_command); field(c, e.hold_last_command_ns);
  field(c, e.sensor_recovery_ns); field(c, e.nav_recovery_ns);
  field(c, e.checkpoint_valid); field(c, e.checkpoint_stamp_s); field(c, e.checkpoint_theta_hat);
  field(c, e.checkpoint_max_age_s);
}

template <typename Coder, typename S>
void sensor_fields(Coder& c, S& s) noexcept {
  field(c, s.valid); field(c, s.mission_running); field(c, s.seq); field(c, s.stamp_s);
  field(c, s.plant_send_ns); field(c, s.received_ns); field(c, s.eta); field(c, s.nu); field(c, s.tick);
}

template <typename Coder, typename N>
void neighbour_fields(Coder& c, N& n) noexcept {
  field(c, n.vessel_id); field(c, n.seq); field(c, n.stamp_s); field(c, n.received_ns); field(c, n.eta); field(c, n.nu);
}

template <typename Coder, typename R>
void reference_fields(Coder& c, R& r) noexcept {
  field(c, r.kind); field(c, r.origin_m); field(c, r.speed_mps); field(c, r.amplitude_m);
  field(c, r.angular_frequency_radps); field(c, r.course_rad); field(c, r.radius_m);
}

// The mission's header; the phases follow (phase_count of them, vessel_count offsets each).
template <typename Coder, typename M>
void mission_head_fields(Coder& c, M& m) noexcept {
  field(c, m.valid); field(c, m.epoch); field(c, m.state); field(c, m.vessel_count); field(c, m.duration_s);
  reference_fields(c, m.reference);
  field(c, m.formation.phase_count); field(c, m.formation.vessel_count);
}

template <typename Coder, typename O>
void output_fields(Coder& c, O& o) noexcept {
  field(c, o.publish_command); field(c, o.mode); field(c, o.mode_reasons); field(c, o.tau_n); field(c, o.theta_hat);
}

}  // namespace flotilla::record::detail

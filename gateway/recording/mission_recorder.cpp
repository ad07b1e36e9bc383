#include "gateway/recording/mission_recorder.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "firmware/control/reference.hpp"
#include "model/vessel_dynamics.hpp"

namespace flotilla::gateway {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();  // a diverged vessel shows, not hides
}  // namespace

const char* lost_cause_name(std::uint8_t cause) { return vessel_loss_name(static_cast<VesselLoss>(cause)); }

MissionRecorder::MissionRecorder(const GatewayConfig& config)
    : reference_(config.reference),
      formation_(config.formation),
      schedule_(SampleSchedule::make(config.duration_s, config.sample_period_s, config.control_rate_hz)),
      assembler_(config.vessel_count, schedule_.final_seq),
      run_(config.formation) {
  positions_m_.reserve(static_cast<std::size_t>(config.vessel_count));
  commands_saturated_.assign(static_cast<std::size_t>(config.vessel_count), 0.0);
}

std::size_t MissionRecorder::process() {
  std::size_t moved = 0;
  CompleteTick tick;
  while (assembler_.pop_complete(tick)) {
    ++moved;
    ++ticks_recorded_;
    const double t_s = schedule_.time_s(tick.seq);
    const ReferenceState origin = evaluate_reference(reference_, t_s);

    positions_m_.clear();
    latest_rows_.clear();
    double max_error_m = 0.0;
    int tripped = 0;
    for (const VesselTruth& v : tick.vessels) {
      positions_m_.push_back(v.eta.head<2>());
      const Pose eta_d = reference_for_offset(origin, formation_.offset(v.vessel_id, t_s)).eta_d;
      const double error_m = (v.eta.head<2>() - eta_d.head<2>()).norm();
      max_error_m = std::isnan(error_m) || std::isnan(max_error_m) ? kNaN : std::max(max_error_m, error_m);
      if (v.watchdog_tripped) ++tripped;
      const std::size_t index = static_cast<std::size_t>(v.vessel_id - 1);
      if (index < commands_saturated_.size()) commands_saturated_[index] = static_cast<double>(v.commands_saturated);
      if (v.lost_cause != 0 && std::none_of(lost_.begin(), lost_.end(),
                                            [&](const LostVessel& l) { return l.vessel_id == v.vessel_id; }))
        lost_.push_back(LostVessel{v.vessel_id, v.lost_stamp_s, v.lost_cause});
      latest_rows_.push_back(TrajectoryRow{t_s, v.vessel_id, v.eta, v.nu, eta_d, v.tau_applied_n});
      if (schedule_.records(tick.seq)) run_.add_row(latest_rows_.back());
    }
    if (schedule_.records(tick.seq)) ++sample_times_;
    run_.track_separation(positions_m_);

    double min_distance_m = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < positions_m_.size(); ++i) {
      for (std::size_t j = i + 1; j < positions_m_.size(); ++j) {
        const double d_m = (positions_m_[i] - positions_m_[j]).norm();
        min_distance_m = std::isnan(d_m) || std::isnan(min_distance_m) ? kNaN : std::min(min_distance_m, d_m);
      }
    }
    latest_ = FleetSnapshot{true, tick.seq, t_s, min_distance_m, max_error_m, tripped, static_cast<int>(lost_.size())};
    if (tick.seq == schedule_.final_seq) final_recorded_ = true;
  }
  return moved;
}

}  // namespace flotilla::gateway

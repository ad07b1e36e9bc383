#include "harness/lockstep_link_faults.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace flotilla {

LockstepLinkFaults::LockstepLinkFaults(const FaultTimeline& timeline, std::int32_t own_endpoint, double duration_s,
                                       double control_rate_hz, std::uint64_t seed)
    : timeline_(timeline),
      own_endpoint_(own_endpoint),
      duration_s_(duration_s),
      control_rate_hz_(control_rate_hz),
      period_ns_(std::llround(1e9 / control_rate_hz)) {
  links_.reserve(static_cast<std::size_t>(kFaultEndpointCount));
  for (std::int32_t source = 0; source < kFaultEndpointCount; ++source) {
    links_.push_back(IncomingLink{NetworkFaultSchedule(timeline, source, duration_s),
                                  dds::faults::LinkFaultModel(dds::faults::link_seed(seed, source, own_endpoint_)), 0,
                                  false, 0});
  }
}

bool LockstepLinkFaults::sensor_dropped(double t_s) const {
  for (const FaultSpec& f : timeline_) {
    if (f.kind == FaultKind::kSensorDropout && fault_endpoint_of_vessel(f.vessel) == own_endpoint_ &&
        f.active_at(t_s, duration_s_)) {
      return true;
    }
  }
  return false;
}

std::uint64_t LockstepLinkFaults::late_ticks(std::int32_t source, std::uint64_t seq) {
  if (source < 0 || source >= kFaultEndpointCount || source == own_endpoint_) return 0;
  IncomingLink& link = links_[static_cast<std::size_t>(source)];
  if (link.decided_any && seq <= link.last_seq) return 0;  // already decided: not drawn again
  link.decided_any = true;
  link.last_seq = seq;

  const double t_s = static_cast<double>(seq) / control_rate_hz_;
  if (source == kFaultEndpointPlant && sensor_dropped(t_s)) {
    ++lost_;
    return kLost;
  }
  const std::uint64_t mask = link.schedule.active_mask(t_s, own_endpoint_);
  if (mask != link.active_mask) {  // a fault began or ended on this link: the merged spec in force
    link.model.configure(link.schedule.spec_at(own_endpoint_, t_s));
    link.active_mask = mask;
  }
  if (mask == 0) return 0;

  // Saturating, never a signed overflow (a forged sequence is bounded by validation first).
  const auto max_seq = static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max() / period_ns_);
  const std::int64_t sent_ns = seq > max_seq ? std::numeric_limits<std::int64_t>::max() : static_cast<std::int64_t>(seq) * period_ns_;
  const dds::faults::LinkDecision decision = link.model.decide(sent_ns);
  if (decision.copies == 0) {
    ++lost_;
    return kLost;
  }
  std::int64_t arrival_ns = decision.release_ns[0];
  if (decision.copies > 1) arrival_ns = std::min(arrival_ns, decision.release_ns[1]);
  const auto late = static_cast<std::uint64_t>(std::max<std::int64_t>(arrival_ns - sent_ns, 0) / period_ns_);
  if (late > 0) ++delayed_;
  return late;
}

}  // namespace flotilla

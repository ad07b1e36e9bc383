#include "harness/network_fault_schedule.hpp"

namespace flotilla {
namespace {

bool is_network(const FaultSpec& f) { return fault_class(f.kind) == FaultClass::kNetwork; }

// Copies the fields that the fault's kind sets (fault_timeline.hpp) into `out`.
void merge_into(const FaultSpec& f, dds::faults::LinkFaultSpec& out) {
  const dds::faults::LinkFaultSpec& in = f.link;
  switch (f.kind) {
    case FaultKind::kLoss: out.loss_probability = in.loss_probability; break;
    case FaultKind::kBurstyLoss:
      out.gilbert_elliott = true;
      out.p_good_to_bad = in.p_good_to_bad;
      out.p_bad_to_good = in.p_bad_to_good;
      out.loss_in_good = in.loss_in_good;
      out.loss_in_bad = in.loss_in_bad;
      break;
    case FaultKind::kDelay:
      out.delay_ms = in.delay_ms;
      out.jitter_ms = in.jitter_ms;
      break;
    case FaultKind::kDuplicate: out.duplicate_probability = in.duplicate_probability; break;
    case FaultKind::kReorder:
      out.reorder_probability = in.reorder_probability;
      out.reorder_delay_ms = in.reorder_delay_ms;
      break;
    case FaultKind::kPartition: out.partition = true; break;
    default: break;
  }
}

}  // namespace

NetworkFaultSchedule::NetworkFaultSchedule(const FaultTimeline& timeline, std::int32_t source, double duration_s)
    : timeline_(timeline), source_(source), duration_s_(duration_s) {}

dds::faults::LinkFaultSpec NetworkFaultSchedule::spec_at(std::int32_t destination, double t_s) const {
  dds::faults::LinkFaultSpec spec;
  for (const FaultSpec& f : timeline_) {
    if (is_network(f) && f.active_at(t_s, duration_s_) && f.links.contains(source_, destination)) merge_into(f, spec);
  }
  return spec;
}

std::uint64_t NetworkFaultSchedule::active_mask(double t_s, std::int32_t destination) const {
  static_assert(kMaxFaults <= 64, "the active set is one 64-bit mask");
  std::uint64_t mask = 0;
  for (std::size_t k = 0; k < timeline_.count; ++k) {
    const FaultSpec& f = timeline_[k];
    if (is_network(f) && f.active_at(t_s, duration_s_) && (destination < 0 || f.links.contains(source_, destination)))
      mask |= std::uint64_t{1} << k;
  }
  return mask;
}

int NetworkFaultSchedule::apply(double t_s, dds::faults::FaultTable& table) {
  const std::uint64_t mask = active_mask(t_s);
  if (mask == active_mask_) return 0;
  active_mask_ = mask;
  int changed = 0;
  std::string error;
  for (std::int32_t destination = 0; destination < kFaultEndpointCount; ++destination) {
    if (destination == source_) continue;
    const dds::faults::LinkFaultSpec spec = spec_at(destination, t_s);
    const dds::faults::LinkFaultSpec before = table.link(source_, destination);
    if (spec.active() == before.active() && !spec.active()) continue;
    // The loader validated every fault; a merge of valid specs is valid.
    if (table.set_link(source_, destination, spec, error)) ++changed;
  }
  return changed;
}

}  // namespace flotilla

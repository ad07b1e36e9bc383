#include "harness/fault_record.hpp"

#include <nlohmann/json.hpp>

#include "common/rt/mono_clock.hpp"

namespace flotilla {

std::uint64_t active_faults(const FaultTimeline& timeline, FaultClass cls, double t_s, double duration_s) {
  static_assert(kMaxFaults <= 64, "the active set is one 64-bit mask");
  std::uint64_t mask = 0;
  for (std::size_t k = 0; k < timeline.count; ++k) {
    if (fault_class(timeline[k].kind) == cls && timeline[k].active_at(t_s, duration_s)) mask |= std::uint64_t{1} << k;
  }
  return mask;
}

FaultRecord::FaultRecord(const FaultTimeline& timeline, std::string process, std::string path)
    : timeline_(timeline), process_(std::move(process)), path_(std::move(path)) {}

FaultRecord::~FaultRecord() {
  if (file_ != nullptr) std::fclose(file_);
}

void FaultRecord::update(std::uint64_t active_mask, double t_s) {
  const std::uint64_t changed = active_mask ^ mask_;
  if (changed == 0) return;
  mask_ = active_mask;
  if (path_.empty()) return;
  for (std::size_t k = 0; k < timeline_.count; ++k) {
    if ((changed >> k) & 1u) write(k, ((active_mask >> k) & 1u) != 0, t_s);
  }
  if (file_ != nullptr && std::fflush(file_) != 0) failed_ = true;
}

void FaultRecord::write(std::size_t fault, bool start, double t_s) {
  if (file_ == nullptr && !failed_) {
    file_ = std::fopen(path_.c_str(), "a");
    failed_ = file_ == nullptr;
  }
  if (file_ == nullptr) return;
  const double mono_s = static_cast<double>(rt::monotonic_now_ns()) * 1e-9;
  const FaultSpec& f = timeline_[fault];
  const nlohmann::ordered_json line = {{"process", process_},       {"kind", fault_kind_name(f.kind)},
                                       {"start_s", f.start_s},       {"vessel", f.vessel},
                                       {"event", start ? "start" : "end"}, {"mission_time_s", t_s},
                                       {"t_monotonic_s", mono_s}};
  if (std::fprintf(file_, "%s\n", line.dump().c_str()) < 0)
    failed_ = true;
}

}  // namespace flotilla

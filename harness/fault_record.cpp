#include "harness/fault_record.hpp"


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
  if (std::fprintf(file_,
                   "{\"process\": \"%s\", \"kind\": \"%s\", \"start_s\": %.17g, \"vessel\": %d, \"event\": \"%s\", "
                   "\"mission_time_s\": %.9f, \"t_monotonic_s\": %.9f}\n",
                   process_.c_str(), fault_kind_name(f.kind), f.start_s, static_cast<int>(f.vessel),
                   start ? "start" : "end", t_s, mono_s) < 0)
    failed_ = true;
}

}  // namespace flotilla

// The record of when the faults of a scenario's timeline started and ended, as the process that
// makes them saw it (the plant its sensor and actuator faults, a vessel or the plant the network
// faults on its outgoing links): one JSON line per change, appended to a file opened at the first
// one, so that a restarted process adds to its earlier life's record:
//   {"process": "vessel-2", "kind": "partition", "start_s": 30, "vessel": 0, "event": "start",
//    "mission_time_s": 30.000000000, "t_monotonic_s": 1234.567890123}
// kind, start_s (as scheduled) and vessel (0: none) name the timeline's entry (a process may hold
// only a part of the timeline); mission_time_s is the process's mission time when it first applied
// (or stopped applying) the fault. The campaign (tools/faults) measures detection latency from it.
// Pure: standard C I/O, no Fast DDS, no spdlog.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>

#include "harness/fault_timeline.hpp"

namespace flotilla {

// Which faults of `cls` in the timeline are active at t_s (bit k: entry k), whatever their links
// or vessel.
std::uint64_t active_faults(const FaultTimeline& timeline, FaultClass cls, double t_s, double duration_s);

class FaultRecord {
 public:
  // path empty: nothing is recorded. `process`: "plant", "vessel-<id>", ...
  FaultRecord(const FaultTimeline& timeline, std::string process, std::string path);
  ~FaultRecord();
  FaultRecord(const FaultRecord&) = delete;
  FaultRecord& operator=(const FaultRecord&) = delete;

  // The faults this process applies at mission time t_s: a line for each bit that changed since
  // the last call (the first call: each bit set). Cheap when nothing changed.
  void update(std::uint64_t active_mask, double t_s);
  bool failed() const { return failed_; }  // the file could not be opened or written

 private:
  void write(std::size_t fault, bool start, double t_s);

  const FaultTimeline& timeline_;
  std::string process_;
  std::string path_;
  std::FILE* file_ = nullptr;
  std::uint64_t mask_ = 0;
  bool failed_ = false;
};

}  // namespace flotilla

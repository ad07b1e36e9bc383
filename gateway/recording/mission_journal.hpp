// The gateway's journal of a mission, so that a gateway restarted after its own loss (the fault
// stop_gateway, or a crash) rejoins the running mission with the same epoch and keeps the record
// whole. An append-only file: a header (the fleet size, final tick and control rate it belongs
// to), then one record per truth and telemetry sample the gateway took, in the order it took
// them, a record when the mission started (its epoch and the monotonic instants of the gateway's
// and the mission's start) and one per rejoin. Every record carries a CRC-32. Reading stops at
// the first torn or damaged record and keeps everything before it; the writer then appends after
// that point. Appends are handed to the kernel with write(2) at every flush, without fsync: the
// journal guards against the gateway's death, not a power cut. Pure (POSIX, no Fast DDS, no
// logging): errors are returned.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "gateway/recording/telemetry_log.hpp"
#include "gateway/recording/truth_assembler.hpp"

namespace flotilla::gateway {

// What the journal belongs to: a rejoining gateway refuses a journal of another mission.
struct JournalMission {
  std::int32_t vessel_count = 0;
  std::uint64_t final_seq = 0;
  double control_rate_hz = 0.0;
};

struct JournalStart {
  std::uint32_t epoch = 0;              // of the running FormationCommand
  std::int64_t gateway_start_ns = 0;    // CLOCK_MONOTONIC (std::chrono::steady_clock), system-wide
  std::int64_t mission_start_ns = 0;
};

struct JournalContent {
  JournalMission mission;
  std::optional<JournalStart> start;  // absent: the gateway was lost before the mission started
  std::vector<VesselTruth> truth;              // in the order taken
  std::vector<TelemetryRecord> telemetry;      // in the order taken
  std::vector<std::int64_t> rejoins_ns;        // CLOCK_MONOTONIC of each earlier rejoin
  std::size_t valid_bytes = 0;                 // header and whole records; a torn tail follows
  std::size_t damaged_bytes = 0;               // after valid_bytes (0: none)
};

enum class JournalRead { kOk, kMissing, kBad };

// kBad (with `why`) for an unreadable file, a bad header or a journal of another mission.
JournalRead read_journal(const std::string& path, const JournalMission& expected, JournalContent& out,
                         std::string& why);

class JournalWriter {
 public:
  JournalWriter() = default;
  ~JournalWriter();
  JournalWriter(const JournalWriter&) = delete;
  JournalWriter& operator=(const JournalWriter&) = delete;

  // A new journal (an existing file is replaced) with its header written.
  bool create(const std::string& path, const JournalMission& mission, std::string& error);
  // Appends after the first `valid_bytes` of an existing journal (a torn tail is cut off).
  bool reopen(const std::string& path, std::size_t valid_bytes, std::string& error);
  bool is_open() const { return fd_ >= 0; }

  // Buffered until flush().
  void add(const VesselTruth& truth);
  void add(const TelemetryRecord& telemetry);
  void add_start(const JournalStart& start);
  void add_rejoin(std::int64_t monotonic_ns);

  // Writes what is buffered; false (with the reason) if the kernel did not take all of it.
  bool flush(std::string& error);
  void close();

 private:
  void add_record(std::uint8_t kind, const unsigned char* payload, std::size_t n);

  int fd_ = -1;
  std::string path_;
  std::vector<unsigned char> buffer_;
};

}  // namespace flotilla::gateway

#include "gateway/recording/mission_journal.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <type_traits>

#include "common/results/atomic_file.hpp"

namespace flotilla::gateway {

namespace {

constexpr char kMagic[8] = {'F', 'L', 'T', 'G', 'W', 'J', '0', '1'};
constexpr std::size_t kHeaderBytes = sizeof(kMagic) + 4 + 8 + 8 + 4;  // magic, count, final seq, rate, crc
constexpr std::size_t kRecordOverhead = 1 + 2 + 4;                     // kind, payload length, crc

constexpr std::uint8_t kTruth = 'T';
constexpr std::uint8_t kTelemetry = 'L';
constexpr std::uint8_t kStart = 'S';
constexpr std::uint8_t kRejoin = 'R';

constexpr std::size_t kTruthBytes = 4 + 8 + 8 + 9 * 8 + 1 + 8 + 1 + 8;
constexpr std::size_t kStartBytes = 4 + 8 + 8;
// Telemetry records are copied whole: the journal is read back on the machine that wrote it.
static_assert(std::is_trivially_copyable_v<TelemetryRecord>);
static_assert(sizeof(TelemetryRecord) < 65536);

void put_vector3(unsigned char* b, std::size_t& at, const Vector3& v) {
  for (int k = 0; k < 3; ++k) put_field(b, at, v(k));
}
Vector3 get_vector3(const unsigned char* b, std::size_t& at) {
  Vector3 v;
  for (int k = 0; k < 3; ++k) v(k) = get_field<double>(b, at);
  return v;
}

std::string errno_text(const std::string& path, const char* what) {
  return path + ": " + what + ": " + std::strerror(errno);
}

}  // namespace

namespace {

VesselTruth get_truth(const unsigned char* payload) {
  std::size_t q = 0;
  VesselTruth t;
  t.vessel_id = get_field<std::int32_t>(payload, q);
  t.seq = get_field<std::uint64_t>(payload, q);
  t.stamp_s = get_field<double>(payload, q);
  t.eta = get_vector3(payload, q);
  t.nu = get_vector3(payload, q);
  t.tau_applied_n = get_vector3(payload, q);
  t.watchdog_tripped = get_field<std::uint8_t>(payload, q) != 0;
  t.commands_saturated = get_field<std::uint64_t>(payload, q);
  t.lost_cause = get_field<std::uint8_t>(payload, q);
  t.lost_stamp_s = get_field<double>(payload, q);
  return t;
}

// One record's payload into `out`; false if its kind and size are not a known record's.
bool decode_record(std::uint8_t kind, const unsigned char* payload, std::size_t n, JournalContent& out) {
  std::size_t q = 0;
  if (kind == kTruth && n == kTruthBytes) {
    out.truth.push_back(get_truth(payload));
  } else if (kind == kTelemetry && n == sizeof(TelemetryRecord)) {
    out.telemetry.push_back(get_field<TelemetryRecord>(payload, q));
  } else if (kind == kStart && n == kStartBytes) {
    JournalStart s;
    s.epoch = get_field<std::uint32_t>(payload, q);
    s.gateway_start_ns = get_field<std::int64_t>(payload, q);
    s.mission_start_ns = get_field<std::int64_t>(payload, q);
    out.start = s;
  } else if (kind == kRejoin && n == 8) {
    out.rejoins_ns.push_back(get_field<std::int64_t>(payload, q));
  } else {
    return false;
  }
  return true;
}

// The header of `bytes` into out.mission, checked against `expected`; false with the reason.
bool read_header(const std::string& path, const std::vector<unsigned char>& bytes, const JournalMission& expected,
                 JournalContent& out, std::string& why) {
  if (bytes.size() < kHeaderBytes || std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0) {
    why = path + ": not a gateway journal (no header)";
    return false;
  }
  std::size_t at = sizeof(kMagic);
  out.mission.vessel_count = get_field<std::int32_t>(bytes.data(), at);
  out.mission.final_seq = get_field<std::uint64_t>(bytes.data(), at);
  out.mission.control_rate_hz = get_field<double>(bytes.data(), at);
  if (get_field<std::uint32_t>(bytes.data(), at) != crc32(bytes.data(), kHeaderBytes - 4)) {
    why = path + ": the header is damaged (CRC mismatch)";
    return false;
  }
  if (out.mission.vessel_count != expected.vessel_count || out.mission.final_seq != expected.final_seq ||
      out.mission.control_rate_hz != expected.control_rate_hz) {
    why = path + ": the journal of another mission (" + std::to_string(out.mission.vessel_count) + " vessels, final tick " +
          std::to_string(out.mission.final_seq) + ") than this one (" + std::to_string(expected.vessel_count) +
          " vessels, final tick " + std::to_string(expected.final_seq) + ")";
    return false;
  }
  return true;
}

}  // namespace

JournalRead read_journal(const std::string& path, const JournalMission& expected, JournalContent& out,
                         std::string& why) {
  out = JournalContent{};
  std::ifstream file(path, std::ios::binary);
  if (!file) {
    if (::access(path.c_str(), F_OK) != 0) return JournalRead::kMissing;
    why = path + ": cannot open for reading";
    return JournalRead::kBad;
  }
  const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  if (file.bad()) {
    why = path + ": read failed";
    return JournalRead::kBad;
  }
  if (!read_header(path, bytes, expected, out, why)) return JournalRead::kBad;

  std::size_t at = kHeaderBytes;
  while (at + kRecordOverhead <= bytes.size()) {
    const unsigned char* record = bytes.data() + at;
    std::size_t p = 0;
    const auto kind = get_field<std::uint8_t>(record, p);
    const auto n = static_cast<std::size_t>(get_field<std::uint16_t>(record, p));
    if (at + kRecordOverhead + n > bytes.size()) break;  // torn: the gateway died while writing it
    std::size_t crc_at = 3 + n;
    if (get_field<std::uint32_t>(record, crc_at) != crc32(record, 3 + n)) break;
    // A CRC-valid record of unknown shape: treat as damage, keep what came before.
    if (!decode_record(kind, record + 3, n, out)) break;
    at += kRecordOverhead + n;
  }
  out.valid_bytes = at;
  out.damaged_bytes = bytes.size() - at;
  return JournalRead::kOk;
}

JournalWriter::~JournalWriter() { close(); }

bool JournalWriter::create(const std::string& path, const JournalMission& mission, std::string& error) {
  close();
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    error = errno_text(path, "cannot create the journal");
    return false;
  }
  path_ = path;
  unsigned char header[kHeaderBytes];
  std::memcpy(header, kMagic, sizeof(kMagic));
  std::size_t at = sizeof(kMagic);
  put_field(header, at, mission.vessel_count);
  put_field(header, at, mission.final_seq);
  put_field(header, at, mission.control_rate_hz);
  put_field(header, at, crc32(header, at));
  buffer_.assign(header, header + kHeaderBytes);
  return flush(error);
}

bool JournalWriter::reopen(const std::string& path, std::size_t valid_bytes, std::string& error) {
  close();
  fd_ = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd_ < 0 || ::ftruncate(fd_, static_cast<off_t>(valid_bytes)) != 0) {
    error = errno_text(path, "cannot reopen the journal");
    close();
    return false;
  }
  path_ = path;
  return true;
}

void JournalWriter::add_record(std::uint8_t kind, const unsigned char* payload, std::size_t n) {
  if (fd_ < 0) return;
  const std::size_t begin = buffer_.size();
  buffer_.resize(begin + kRecordOverhead + n);
  unsigned char* record = buffer_.data() + begin;
  std::size_t at = 0;
  put_field(record, at, kind);
  put_field(record, at, static_cast<std::uint16_t>(n));
  std::memcpy(record + at, payload, n);
  at += n;
  put_field(record, at, crc32(record, at));
}

void JournalWriter::add(const VesselTruth& t) {
  unsigned char payload[kTruthBytes];
  std::size_t at = 0;
  put_field(payload, at, t.vessel_id);
  put_field(payload, at, t.seq);
  put_field(payload, at, t.stamp_s);
  put_vector3(payload, at, t.eta);
  put_vector3(payload, at, t.nu);
  put_vector3(payload, at, t.tau_applied_n);
  put_field(payload, at, static_cast<std::uint8_t>(t.watchdog_tripped ? 1 : 0));
  put_field(payload, at, t.commands_saturated);
  put_field(payload, at, t.lost_cause);
  put_field(payload, at, t.lost_stamp_s);
  add_record(kTruth, payload, at);
}

void JournalWriter::add(const TelemetryRecord& telemetry) {
  unsigned char payload[sizeof(TelemetryRecord)];
  std::memcpy(payload, &telemetry, sizeof(TelemetryRecord));
  add_record(kTelemetry, payload, sizeof(TelemetryRecord));
}

void JournalWriter::add_start(const JournalStart& start) {
  unsigned char payload[kStartBytes];
  std::size_t at = 0;
  put_field(payload, at, start.epoch);
  put_field(payload, at, start.gateway_start_ns);
  put_field(payload, at, start.mission_start_ns);
  add_record(kStart, payload, at);
}

void JournalWriter::add_rejoin(std::int64_t monotonic_ns) {
  unsigned char payload[8];
  std::size_t at = 0;
  put_field(payload, at, monotonic_ns);
  add_record(kRejoin, payload, at);
}

bool JournalWriter::flush(std::string& error) {
  std::size_t done = 0;
  while (fd_ >= 0 && done < buffer_.size()) {
    const ssize_t n = ::write(fd_, buffer_.data() + done, buffer_.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      error = errno_text(path_, "journal write failed");
      buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(done));
      return false;
    }
    done += static_cast<std::size_t>(n);
  }
  buffer_.clear();
  return true;
}

void JournalWriter::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  buffer_.clear();
}

}  // namespace flotilla::gateway

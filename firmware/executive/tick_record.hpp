// The vessel's tick record: per control tick, what the executive took in (own sample as accepted,
// the neighbour snapshot, the mission, the tick's time) and what it gave out (command, mode and
// reasons, Theta_hat), in a versioned, checksummed binary stream (format: firmware/README.md,
// "Tick records"). Replaying a record re-runs the executive bit for bit, on the host or on the
// Cortex-M7 build (port/cortex-m7). Pure: no heap, no stdio; bytes go through ByteSink/ByteSource.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>

#include "firmware/executive/vessel_executive.hpp"

namespace flotilla::record {

inline constexpr std::uint32_t kMagic = 0x43524C46u;  // "FLRC", little-endian
inline constexpr std::uint16_t kFormatVersion = 2;  // 2: ExecutiveConfig::neighbourhood

// What a stream holds after its header.
enum class StreamKind : std::uint16_t {
  kTicks = 1,    // TickInputs and TickOutputs per tick (a vessel's record)
  kOutputs = 2,  // TickOutputs per tick (a replay's result, e.g. from the Cortex-M7)
};

struct TickInputs {
  std::int64_t now_ns = 0;
  SensorSample sensor;
  NeighbourSnapshot neighbours;
  MissionSnapshot mission;
};

// The outputs a replay compares, bit for bit.
struct TickOutputs {
  bool publish_command = false;
  VesselMode mode = VesselMode::kWaiting;
  std::uint32_t mode_reasons = 0;
  Vector3 tau_n = Vector3::Zero();
  ParameterVector theta_hat = ParameterVector::Zero();
};
TickOutputs tick_outputs(const StepReport& report) noexcept;
// FNV-1a (64 bit) over the bit patterns of Theta_hat: the digest the record's outputs carry.
std::uint64_t theta_hat_digest(const ParameterVector& theta_hat) noexcept;

// One entry of the control thread's record ring (the writer thread encodes it).
struct TickEntry {
  std::uint64_t tick_index = 0;  // the executive's step count, from 1
  TickInputs inputs;
  TickOutputs outputs;
};

class ByteSink {
 public:
  virtual bool write(const void* data, std::size_t size) noexcept = 0;
 protected:
  ~ByteSink() = default;
};

class ByteSource {
 public:
  // Reads exactly `size` bytes; false at the end of the stream or on an error.
  virtual bool read(void* data, std::size_t size) noexcept = 0;
 protected:
  ~ByteSource() = default;
};

// The largest block: a tick with a full neighbour snapshot and a changed mission, or the header.
// Fields are encoded packed, none wider than in memory, so the structs bound it. (It was 4096:
// a 64-vessel mission of 4 phases alone is 4.1 KiB, and such a fleet's vessels recorded nothing.)
inline constexpr std::size_t kMaxBlockBytes =
    std::max(sizeof(TickInputs) + sizeof(TickOutputs), sizeof(ExecutiveConfig) + sizeof(StreamKind) + 16) + 64;

class RecordWriter {
 public:
  explicit RecordWriter(ByteSink& sink) noexcept : sink_(sink) {}
  bool begin(StreamKind kind, const ExecutiveConfig& config) noexcept;
  // A kTicks stream: the mission is written only when it differs from the previous tick's.
  bool write_tick(const TickEntry& entry) noexcept;
  // A kOutputs stream.
  bool write_outputs(std::uint64_t tick_index, const TickOutputs& outputs) noexcept;
  // Ticks that could not be recorded (the ring was full): a replay stops here.
  bool write_gap(std::uint64_t lost_ticks) noexcept;

 private:
  bool write_block(std::uint8_t tag, std::size_t size) noexcept;

  ByteSink& sink_;
  std::array<std::uint8_t, kMaxBlockBytes> buffer_{};
  std::array<std::uint8_t, kMaxBlockBytes> last_mission_{};
  std::size_t last_mission_size_ = 0;
};

enum class ReadStatus : std::uint8_t {
  kOk,
  kEnd,       // the stream ended cleanly after a whole block
  kGap,       // ticks were lost when recording (lost_ticks()): nothing after it can be replayed
  kTruncated, // the stream ended inside a block (a process killed while writing)
  kCorrupt,   // bad checksum, tag or field
  kVersion,   // not a record, or of another format version
};
const char* read_status_name(ReadStatus status) noexcept;

class RecordReader {
 public:
  explicit RecordReader(ByteSource& source) noexcept : source_(source) {}
  ReadStatus begin(StreamKind& kind, ExecutiveConfig& config) noexcept;
  // The next tick of a kTicks stream (the mission carried over from earlier ticks when unchanged).
  ReadStatus next_tick(TickEntry& entry) noexcept;
  // The next tick of a kOutputs stream.
  ReadStatus next_outputs(std::uint64_t& tick_index, TickOutputs& outputs) noexcept;
  std::uint64_t lost_ticks() const noexcept { return lost_ticks_; }

 private:
  ReadStatus read_block(std::uint8_t& tag, std::size_t& size) noexcept;

  ByteSource& source_;
  std::array<std::uint8_t, kMaxBlockBytes> buffer_{};
  MissionSnapshot mission_;
  std::uint64_t lost_ticks_ = 0;
};

// CRC-32 (IEEE 802.3, reflected), as the blocks carry it.
std::uint32_t crc32(const std::uint8_t* data, std::size_t size, std::uint32_t crc = 0) noexcept;

}  // namespace flotilla::record

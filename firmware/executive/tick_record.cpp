#include "firmware/executive/tick_record.hpp"

#include "firmware/executive/record_fields.hpp"

namespace flotilla::record {

namespace {

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "the record is little-endian, as its writer and readers");

// Block tags.
constexpr std::uint8_t kTagHeader = 'H';
constexpr std::uint8_t kTagTick = 'T';
constexpr std::uint8_t kTagOutputs = 'O';
constexpr std::uint8_t kTagGap = 'G';
constexpr std::size_t kBlockOverhead = 1 + 4 + 4;  // tag, payload size, CRC

using detail::Decoder;
using detail::Encoder;

void encode_mission(Encoder& e, const MissionSnapshot& m) noexcept {
  detail::mission_head_fields(e, m);
  const int phases = m.formation.phase_count < 0 ? 0 : m.formation.phase_count;
  const int vessels = m.formation.vessel_count < 0 ? 0 : m.formation.vessel_count;
  for (int k = 0; k < phases && k < kMaxFormationPhases; ++k) {
    const FormationPhase& phase = m.formation.phases[static_cast<std::size_t>(k)];
    detail::field(e, phase.effective_from_s);
    for (int i = 0; i < vessels && i < kMaxVessels; ++i) detail::field(e, phase.offsets_m[static_cast<std::size_t>(i)]);
  }
}

bool decode_mission(Decoder& d, MissionSnapshot& m) noexcept {
  m = MissionSnapshot{};
  detail::mission_head_fields(d, m);
  const int phases = m.formation.phase_count;
  const int vessels = m.formation.vessel_count;
  if (!d.ok || phases < 0 || phases > kMaxFormationPhases || vessels < 0 || vessels > kMaxVessels) return false;
  for (int k = 0; k < phases; ++k) {
    FormationPhase& phase = m.formation.phases[static_cast<std::size_t>(k)];
    detail::field(d, phase.effective_from_s);
    for (int i = 0; i < vessels; ++i) detail::field(d, phase.offsets_m[static_cast<std::size_t>(i)]);
  }
  return d.ok;
}

void encode_inputs_head(Encoder& e, const TickEntry& entry) noexcept {
  detail::field(e, entry.tick_index);
  detail::field(e, entry.inputs.now_ns);
  detail::sensor_fields(e, entry.inputs.sensor);
  const int count = entry.inputs.neighbours.count;
  const std::uint8_t listed = static_cast<std::uint8_t>(count < 0 ? 0 : (count > kMaxNeighbours ? kMaxNeighbours : count));
  detail::field(e, listed);
  for (int k = 0; k < listed; ++k) detail::neighbour_fields(e, entry.inputs.neighbours.entries[static_cast<std::size_t>(k)]);
}

void put_u32(std::uint8_t* at, std::uint32_t v) noexcept { std::memcpy(at, &v, 4); }
std::uint32_t get_u32(const std::uint8_t* at) noexcept {
  std::uint32_t v = 0;
  std::memcpy(&v, at, 4);
  return v;
}

}  // namespace

std::uint32_t crc32(const std::uint8_t* data, std::size_t size, std::uint32_t crc) noexcept {
  static constexpr std::uint32_t kNibble[16] = {
      0x00000000u, 0x1DB71064u, 0x3B6E20C8u, 0x26D930ACu, 0x76DC4190u, 0x6B6B51F4u, 0x4DB26158u, 0x5005713Cu,
      0xEDB88320u, 0xF00F9344u, 0xD6D6A3E8u, 0xCB61B38Cu, 0x9B64C2B0u, 0x86D3D2D4u, 0xA00AE278u, 0xBDBDF21Cu};
  crc = ~crc;
  for (std::size_t k = 0; k < size; ++k) {
    crc ^= data[k];
    crc = (crc >> 4) ^ kNibble[crc & 0x0Fu];
    crc = (crc >> 4) ^ kNibble[crc & 0x0Fu];
  }
  return ~crc;
}

TickOutputs tick_outputs(const StepReport& report) noexcept {
  TickOutputs out;
  out.publish_command = report.publish_command;
  out.mode = report.mode;
  out.mode_reasons = report.mode_reasons;
  out.tau_n = report.tau_n;
  out.theta_hat = report.theta_hat;
  return out;
}

std::uint64_t theta_hat_digest(const ParameterVector& theta_hat) noexcept {
  std::uint64_t hash = 0xCBF29CE484222325ull;
  for (int k = 0; k < kParameterCount; ++k) {
    std::uint8_t bytes[8];
    const double v = theta_hat(k);
    std::memcpy(bytes, &v, 8);
    for (const std::uint8_t b : bytes) hash = (hash ^ b) * 0x100000001B3ull;
  }
  return hash;
}

const char* read_status_name(ReadStatus status) noexcept {
  switch (status) {
    case ReadStatus::kOk: return "ok";
    case ReadStatus::kEnd: return "end";
    case ReadStatus::kGap: return "gap (ticks lost while recording)";
    case ReadStatus::kTruncated: return "truncated";
    case ReadStatus::kCorrupt: return "corrupt (bad checksum or field)";
    case ReadStatus::kVersion: return "not a tick record of this format version";
  }
  return "?";
}

// A block: tag (1 byte), payload size (u32), payload, CRC-32 of tag, size and payload (u32).
// The payload is in buffer_ from offset 5.
bool RecordWriter::write_block(std::uint8_t tag, std::size_t size) noexcept {
  buffer_[0] = tag;
  put_u32(&buffer_[1], static_cast<std::uint32_t>(size));
  put_u32(&buffer_[5 + size], crc32(buffer_.data(), 5 + size));
  return sink_.write(buffer_.data(), size + kBlockOverhead);
}

bool RecordWriter::begin(StreamKind kind, const ExecutiveConfig& config) noexcept {
  Encoder e(&buffer_[5], buffer_.size() - kBlockOverhead);
  detail::field(e, kMagic);
  detail::field(e, kFormatVersion);
  detail::field(e, kind);
  detail::config_fields(e, config);
  last_mission_size_ = 0;
  return e.ok && write_block(kTagHeader, e.size());
}

bool RecordWriter::write_tick(const TickEntry& entry) noexcept {
  // The mission first into the spare buffer, to see whether it changed.
  std::array<std::uint8_t, kMaxBlockBytes> mission{};
  Encoder m(mission.data(), mission.size());
  encode_mission(m, entry.inputs.mission);
  const bool changed = m.size() != last_mission_size_ || std::memcmp(mission.data(), last_mission_.data(), m.size()) != 0;
  Encoder e(&buffer_[5], buffer_.size() - kBlockOverhead);
  encode_inputs_head(e, entry);
  detail::field(e, changed);
  if (changed) {
    for (std::size_t k = 0; k < m.size(); ++k) detail::field(e, mission[k]);
    last_mission_ = mission;
    last_mission_size_ = m.size();
  }
  detail::output_fields(e, entry.outputs);
  return m.ok && e.ok && write_block(kTagTick, e.size());
}

bool RecordWriter::write_outputs(std::uint64_t tick_index, const TickOutputs& outputs) noexcept {
  Encoder e(&buffer_[5], buffer_.size() - kBlockOverhead);
  detail::field(e, tick_index);
  detail::output_fields(e, outputs);
  return e.ok && write_block(kTagOutputs, e.size());
}

bool RecordWriter::write_gap(std::uint64_t lost_ticks) noexcept {
  Encoder e(&buffer_[5], buffer_.size() - kBlockOverhead);
  detail::field(e, lost_ticks);
  return e.ok && write_block(kTagGap, e.size());
}

ReadStatus RecordReader::read_block(std::uint8_t& tag, std::size_t& size) noexcept {
  if (!source_.read(buffer_.data(), 1)) return ReadStatus::kEnd;
  if (!source_.read(&buffer_[1], 4)) return ReadStatus::kTruncated;
  tag = buffer_[0];
  size = get_u32(&buffer_[1]);
  if (size > buffer_.size() - kBlockOverhead) return ReadStatus::kCorrupt;
  if (!source_.read(&buffer_[5], size + 4)) return ReadStatus::kTruncated;
  if (crc32(buffer_.data(), 5 + size) != get_u32(&buffer_[5 + size])) return ReadStatus::kCorrupt;
  return ReadStatus::kOk;
}

ReadStatus RecordReader::begin(StreamKind& kind, ExecutiveConfig& config) noexcept {
  std::uint8_t tag = 0;
  std::size_t size = 0;
  const ReadStatus status = read_block(tag, size);
  if (status != ReadStatus::kOk) return status == ReadStatus::kEnd ? ReadStatus::kTruncated : status;
  if (tag != kTagHeader) return ReadStatus::kVersion;
  Decoder d(&buffer_[5], size);
  std::uint32_t magic = 0;
  std::uint16_t version = 0;
  detail::field(d, magic);
  detail::field(d, version);
  if (!d.ok || magic != kMagic || version != kFormatVersion) return ReadStatus::kVersion;
  detail::field(d, kind);
  config = ExecutiveConfig{};
  detail::config_fields(d, config);
  mission_ = MissionSnapshot{};
  return d.ok && d.at_end() ? ReadStatus::kOk : ReadStatus::kCorrupt;
}

ReadStatus RecordReader::next_tick(TickEntry& entry) noexcept {
  std::uint8_t tag = 0;
  std::size_t size = 0;
  const ReadStatus status = read_block(tag, size);
  if (status != ReadStatus::kOk) return status;
  Decoder d(&buffer_[5], size);
  if (tag == kTagGap) {
    detail::field(d, lost_ticks_);
    return ReadStatus::kGap;
  }
  if (tag != kTagTick) return ReadStatus::kCorrupt;
  entry = TickEntry{};
  detail::field(d, entry.tick_index);
  detail::field(d, entry.inputs.now_ns);
  detail::sensor_fields(d, entry.inputs.sensor);
  std::uint8_t listed = 0;
  detail::field(d, listed);
  if (listed > kMaxNeighbours) return ReadStatus::kCorrupt;
  entry.inputs.neighbours.count = listed;
  for (int k = 0; k < listed; ++k) detail::neighbour_fields(d, entry.inputs.neighbours.entries[static_cast<std::size_t>(k)]);
  bool changed = false;
  detail::field(d, changed);
  if (changed && !decode_mission(d, mission_)) return ReadStatus::kCorrupt;
  entry.inputs.mission = mission_;
  detail::output_fields(d, entry.outputs);
  return d.ok && d.at_end() ? ReadStatus::kOk : ReadStatus::kCorrupt;
}

ReadStatus RecordReader::next_outputs(std::uint64_t& tick_index, TickOutputs& outputs) noexcept {
  std::uint8_t tag = 0;
  std::size_t size = 0;
  const ReadStatus status = read_block(tag, size);
  if (status != ReadStatus::kOk) return status;
  if (tag != kTagOutputs) return ReadStatus::kCorrupt;
  Decoder d(&buffer_[5], size);
  outputs = TickOutputs{};
  detail::field(d, tick_index);
  detail::output_fields(d, outputs);
  return d.ok && d.at_end() ? ReadStatus::kOk : ReadStatus::kCorrupt;
}

}  // namespace flotilla::record

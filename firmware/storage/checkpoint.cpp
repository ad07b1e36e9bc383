#include "firmware/storage/checkpoint.hpp"

#include <array>
#include <cmath>
#include <cstring>

#include "common/results/atomic_file.hpp"

namespace flotilla {
namespace {

constexpr char kMagic[8] = {'F', 'L', 'O', 'T', 'C', 'K', 'P', '1'};
constexpr std::uint32_t kVersion = 1;
constexpr std::size_t kPayloadBytes = 8 + 4 + 4 + 8 + 8 * kParameterCount;
constexpr std::size_t kFileBytes = kPayloadBytes + 4;
using Buffer = std::array<unsigned char, kFileBytes>;

}  // namespace

bool write_checkpoint(const std::string& path, const VesselCheckpoint& c, std::string& error) {
  Buffer b{};
  std::size_t at = 0;
  std::memcpy(b.data(), kMagic, sizeof(kMagic));
  at += sizeof(kMagic);
  put_field(b.data(), at, kVersion);
  put_field(b.data(), at, c.vessel_id);
  put_field(b.data(), at, c.stamp_s);
  for (int k = 0; k < kParameterCount; ++k) put_field(b.data(), at, c.theta_hat(k));
  put_field(b.data(), at, crc32(b.data(), kPayloadBytes));
  return write_file_atomically(path, b.data(), b.size(), FileSync::kDurable, error);
}

CheckpointRead read_checkpoint(const std::string& path, std::int32_t vessel_id, VesselCheckpoint& out,
                               std::string& why) {
  Buffer b{};
  const FileRead read = read_exact_file(path, b.data(), b.size(), why);
  if (read == FileRead::kMissing) return CheckpointRead::kMissing;
  if (read != FileRead::kOk) return CheckpointRead::kCorrupt;
  if (std::memcmp(b.data(), kMagic, sizeof(kMagic)) != 0) {
    why = path + ": not a Flotilla checkpoint (bad magic)";
    return CheckpointRead::kCorrupt;
  }
  std::size_t at = sizeof(kMagic);
  const auto version = get_field<std::uint32_t>(b.data(), at);
  VesselCheckpoint c;
  c.vessel_id = get_field<std::int32_t>(b.data(), at);
  c.stamp_s = get_field<double>(b.data(), at);
  for (int k = 0; k < kParameterCount; ++k) c.theta_hat(k) = get_field<double>(b.data(), at);
  const auto stored_crc = get_field<std::uint32_t>(b.data(), at);
  if (stored_crc != crc32(b.data(), kPayloadBytes)) {
    why = path + ": CRC mismatch";
    return CheckpointRead::kCorrupt;
  }
  if (version != kVersion) {
    why = path + ": version " + std::to_string(version) + ", this build reads " + std::to_string(kVersion);
    return CheckpointRead::kCorrupt;
  }
  if (c.vessel_id != vessel_id) {
    why = path + ": the checkpoint of vessel " + std::to_string(c.vessel_id) + ", not " + std::to_string(vessel_id);
    return CheckpointRead::kCorrupt;
  }
  if (!std::isfinite(c.stamp_s) || c.stamp_s < 0.0 || !c.theta_hat.allFinite()) {
    why = path + ": non-finite or negative values";
    return CheckpointRead::kCorrupt;
  }
  out = c;
  return CheckpointRead::kOk;
}

}  // namespace flotilla

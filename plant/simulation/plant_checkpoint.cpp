#include "plant/simulation/plant_checkpoint.hpp"

#include <cmath>
#include <cstring>

#include "common/results/atomic_file.hpp"

namespace flotilla {
namespace {

constexpr char kMagic[8] = {'F', 'L', 'O', 'T', 'P', 'L', 'T', '1'};
constexpr std::uint32_t kVersion = 1;
constexpr std::size_t kHeaderBytes = 8 + 4 + 4 + 8;
constexpr std::size_t kVesselBytes = 4 + 6 * 8;

std::size_t file_bytes(std::size_t vessels) { return kHeaderBytes + vessels * kVesselBytes + 4; }

}  // namespace

bool write_plant_checkpoint(const std::string& path, const PlantCheckpoint& c, std::string& error) {
  const std::size_t n = c.vessel_ids.size();
  if (c.eta.size() != n || c.nu.size() != n) {
    error = "plant checkpoint: " + std::to_string(n) + " vessel ids but " + std::to_string(c.eta.size()) + " poses";
    return false;
  }
  std::vector<unsigned char> b(file_bytes(n));
  std::size_t at = 0;
  std::memcpy(b.data(), kMagic, sizeof(kMagic));
  at += sizeof(kMagic);
  put_field(b.data(), at, kVersion);
  put_field(b.data(), at, static_cast<std::uint32_t>(n));
  put_field(b.data(), at, static_cast<std::int64_t>(c.step_index));
  for (std::size_t i = 0; i < n; ++i) {
    put_field(b.data(), at, c.vessel_ids[i]);
    for (int k = 0; k < 3; ++k) put_field(b.data(), at, c.eta[i](k));
    for (int k = 0; k < 3; ++k) put_field(b.data(), at, c.nu[i](k));
  }
  put_field(b.data(), at, crc32(b.data(), at));
  return write_file_atomically(path, b.data(), b.size(), FileSync::kNone, error);
}

PlantCheckpointRead read_plant_checkpoint(const std::string& path, const std::vector<std::int32_t>& vessel_ids,
                                          PlantCheckpoint& out, std::string& why) {
  const std::size_t n = vessel_ids.size();
  std::vector<unsigned char> b(file_bytes(n));
  const FileRead read = read_exact_file(path, b.data(), b.size(), why);
  if (read == FileRead::kMissing) return PlantCheckpointRead::kMissing;
  if (read != FileRead::kOk) return PlantCheckpointRead::kCorrupt;
  if (std::memcmp(b.data(), kMagic, sizeof(kMagic)) != 0) {
    why = path + ": not a Flotilla plant checkpoint (bad magic)";
    return PlantCheckpointRead::kCorrupt;
  }
  const std::size_t payload = b.size() - 4;
  std::size_t at = payload;
  if (get_field<std::uint32_t>(b.data(), at) != crc32(b.data(), payload)) {
    why = path + ": CRC mismatch";
    return PlantCheckpointRead::kCorrupt;
  }
  at = sizeof(kMagic);
  const auto version = get_field<std::uint32_t>(b.data(), at);
  const auto count = get_field<std::uint32_t>(b.data(), at);
  if (version != kVersion || count != n) {
    why = path + ": version " + std::to_string(version) + " with " + std::to_string(count) + " vessels, this build reads " +
          std::to_string(kVersion) + " with " + std::to_string(n);
    return PlantCheckpointRead::kCorrupt;
  }
  PlantCheckpoint c;
  c.step_index = static_cast<long long>(get_field<std::int64_t>(b.data(), at));
  for (std::size_t i = 0; i < n; ++i) {
    c.vessel_ids.push_back(get_field<std::int32_t>(b.data(), at));
    Pose eta;
    BodyVelocity nu;
    for (int k = 0; k < 3; ++k) eta(k) = get_field<double>(b.data(), at);
    for (int k = 0; k < 3; ++k) nu(k) = get_field<double>(b.data(), at);
    if (c.vessel_ids.back() != vessel_ids[i] || !eta.allFinite() || !nu.allFinite()) {
      why = path + ": entry " + std::to_string(i) + " is vessel " + std::to_string(c.vessel_ids.back()) +
            " (expected " + std::to_string(vessel_ids[i]) + ") or not finite";
      return PlantCheckpointRead::kCorrupt;
    }
    c.eta.push_back(eta);
    c.nu.push_back(nu);
  }
  if (c.step_index < 0) {
    why = path + ": negative step index";
    return PlantCheckpointRead::kCorrupt;
  }
  out = c;
  return PlantCheckpointRead::kOk;
}

}  // namespace flotilla

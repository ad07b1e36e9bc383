#include "firmware/comms/checkpoint.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cmath>
#include <cstring>

namespace flotilla {
namespace {

constexpr char kMagic[8] = {'F', 'L', 'O', 'T', 'C', 'K', 'P', '1'};
constexpr std::uint32_t kVersion = 1;
constexpr std::size_t kPayloadBytes = 8 + 4 + 4 + 8 + 8 * kParameterCount;
constexpr std::size_t kFileBytes = kPayloadBytes + 4;
using Buffer = std::array<unsigned char, kFileBytes>;

std::uint32_t crc32(const unsigned char* data, std::size_t n) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) {
    crc ^= data[i];
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

template <typename T>
void put(Buffer& b, std::size_t& at, const T& value) {
  std::memcpy(b.data() + at, &value, sizeof(T));
  at += sizeof(T);
}
template <typename T>
T get(const Buffer& b, std::size_t& at) {
  T value;
  std::memcpy(&value, b.data() + at, sizeof(T));
  at += sizeof(T);
  return value;
}

std::string errno_text(const std::string& what, const std::string& path) {
  return what + " " + path + ": " + std::strerror(errno);
}

std::string folder_of(const std::string& path) {
  const auto slash = path.rfind('/');
  return slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
}

}  // namespace

bool write_checkpoint(const std::string& path, const VesselCheckpoint& c, std::string& error) {
  Buffer b{};
  std::size_t at = 0;
  std::memcpy(b.data(), kMagic, sizeof(kMagic));
  at += sizeof(kMagic);
  put(b, at, kVersion);
  put(b, at, c.vessel_id);
  put(b, at, c.stamp_s);
  for (int k = 0; k < kParameterCount; ++k) put(b, at, c.theta_hat(k));
  put(b, at, crc32(b.data(), kPayloadBytes));

  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    error = errno_text("cannot create", tmp);
    return false;
  }
  std::size_t written = 0;
  while (written < b.size()) {
    const ssize_t n = ::write(fd, b.data() + written, b.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      error = errno_text("cannot write", tmp);
      ::close(fd);
      return false;
    }
    written += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    error = errno_text("cannot fsync", tmp);
    ::close(fd);
    return false;
  }
  ::close(fd);
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    error = errno_text("cannot rename to", path);
    return false;
  }
  // The rename itself is durable once the folder is synced.
  const int dir = ::open(folder_of(path).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
  return true;
}

CheckpointRead read_checkpoint(const std::string& path, std::int32_t vessel_id, VesselCheckpoint& out,
                               std::string& why) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT) return CheckpointRead::kMissing;
    why = errno_text("cannot open", path);
    return CheckpointRead::kCorrupt;
  }
  Buffer b{};
  std::size_t got = 0;
  unsigned char extra = 0;
  while (got < b.size()) {
    const ssize_t n = ::read(fd, b.data() + got, b.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    got += static_cast<std::size_t>(n);
  }
  const bool longer = got == b.size() && ::read(fd, &extra, 1) == 1;
  ::close(fd);
  if (got != b.size() || longer) {
    why = path + ": " + std::to_string(got) + (longer ? "+" : "") + " bytes, not " + std::to_string(kFileBytes);
    return CheckpointRead::kCorrupt;
  }
  if (std::memcmp(b.data(), kMagic, sizeof(kMagic)) != 0) {
    why = path + ": not a Flotilla checkpoint (bad magic)";
    return CheckpointRead::kCorrupt;
  }
  std::size_t at = sizeof(kMagic);
  const auto version = get<std::uint32_t>(b, at);
  VesselCheckpoint c;
  c.vessel_id = get<std::int32_t>(b, at);
  c.stamp_s = get<double>(b, at);
  for (int k = 0; k < kParameterCount; ++k) c.theta_hat(k) = get<double>(b, at);
  const auto stored_crc = get<std::uint32_t>(b, at);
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

#include "common/results/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace flotilla {
namespace {

std::string errno_text(const std::string& what, const std::string& path) {
  return what + " " + path + ": " + std::strerror(errno);
}

std::string folder_of(const std::string& path) {
  const auto slash = path.rfind('/');
  return slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
}

}  // namespace

std::uint32_t crc32(const unsigned char* data, std::size_t n, std::uint32_t previous) {
  std::uint32_t crc = ~previous;
  for (std::size_t i = 0; i < n; ++i) {
    crc ^= data[i];
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

bool write_file_atomically(const std::string& path, const unsigned char* data, std::size_t n, FileSync sync,
                           std::string& error) {
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    error = errno_text("cannot create", tmp);
    return false;
  }
  std::size_t written = 0;
  while (written < n) {
    const ssize_t w = ::write(fd, data + written, n - written);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      error = errno_text("cannot write", tmp);
      ::close(fd);
      return false;
    }
    written += static_cast<std::size_t>(w);
  }
  if (sync == FileSync::kDurable && ::fsync(fd) != 0) {
    error = errno_text("cannot fsync", tmp);
    ::close(fd);
    return false;
  }
  ::close(fd);
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    error = errno_text("cannot rename to", path);
    return false;
  }
  if (sync == FileSync::kDurable) {  // the rename itself is durable once the folder is synced
    const int dir = ::open(folder_of(path).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dir >= 0) {
      ::fsync(dir);
      ::close(dir);
    }
  }
  return true;
}

FileRead read_exact_file(const std::string& path, unsigned char* data, std::size_t n, std::string& why) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT) return FileRead::kMissing;
    why = errno_text("cannot open", path);
    return FileRead::kError;
  }
  std::size_t got = 0;
  while (got < n) {
    const ssize_t r = ::read(fd, data + got, n - got);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) break;
    got += static_cast<std::size_t>(r);
  }
  unsigned char extra = 0;
  const bool longer = got == n && ::read(fd, &extra, 1) == 1;
  ::close(fd);
  if (got != n || longer) {
    why = path + ": " + std::to_string(got) + (longer ? "+" : "") + " bytes, not " + std::to_string(n);
    return FileRead::kWrongSize;
  }
  return FileRead::kOk;
}

}  // namespace flotilla

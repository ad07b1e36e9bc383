#include "gateway/app/status_channel.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>

namespace flotilla::gateway {

double monotonic_now_s() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

StatusChannel::~StatusChannel() { close(); }

bool StatusChannel::open(const std::string& path, bool append, std::string& error) {
  close();
  const int flags = O_WRONLY | O_CREAT | O_CLOEXEC | (append ? O_APPEND : O_TRUNC);
  fd_ = ::open(path.c_str(), flags, 0644);
  if (fd_ < 0) {
    error = "--status-out " + path + ": cannot open for writing: " + std::strerror(errno);
    return false;
  }
  path_ = path;
  return true;
}

bool StatusChannel::write(const StatusReport& report, std::string& error) {
  if (fd_ < 0) return true;
  const std::string line = status_json_line(report);
  std::size_t done = 0;
  while (done < line.size()) {
    const ssize_t n = ::write(fd_, line.data() + done, line.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      error = path_ + ": status write failed (" + std::strerror(errno) + "); the status channel is closed";
      close();
      return false;
    }
    done += static_cast<std::size_t>(n);
  }
  return true;
}

void StatusChannel::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

}  // namespace flotilla::gateway

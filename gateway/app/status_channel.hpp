// --status-out PATH: the gateway's status as JSON lines (gateway/recording/status_report.hpp),
// one object per line, each flushed as written (write(2) of the whole line), for the launcher
// and other tools. Without a path every call is a no-op.
#pragma once

#include <string>

#include "gateway/recording/status_report.hpp"

namespace flotilla::gateway {

// CLOCK_MONOTONIC in seconds (t_monotonic_s).
double monotonic_now_s();

class StatusChannel {
 public:
  StatusChannel() = default;
  ~StatusChannel();
  StatusChannel(const StatusChannel&) = delete;
  StatusChannel& operator=(const StatusChannel&) = delete;

  // Truncates PATH (a fresh mission) or appends to it (`append`: a rejoining gateway continues the
  // channel of the one it replaces). False with the reason if it cannot be opened.
  bool open(const std::string& path, bool append, std::string& error);
  bool is_open() const { return fd_ >= 0; }

  // Writes the report's line. A failed write closes the channel, with the reason in `error`
  // (returned false) for the caller to log once.
  bool write(const StatusReport& report, std::string& error);

  void close();

 private:
  int fd_ = -1;
  std::string path_;
};

}  // namespace flotilla::gateway

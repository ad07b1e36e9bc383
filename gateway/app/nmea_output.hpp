// Where the shore side's NMEA 0183 and AIS sentences go (`--nmea`, gateway/README.md): UDP
// datagrams to 127.0.0.1:udp_port (one per sentence, as chart plotters and gpsd take them) and,
// with a tcp_port, every client of a TCP server on 127.0.0.1:tcp_port (a client that cannot keep
// up or goes away is dropped). Never blocks the gateway's loop. POSIX sockets, no DDS.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace flotilla::gateway {

class NmeaOutput {
 public:
  NmeaOutput() = default;
  ~NmeaOutput();
  NmeaOutput(const NmeaOutput&) = delete;
  NmeaOutput& operator=(const NmeaOutput&) = delete;

  // False with the reason (naming the port) if a socket cannot be made or bound.
  bool open(std::uint16_t udp_port, std::uint16_t tcp_port, std::string& error);
  void send(const std::vector<std::string>& sentences);

  std::uint64_t datagrams_sent() const { return datagrams_; }
  std::uint64_t send_failures() const { return failures_; }
  std::uint64_t tcp_clients_seen() const { return clients_seen_; }

 private:
  void accept_clients();

  int udp_ = -1;
  int listener_ = -1;
  std::vector<int> clients_;
  std::uint16_t udp_port_ = 0;
  std::uint64_t datagrams_ = 0, failures_ = 0, clients_seen_ = 0;
};

}  // namespace flotilla::gateway

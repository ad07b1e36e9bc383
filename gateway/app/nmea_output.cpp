#include "gateway/app/nmea_output.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace flotilla::gateway {
namespace {

sockaddr_in loopback(std::uint16_t port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  return a;
}

}  // namespace

NmeaOutput::~NmeaOutput() {
  for (int fd : clients_) ::close(fd);
  if (listener_ >= 0) ::close(listener_);
  if (udp_ >= 0) ::close(udp_);
}

bool NmeaOutput::open(std::uint16_t udp_port, std::uint16_t tcp_port, std::string& error) {
  udp_port_ = udp_port;
  udp_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (udp_ < 0) {
    error = std::string("NMEA output: cannot make a UDP socket: ") + std::strerror(errno);
    return false;
  }
  if (tcp_port == 0) return true;
  listener_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  const int yes = 1;
  const sockaddr_in at = loopback(tcp_port);
  if (listener_ < 0 || ::setsockopt(listener_, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes) != 0 ||
      ::bind(listener_, reinterpret_cast<const sockaddr*>(&at), sizeof at) != 0 || ::listen(listener_, 8) != 0) {
    error = "NMEA output: cannot listen on TCP 127.0.0.1:" + std::to_string(tcp_port) + " (shore.nmea.tcp_port): " +
            std::strerror(errno);
    return false;
  }
  return true;
}

void NmeaOutput::accept_clients() {
  if (listener_ < 0) return;
  while (true) {
    const int fd = ::accept4(listener_, nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
    if (fd < 0) return;
    clients_.push_back(fd);
    ++clients_seen_;
  }
}

void NmeaOutput::send(const std::vector<std::string>& sentences) {
  if (sentences.empty()) return;
  const sockaddr_in to = loopback(udp_port_);
  for (const std::string& s : sentences) {
    // Nothing listening is not a failure (ECONNREFUSED on a later send is ignored, as on a serial line).
    if (::sendto(udp_, s.data(), s.size(), MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(&to), sizeof to) ==
        static_cast<ssize_t>(s.size())) {
      ++datagrams_;
    } else if (errno != ECONNREFUSED) {
      ++failures_;
    }
  }
  accept_clients();
  std::string all;
  for (const std::string& s : sentences) all += s;
  for (auto it = clients_.begin(); it != clients_.end();) {
    if (::send(*it, all.data(), all.size(), MSG_DONTWAIT | MSG_NOSIGNAL) != static_cast<ssize_t>(all.size())) {
      ::close(*it);
      it = clients_.erase(it);
    } else {
      ++it;
    }
  }
}

}  // namespace flotilla::gateway

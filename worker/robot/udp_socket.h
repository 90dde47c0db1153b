#pragma once

#include <netinet/in.h>

#include <cstddef>
#include <cstdint>
#include <string>

namespace ramone::robot {

// An IPv4 UDP endpoint "HOST:PORT" with a numeric host (no name lookup).
struct Endpoint {
  std::string host;
  std::uint16_t port = 0;
};

// Parses "udp://HOST:PORT" (or "HOST:PORT"). Throws std::invalid_argument naming what is
// wrong (scheme, missing port, port out of 1..65535, host not a dotted IPv4 address).
Endpoint ParseRobotUrl(const std::string& url);

// A non-blocking UDP socket (RAII). Throws std::runtime_error naming the failed call and
// errno's text.
class UdpSocket {
 public:
  // Bound to host:port (port 0: any free port).
  UdpSocket(const std::string& host, std::uint16_t port);
  ~UdpSocket();
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;

  std::uint16_t port() const { return port_; }
  int fd() const { return fd_; }

  // Sends one datagram; false (and errno kept) when the kernel refused it.
  bool SendTo(const sockaddr_in& to, const std::uint8_t* data, std::size_t n);
  // Receives one datagram if any is waiting. A zero-length datagram is a datagram (kind
  // kDatagram, size 0), not "nothing waiting": whoever reads a link must check its sender and
  // count it like any other packet.
  struct Received {
    enum class Kind : std::uint8_t {
      kNone,      // nothing waiting (EAGAIN)
      kDatagram,  // one datagram: `size` bytes (larger than capacity when it was truncated),
                  // the sender in *from
      kError,     // recvfrom failed otherwise; `error` is its errno
    };
    Kind kind = Kind::kNone;
    std::size_t size = 0;
    int error = 0;
    bool datagram() const { return kind == Kind::kDatagram; }
  };
  Received Receive(std::uint8_t* data, std::size_t capacity, sockaddr_in* from);
  // Waits up to timeout_ns for a datagram to arrive (poll); true when one is waiting.
  bool Wait(std::int64_t timeout_ns);

 private:
  int fd_ = -1;
  std::uint16_t port_ = 0;
};

sockaddr_in ToSockaddr(const Endpoint& endpoint);

}  // namespace ramone::robot

#include "worker/robot/udp_socket.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace ramone::robot {
namespace {

[[noreturn]] void Fail(const char* call) {
  throw std::runtime_error(std::string(call) + ": " + std::strerror(errno));
}

}  // namespace

Endpoint ParseRobotUrl(const std::string& url) {
  std::string rest = url;
  const std::string scheme = "udp://";
  if (rest.rfind("://") != std::string::npos) {
    if (rest.compare(0, scheme.size(), scheme) != 0) {
      throw std::invalid_argument("robot url '" + url + "': the scheme must be udp://");
    }
    rest = rest.substr(scheme.size());
  }
  const std::size_t colon = rest.rfind(':');
  if (colon == std::string::npos || colon + 1 == rest.size()) {
    throw std::invalid_argument("robot url '" + url + "': expected udp://HOST:PORT");
  }
  Endpoint e;
  e.host = rest.substr(0, colon);
  const std::string port = rest.substr(colon + 1);
  std::size_t used = 0;
  long p = 0;
  try {
    p = std::stol(port, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != port.size() || p < 1 || p > 65535) {
    throw std::invalid_argument("robot url '" + url + "': port must be 1..65535");
  }
  e.port = static_cast<std::uint16_t>(p);
  in_addr addr{};
  if (inet_pton(AF_INET, e.host.c_str(), &addr) != 1) {
    throw std::invalid_argument("robot url '" + url + "': host must be a dotted IPv4 address");
  }
  return e;
}

sockaddr_in ToSockaddr(const Endpoint& e) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(e.port);
  if (inet_pton(AF_INET, e.host.c_str(), &a.sin_addr) != 1) {
    throw std::invalid_argument("not a dotted IPv4 address: " + e.host);
  }
  return a;
}

UdpSocket::UdpSocket(const std::string& host, std::uint16_t port) {
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) Fail("socket");
  sockaddr_in a = ToSockaddr({host, port});
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0) {
    const int err = errno;
    ::close(fd_);
    errno = err;
    Fail("bind");
  }
  socklen_t len = sizeof(a);
  if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    const int err = errno;
    ::close(fd_);
    errno = err;
    Fail("getsockname");
  }
  port_ = ntohs(a.sin_port);
}

UdpSocket::~UdpSocket() {
  if (fd_ >= 0) ::close(fd_);
}

bool UdpSocket::SendTo(const sockaddr_in& to, const std::uint8_t* data, std::size_t n) {
  const ssize_t sent =
      ::sendto(fd_, data, n, 0, reinterpret_cast<const sockaddr*>(&to), sizeof(to));
  return sent == static_cast<ssize_t>(n);
}

UdpSocket::Received UdpSocket::Receive(std::uint8_t* data, std::size_t capacity,
                                       sockaddr_in* from) {
  for (;;) {
    socklen_t len = sizeof(*from);
    const ssize_t n =
        ::recvfrom(fd_, data, capacity, MSG_TRUNC, reinterpret_cast<sockaddr*>(from), &len);
    if (n >= 0) return {Received::Kind::kDatagram, static_cast<std::size_t>(n), 0};
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK) return {};
    return {Received::Kind::kError, 0, errno};
  }
}

bool UdpSocket::Wait(std::int64_t timeout_ns) {
  pollfd p{fd_, POLLIN, 0};
  timespec ts{static_cast<time_t>(timeout_ns / 1000000000),
              static_cast<long>(timeout_ns % 1000000000)};
  return ::ppoll(&p, 1, timeout_ns < 0 ? nullptr : &ts, nullptr) > 0 && (p.revents & POLLIN);
}

}  // namespace ramone::robot

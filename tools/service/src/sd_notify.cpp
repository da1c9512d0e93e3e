#include "ropetrack/service/sd_notify.hpp"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stddef.h>

namespace ropetrack::service {

bool send_notify_datagram(const std::string& socket_name, const std::string& state, std::string* error) {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  if (socket_name.empty() || (socket_name[0] != '/' && socket_name[0] != '@')) {
    return fail("NOTIFY_SOCKET '" + socket_name + "': expected an absolute path or @abstract-name");
  }
  if (socket_name.size() >= sizeof(address.sun_path)) return fail("NOTIFY_SOCKET '" + socket_name + "': name too long");
  std::memcpy(address.sun_path, socket_name.data(), socket_name.size());
  socklen_t length = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + socket_name.size());
  if (socket_name[0] == '@') {
    address.sun_path[0] = '\0';  // abstract namespace: no terminating NUL counted
  } else {
    length += 1;
  }
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return fail(std::string("socket(AF_UNIX): ") + std::strerror(errno));
  ssize_t sent;
  do {
    sent = ::sendto(fd, state.data(), state.size(), MSG_NOSIGNAL | MSG_DONTWAIT,
                    reinterpret_cast<const sockaddr*>(&address), length);
  } while (sent < 0 && errno == EINTR);
  const int saved = errno;
  ::close(fd);
  if (sent < 0) return fail("sendto(" + socket_name + "): " + std::strerror(saved));
  return true;
}

SystemdNotifier::SystemdNotifier() {
  if (const char* socket = std::getenv("NOTIFY_SOCKET")) socket_ = socket;
  const char* usec = std::getenv("WATCHDOG_USEC");
  const char* pid = std::getenv("WATCHDOG_PID");
  if (usec) {
    char* end = nullptr;
    const unsigned long long value = std::strtoull(usec, &end, 10);
    const bool for_us = !pid || std::strtoll(pid, nullptr, 10) == static_cast<long long>(::getpid());
    if (end && *end == '\0' && value > 0 && for_us) watchdog_ = std::chrono::microseconds(value);
  }
}

SystemdNotifier::SystemdNotifier(std::string socket_name, std::optional<std::chrono::microseconds> watchdog)
    : socket_(std::move(socket_name)), watchdog_(watchdog) {}

bool SystemdNotifier::notify(const std::string& state, std::string* error) const {
  if (socket_.empty()) return true;
  return send_notify_datagram(socket_, state, error);
}

}  // namespace ropetrack::service

#pragma once
// The systemd notification protocol (sd_notify(3)), without libsystemd: one datagram of
// newline-separated "KEY=value" assignments sent to the AF_UNIX SOCK_DGRAM socket named by
// $NOTIFY_SOCKET (a path, or an abstract name when it starts with '@'). The watchdog interval
// comes from $WATCHDOG_USEC, for this process only when $WATCHDOG_PID is unset or our pid.
#include <chrono>
#include <optional>
#include <string>

namespace ropetrack::service {

/// Sends `state` to the notify socket `socket_name` (as in $NOTIFY_SOCKET). False with `error`
/// on failure. Never blocks (MSG_DONTWAIT): a full socket loses the message rather than stalling.
bool send_notify_datagram(const std::string& socket_name, const std::string& state, std::string* error);

class SystemdNotifier {
 public:
  /// Reads NOTIFY_SOCKET, WATCHDOG_USEC and WATCHDOG_PID from the environment.
  SystemdNotifier();
  /// Explicit values (tests); an empty socket name disables notifications.
  SystemdNotifier(std::string socket_name, std::optional<std::chrono::microseconds> watchdog);

  bool enabled() const { return !socket_.empty(); }
  /// The watchdog timeout systemd enforces; pings are due at half of it.
  std::optional<std::chrono::microseconds> watchdog_timeout() const { return watchdog_; }

  /// Sends one state string ("READY=1", "WATCHDOG=1", "STATUS=...", "STOPPING=1" or several
  /// joined by '\n'). Returns true when sent or when notifications are disabled.
  bool notify(const std::string& state, std::string* error = nullptr) const;
  bool ready() const { return notify("READY=1"); }
  bool watchdog_ping() const { return notify("WATCHDOG=1"); }
  bool status(const std::string& text) const { return notify("STATUS=" + text); }
  bool stopping() const { return notify("STOPPING=1"); }

 private:
  std::string socket_;
  std::optional<std::chrono::microseconds> watchdog_;
};

}  // namespace ropetrack::service

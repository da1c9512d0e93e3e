#pragma once
// One reconnect for every camera (as librealsense's device_hub serves all its devices): the
// OpenNI and freenect sources hand it their reopen, and it does the rest the same way for both.
//
// After lost(), reopen attempts follow a backoff of 100 ms doubling to 2 s, or come at once when
// something says the device may be back (came_back(): a USB hot-plug, OpenNI's connect event).
// While reconnecting, wait_and_reopen() returns at least every 500 ms, so that the caller keeps
// publishing its status. interrupt() wakes any wait, the source's own streaming wait too: the
// reconnector waits on, and notifies, the source's mutex and condition variable. The counters are
// atomics, read from any thread without the source's lock.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include "ropetrack/driver/usb_watcher.hpp"

namespace ropetrack::driver {

class Reconnector {
 public:
  using Clock = std::chrono::steady_clock;
  /// Closes the device and tries to open it again; false with the reason when it cannot now.
  using Reopen = std::function<bool(std::string* why)>;

  static constexpr std::chrono::milliseconds kInitialBackoff{100};
  static constexpr std::chrono::milliseconds kMaxBackoff{2000};
  static constexpr std::chrono::milliseconds kMaxWaitWhileLost{500};

  /// `mutex` and `wake` are the source's: its streaming wait must wake on interrupt() too.
  Reconnector(std::mutex& mutex, std::condition_variable& wake, Reopen reopen);
  ~Reconnector();
  Reconnector(const Reconnector&) = delete;
  Reconnector& operator=(const Reconnector&) = delete;

  /// Starts a USB watcher whose arrivals that `matches` accepts call came_back(); without USB
  /// access here (no usbfs, a container) nothing is watched and the backoff poll does the work.
  void watch_usb(std::function<bool(const UsbCamera&)> matches);
  /// Stops the USB watcher (before the source's device code goes).
  void stop_watching();

  /// read()'s thread, when the device is found lost (after closing it): counts the loss, starts
  /// the backoff.
  void lost();
  /// Any thread: the device may be back; the next wait tries at once.
  void came_back();
  /// Any thread: wake a waiting read, which then returns (kTimeout or kReconnecting).
  void interrupt();
  /// read()'s thread: whether interrupt() was called since the last take (and forget it).
  bool take_interrupt() { return interrupted_.exchange(false); }
  /// For the source's own wait predicates.
  bool interrupt_pending() const { return interrupted_.load(); }

  enum class Outcome { kReopened, kStillLost, kInterrupted };
  /// read()'s thread, while lost: tries to reopen when due (or woken by came_back()), waiting in
  /// between, until the device is open (kReopened, counted), `deadline` or 500 ms from now has
  /// passed (kStillLost), or interrupt() (kInterrupted).
  Outcome wait_and_reopen(Clock::time_point deadline);

  int64_t lost_events() const { return lost_events_.load(); }
  int64_t reconnects() const { return reconnects_.load(); }
  /// A source's counters (copied under its lock) with this reconnect's lost_events and reconnects.
  template <class Stats>
  Stats counted(Stats stats) const {
    stats.lost_events = lost_events();
    stats.reconnects = reconnects();
    return stats;
  }
  /// Why the last reopen failed (read()'s thread).
  const std::string& last_reopen_error() const { return last_reopen_error_; }

 private:
  void notify();
  std::mutex& mutex_;
  std::condition_variable& wake_;
  Reopen reopen_;
  std::atomic<bool> came_back_{false};
  std::atomic<bool> interrupted_{false};
  std::atomic<int64_t> lost_events_{0};
  std::atomic<int64_t> reconnects_{0};
  Clock::time_point next_attempt_{};
  Clock::duration backoff_ = kInitialBackoff;
  std::string last_reopen_error_;
  std::unique_ptr<UsbWatcher> usb_;
};

}  // namespace ropetrack::driver

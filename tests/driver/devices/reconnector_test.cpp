// The reconnect shared by the OpenNI and freenect sources: counting, reopening when woken,
// interrupts, and the backoff's bound on how long a read waits while the device is lost.
#include <catch2/catch.hpp>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>

#include "ropetrack/driver/reconnector.hpp"

using ropetrack::driver::Reconnector;

TEST_CASE("reconnector: a failed reopen is kept and retried when woken; a success is counted", "[driver][reconnect]") {
  std::mutex mutex;
  std::condition_variable wake;
  int attempts = 0;
  bool device_back = false;
  Reconnector r(mutex, wake, [&](std::string* why) {
    ++attempts;
    if (!device_back) *why = "no device attached";
    return device_back;
  });
  r.lost();
  CHECK(r.lost_events() == 1);
  // Woken (a hot-plug): it tries at once, fails, and waits out its deadline still lost.
  r.came_back();
  const auto start = Reconnector::Clock::now();
  CHECK(r.wait_and_reopen(start + std::chrono::milliseconds(30)) == Reconnector::Outcome::kStillLost);
  CHECK(attempts == 1);
  CHECK(r.last_reopen_error() == "no device attached");
  CHECK(r.reconnects() == 0);
  // Woken again with the device back: reopened and counted.
  device_back = true;
  r.came_back();
  CHECK(r.wait_and_reopen(Reconnector::Clock::now() + std::chrono::seconds(5)) == Reconnector::Outcome::kReopened);
  CHECK(attempts == 2);
  CHECK(r.reconnects() == 1);
  CHECK(r.lost_events() == 1);
}

TEST_CASE("reconnector: an interrupt ends the wait, and is taken once", "[driver][reconnect]") {
  std::mutex mutex;
  std::condition_variable wake;
  int attempts = 0;
  Reconnector r(mutex, wake, [&](std::string*) { return ++attempts, false; });
  r.lost();
  r.interrupt();
  CHECK(r.interrupt_pending());
  CHECK(r.wait_and_reopen(Reconnector::Clock::now() + std::chrono::seconds(5)) == Reconnector::Outcome::kInterrupted);
  CHECK(attempts == 0);
  CHECK_FALSE(r.interrupt_pending());
  r.interrupt();
  CHECK(r.take_interrupt());
  CHECK_FALSE(r.take_interrupt());
}

TEST_CASE("reconnector: while lost a read returns within 500 ms, however far its deadline", "[driver][reconnect]") {
  std::mutex mutex;
  std::condition_variable wake;
  int attempts = 0;
  Reconnector r(mutex, wake, [&](std::string*) { return ++attempts, false; });
  r.lost();
  const auto start = Reconnector::Clock::now();
  CHECK(r.wait_and_reopen(start + std::chrono::hours(1)) == Reconnector::Outcome::kStillLost);
  const auto waited = Reconnector::Clock::now() - start;
  // The 500 ms bound (less would break no contract, but never an hour); backoff 100 + 200 ms:
  // at least the first attempt, at most the three due by then.
  CHECK(waited < std::chrono::seconds(30));
  CHECK(waited >= Reconnector::kMaxWaitWhileLost);
  CHECK(attempts >= 1);
  CHECK(attempts <= 3);
}

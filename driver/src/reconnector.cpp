#include "ropetrack/driver/reconnector.hpp"

#include <algorithm>
#include <exception>

namespace ropetrack::driver {

Reconnector::Reconnector(std::mutex& mutex, std::condition_variable& wake, Reopen reopen)
    : mutex_(mutex), wake_(wake), reopen_(std::move(reopen)) {}

Reconnector::~Reconnector() { stop_watching(); }

void Reconnector::watch_usb(std::function<bool(const UsbCamera&)> matches) {
  try {
    usb_ = std::make_unique<UsbWatcher>();
    usb_->start([this, matches = std::move(matches)](const UsbCamera& camera, bool arrived) {
      if (arrived && matches(camera)) came_back();
    });
  } catch (const std::exception&) {
    usb_.reset();
  }
}

void Reconnector::stop_watching() {
  if (usb_) usb_->stop();
  usb_.reset();
}

void Reconnector::notify() {
  std::lock_guard<std::mutex> lock(mutex_);
  wake_.notify_all();
}

void Reconnector::lost() {
  came_back_ = false;
  ++lost_events_;
  backoff_ = kInitialBackoff;
  next_attempt_ = Clock::now() + backoff_;
}

void Reconnector::came_back() {
  came_back_ = true;
  notify();
}

void Reconnector::interrupt() {
  interrupted_ = true;
  notify();
}

Reconnector::Outcome Reconnector::wait_and_reopen(Clock::time_point deadline) {
  deadline = std::min(deadline, Clock::now() + kMaxWaitWhileLost);
  while (true) {
    if (interrupted_.exchange(false)) return Outcome::kInterrupted;
    if (came_back_.exchange(false) || Clock::now() >= next_attempt_) {
      if (reopen_(&last_reopen_error_)) {
        ++reconnects_;
        return Outcome::kReopened;
      }
      backoff_ = std::min<Clock::duration>(backoff_ * 2, kMaxBackoff);
      next_attempt_ = Clock::now() + backoff_;
    }
    if (Clock::now() >= deadline) return Outcome::kStillLost;
    std::unique_lock<std::mutex> lock(mutex_);
    wake_.wait_until(lock, std::min(deadline, next_attempt_), [&] { return came_back_.load() || interrupted_.load(); });
  }
}

}  // namespace ropetrack::driver

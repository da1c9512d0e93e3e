#pragma once
// A small bounded queue between two threads. Live producers push with push_drop_oldest (a slow
// consumer loses the oldest item, counted; the producer never waits); offline producers push with
// push_wait (nothing is lost, the producer waits for room). close() wakes everybody: pops drain
// what is left, then report kClosed.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>

namespace ropetrack::service {

enum class PopResult { kItem, kTimeout, kClosed };

template <class T>
class BoundedQueue {
 public:
  explicit BoundedQueue(size_t capacity) : capacity_(capacity < 1 ? 1 : capacity) {}

  /// Never blocks. Returns false if the queue was full and its oldest item was dropped (or if it
  /// is closed, in which case `item` is dropped).
  bool push_drop_oldest(T&& item) {
    bool dropped = false;
    {
      std::lock_guard lock(mutex_);
      if (closed_) return false;
      if (items_.size() >= capacity_) {
        items_.pop_front();
        ++dropped_;
        dropped = true;
      }
      items_.push_back(std::move(item));
    }
    not_empty_.notify_one();
    return !dropped;
  }

  /// Waits for room. False if the queue was closed (the item is not queued).
  bool push_wait(T&& item) {
    {
      std::unique_lock lock(mutex_);
      not_full_.wait(lock, [&] { return closed_ || items_.size() < capacity_; });
      if (closed_) return false;
      items_.push_back(std::move(item));
    }
    not_empty_.notify_one();
    return true;
  }

  template <class Rep, class Period>
  PopResult pop_for(T& out, std::chrono::duration<Rep, Period> timeout) {
    {
      std::unique_lock lock(mutex_);
      if (!not_empty_.wait_for(lock, timeout, [&] { return closed_ || !items_.empty(); })) {
        return PopResult::kTimeout;
      }
      if (items_.empty()) return PopResult::kClosed;
      out = std::move(items_.front());
      items_.pop_front();
    }
    not_full_.notify_one();
    return PopResult::kItem;
  }

  void close() {
    {
      std::lock_guard lock(mutex_);
      closed_ = true;
    }
    not_empty_.notify_all();
    not_full_.notify_all();
  }
  /// Forgets what is queued (shutdown that must not wait for a backlog).
  void clear() {
    {
      std::lock_guard lock(mutex_);
      items_.clear();
    }
    not_full_.notify_all();
  }

  int64_t dropped() const {
    std::lock_guard lock(mutex_);
    return dropped_;
  }
  size_t size() const {
    std::lock_guard lock(mutex_);
    return items_.size();
  }
  size_t capacity() const { return capacity_; }

 private:
  const size_t capacity_;
  mutable std::mutex mutex_;
  std::condition_variable not_empty_, not_full_;
  std::deque<T> items_;
  bool closed_ = false;
  int64_t dropped_ = 0;
};

}  // namespace ropetrack::service

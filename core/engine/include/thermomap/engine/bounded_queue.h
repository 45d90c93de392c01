#pragma once
// A bounded FIFO joining two engine threads. When full, push() either blocks (offline processing: nothing
// is lost) or drops the oldest item (live input: latency stays bounded). close() ends the stream: pop()
// drains what is left, then returns nullopt.
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <mutex>
#include <optional>

namespace thermomap {

enum class OverflowPolicy { Block, DropOldest };

template <class T>
class BoundedQueue {
 public:
  explicit BoundedQueue(std::size_t capacity, OverflowPolicy policy = OverflowPolicy::Block)
      : capacity_(capacity ? capacity : 1), policy_(policy) {}

  // false when the queue is closed (the item is discarded).
  bool push(T item) {
    std::unique_lock<std::mutex> lock(m_);
    if (policy_ == OverflowPolicy::Block) {
      not_full_.wait(lock, [&] { return closed_ || q_.size() < capacity_; });
    } else if (q_.size() >= capacity_ && !closed_) {
      q_.pop_front();
      ++dropped_;
    }
    if (closed_) return false;
    q_.push_back(std::move(item));
    not_empty_.notify_one();
    return true;
  }

  std::optional<T> pop() {
    std::unique_lock<std::mutex> lock(m_);
    not_empty_.wait(lock, [&] { return closed_ || !q_.empty(); });
    if (q_.empty()) return std::nullopt;
    T item = std::move(q_.front());
    q_.pop_front();
    not_full_.notify_one();
    return item;
  }

  void close() {
    std::lock_guard<std::mutex> lock(m_);
    closed_ = true;
    not_empty_.notify_all();
    not_full_.notify_all();
  }
  // Drops everything queued and closes (cancellation).
  void abort() {
    std::lock_guard<std::mutex> lock(m_);
    dropped_ += q_.size();
    q_.clear();
    closed_ = true;
    not_empty_.notify_all();
    not_full_.notify_all();
  }

  std::size_t size() const {
    std::lock_guard<std::mutex> lock(m_);
    return q_.size();
  }
  std::size_t dropped() const {
    std::lock_guard<std::mutex> lock(m_);
    return dropped_;
  }
  std::size_t capacity() const { return capacity_; }
  bool closed() const {
    std::lock_guard<std::mutex> lock(m_);
    return closed_;
  }

 private:
  const std::size_t capacity_;
  const OverflowPolicy policy_;
  mutable std::mutex m_;
  std::condition_variable not_empty_, not_full_;
  std::deque<T> q_;
  bool closed_ = false;
  std::size_t dropped_ = 0;
};

}  // namespace thermomap

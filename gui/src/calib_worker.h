#pragma once
// The wizard's background jobs: each job runs on its own thread below the GUI's priority (nice +10), may
// post intermediate results to the GUI thread, and ends with a continuation run on the GUI thread. Cancel
// sets the job's token (the engine's callbacks see it and stop) and drops whatever the job still delivers,
// so the GUI goes on at once and never waits for the job (a job in OpenCV's solver returns when it returns;
// its result is discarded). Threads are joined when they have finished, or at exit.
#include <QObject>
#include <QString>
#include <atomic>
#include <functional>
#include <memory>
#include <mutex>

namespace thermomap::gui {

struct CalibMailbox;  // the receiver, nulled when the owner is destroyed

class CalibJob {
 public:
  using Token = std::atomic<bool>;            // true: cancelled
  using Continuation = std::function<void()>;  // runs on the GUI thread
  // The work runs on the job thread and returns what to do on the GUI thread with its result.
  using Work = std::function<Continuation(const Token& cancelled)>;

  explicit CalibJob(QObject* receiver);
  ~CalibJob();  // cancels the running job
  CalibJob(const CalibJob&) = delete;
  CalibJob& operator=(const CalibJob&) = delete;

  // Starts a job (a running one is cancelled first). on_error(message) runs on the GUI thread when the work
  // throws; a cancelled job calls neither.
  void start(Work work, std::function<void(const QString&)> on_error);
  void cancel();
  bool busy() const { return busy_; }
  // For the job the next start() begins (take it just before start() and give it to the work): from the job
  // thread, runs fn on the GUI thread unless that job was cancelled or replaced by then.
  std::function<void(Continuation)> poster() const;

 private:
  std::shared_ptr<CalibMailbox> box_;
  std::shared_ptr<Token> token_;
  std::uint64_t generation_ = 0;
  std::shared_ptr<std::atomic<std::uint64_t>> current_;
  bool busy_ = false;
};

// Newest-only delivery for display snapshots: a job calls offer() as often as it likes; the GUI gets the
// newest one at most every interval_ms (older ones are dropped).
template <class T>
class NewestSlot {
 public:
  explicit NewestSlot(int interval_ms = 66) : interval_ms_(interval_ms) {}
  // Returns true when the caller should post a delivery now (nothing queued and the interval is over).
  bool offer(std::shared_ptr<const T> v, std::int64_t now_ms) {
    std::lock_guard<std::mutex> lock(m_);
    value_ = std::move(v);
    if (queued_ || now_ms - last_ms_ < interval_ms_) return false;
    queued_ = true;
    last_ms_ = now_ms;
    return true;
  }
  // Whether an offer now would be delivered (lets a job skip building a snapshot nobody will see).
  bool due(std::int64_t now_ms) {
    std::lock_guard<std::mutex> lock(m_);
    return !queued_ && now_ms - last_ms_ >= interval_ms_;
  }
  std::shared_ptr<const T> take() {
    std::lock_guard<std::mutex> lock(m_);
    queued_ = false;
    return std::move(value_);
  }
  std::shared_ptr<const T> peek() {
    std::lock_guard<std::mutex> lock(m_);
    return value_;
  }

 private:
  std::mutex m_;
  std::shared_ptr<const T> value_;
  bool queued_ = false;
  std::int64_t last_ms_ = -1000000;
  int interval_ms_;
};

std::int64_t calibNowMs();  // steady clock

}  // namespace thermomap::gui

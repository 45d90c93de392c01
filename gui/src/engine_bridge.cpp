#include "thermomap/gui/engine_bridge.h"

#include <QTimer>

#include <QMetaObject>

namespace thermomap::gui {

EngineBridge::EngineBridge(QObject* parent) : QObject(parent) {
  qRegisterMetaType<thermomap::gui::FrameSnapshotPtr>("thermomap::gui::FrameSnapshotPtr");
  qRegisterMetaType<thermomap::gui::MapSnapshotPtr>("thermomap::gui::MapSnapshotPtr");
  qRegisterMetaType<thermomap::gui::RunOutcomePtr>("thermomap::gui::RunOutcomePtr");
  composer_ = std::thread([this] { composeLoop(); });
}

EngineBridge::~EngineBridge() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  composer_.join();
}

void EngineBridge::setThermalSettings(const ThermalDisplaySettings& s) {
  std::lock_guard<std::mutex> lock(mutex_);
  settings_ = s;
}

void EngineBridge::postFrame(FrameSnapshotPtr s) {
  ++posted_frames_;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    frame_ = std::move(s);  // a newer frame replaces one not composed yet
  }
  wake_.notify_one();
}

void EngineBridge::postMap(MapSnapshotPtr s) {
  {
    std::lock_guard<std::mutex> lock(mutex_);  // held for the swap only (the GUI thread try-locks it)
    map_ = std::move(s);
    if (map_queued_) return;
    map_queued_ = true;
  }
  QMetaObject::invokeMethod(this, [this] { deliverMap(); }, Qt::QueuedConnection);
}

void EngineBridge::composeLoop() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return stop_ || (frame_ && !in_flight_); });
    if (stop_) return;
    // Pace the GUI: at most one frame per interval (the newest one when the interval is over).
    const auto due = last_delivery_ + std::chrono::milliseconds(min_interval_ms_.load());
    if (std::chrono::steady_clock::now() < due) {
      wake_.wait_until(lock, due, [this] { return stop_; });
      if (stop_) return;
      continue;
    }
    FrameSnapshotPtr raw = std::move(frame_);
    frame_.reset();
    const ThermalDisplaySettings settings = settings_;
    in_flight_ = true;
    lock.unlock();
    auto ready = std::make_shared<FrameSnapshot>(*raw);
    if (ready->frame) ready->image = composeThermalImage(ready->frame, ready->overlay, settings);
    FrameSnapshotPtr out = std::move(ready);
    QMetaObject::invokeMethod(this, [this, out] { deliverFrame(out); }, Qt::QueuedConnection);
    lock.lock();
    last_delivery_ = std::chrono::steady_clock::now();
  }
}

// The GUI thread never waits for mutex_: the engine's threads (nice +15) take it too, and a low-priority
// thread preempted while holding it kept the GUI waiting 50-160 ms on a loaded machine (bench_gui_stall).
// When the lock is busy the GUI tries again a millisecond later.
void EngineBridge::deliverFrame(FrameSnapshotPtr s) {
  ++delivered_frames_;
  emit frameSnapshot(s);
  releaseFrameSlot();
}

void EngineBridge::releaseFrameSlot() {
  std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock()) {
    QTimer::singleShot(1, this, [this] { releaseFrameSlot(); });
    return;
  }
  in_flight_ = false;
  lock.unlock();
  wake_.notify_one();
}

void EngineBridge::deliverMap() {
  MapSnapshotPtr s;
  {
    std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
    if (!lock.owns_lock()) {
      QTimer::singleShot(1, this, [this] { deliverMap(); });
      return;
    }
    s = std::move(map_);
    map_.reset();
    map_queued_ = false;
  }
  if (s) emit mapSnapshot(s);
}

std::uint64_t EngineBridge::pendingFrame() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return (frame_ ? 1 : 0) + (in_flight_ ? 1 : 0);
}

void EngineBridge::postProgress(double fraction) {
  QMetaObject::invokeMethod(this, [this, fraction] { emit progress(fraction); }, Qt::QueuedConnection);
}

void EngineBridge::postLog(int level, const std::string& text) {
  const QString t = QString::fromStdString(text);
  QMetaObject::invokeMethod(this, [this, level, t] { emit logMessage(level, t); }, Qt::QueuedConnection);
}

void EngineBridge::postFinished(RunOutcomePtr outcome) {
  // Delivered after any frame/map already queued (same queue, posted later), so the last map is shown first.
  QMetaObject::invokeMethod(this, [this, outcome] { emit finished(outcome); }, Qt::QueuedConnection);
}

}  // namespace thermomap::gui

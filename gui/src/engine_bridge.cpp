#include "thermomap/gui/engine_bridge.h"

#include <QMetaObject>

namespace thermomap::gui {

EngineBridge::EngineBridge(QObject* parent) : QObject(parent) {
  qRegisterMetaType<thermomap::gui::FrameSnapshotPtr>("thermomap::gui::FrameSnapshotPtr");
  qRegisterMetaType<thermomap::gui::MapSnapshotPtr>("thermomap::gui::MapSnapshotPtr");
  qRegisterMetaType<thermomap::gui::RunOutcomePtr>("thermomap::gui::RunOutcomePtr");
}

void EngineBridge::postFrame(FrameSnapshotPtr s) {
  ++posted_frames_;
  std::lock_guard<std::mutex> lock(mutex_);
  frame_ = std::move(s);  // a newer frame replaces one the GUI has not taken yet
  if (frame_queued_) return;
  frame_queued_ = true;
  QMetaObject::invokeMethod(this, [this] { deliverFrame(); }, Qt::QueuedConnection);
}

void EngineBridge::postMap(MapSnapshotPtr s) {
  std::lock_guard<std::mutex> lock(mutex_);
  map_ = std::move(s);
  if (map_queued_) return;
  map_queued_ = true;
  QMetaObject::invokeMethod(this, [this] { deliverMap(); }, Qt::QueuedConnection);
}

void EngineBridge::deliverFrame() {
  FrameSnapshotPtr s;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    s = std::move(frame_);
    frame_.reset();
    frame_queued_ = false;
  }
  if (!s) return;
  ++delivered_frames_;
  emit frameSnapshot(s);
}

void EngineBridge::deliverMap() {
  MapSnapshotPtr s;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    s = std::move(map_);
    map_.reset();
    map_queued_ = false;
  }
  if (s) emit mapSnapshot(s);
}

std::uint64_t EngineBridge::pendingFrame() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return frame_ ? 1 : 0;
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

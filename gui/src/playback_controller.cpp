#include "thermomap/gui/playback_controller.h"

#include <QFutureWatcher>
#include <QtConcurrent/QtConcurrentRun>
#include <algorithm>
#include <cmath>

namespace thermomap::gui {

namespace {
struct LoadResult {
  PlaybackStepPtr step;
  QString error;
};
}  // namespace

PlaybackController::PlaybackController(QObject* parent) : QObject(parent) {
  qRegisterMetaType<thermomap::gui::PlaybackStepPtr>("thermomap::gui::PlaybackStepPtr");
  timer_.setSingleShot(true);
  timer_.setTimerType(Qt::PreciseTimer);
  connect(&timer_, &QTimer::timeout, this, &PlaybackController::tick);
}

PlaybackController::~PlaybackController() = default;

void PlaybackController::setSource(std::shared_ptr<SessionSource> source) {
  pause();
  ++generation_;
  source_ = std::move(source);
  shown_ = wanted_ = loading_ = -1;
  current_.reset();
  delivered_ = dropped_ = 0;
  emit positionChanged(-1, stepCount());
  if (source_ && stepCount() > 0) request(0);
}

int PlaybackController::stepCount() const { return source_ ? int(source_->stepCount()) : 0; }

void PlaybackController::play() { setPlaying(true); }
void PlaybackController::pause() { setPlaying(false); }

void PlaybackController::setPlaying(bool on) {
  if (on && stepCount() == 0) on = false;
  if (on == playing_) {
    emit playingChanged(playing_);  // keeps a checkable action in sync when the request was refused
    return;
  }
  playing_ = on;
  if (playing_) {
    if (shown_ >= stepCount() - 1) request(0), shown_ = -1;  // replay from the start
    reanchor();
    timer_.start(0);
  } else {
    timer_.stop();
  }
  emit playingChanged(playing_);
}

void PlaybackController::setSpeed(double speed) {
  speed_ = std::max(0.0, speed);
  reanchor();
  if (playing_) timer_.start(0);
}

void PlaybackController::reanchor() {
  clock_.restart();
  const int base = std::max(0, std::max(shown_, wanted_));
  anchor_stamp_ns_ = (source_ && base < stepCount()) ? source_->stepStamp(std::size_t(base)) : 0;
}

void PlaybackController::stepForward() {
  pause();
  const int base = wanted_ >= 0 ? wanted_ : shown_;
  if (base + 1 < stepCount()) request(base + 1);
}

void PlaybackController::stepBack() {
  pause();
  const int base = wanted_ >= 0 ? wanted_ : shown_;
  if (base > 0) request(base - 1);
}

void PlaybackController::seek(int index) {
  if (stepCount() == 0) return;
  request(std::clamp(index, 0, stepCount() - 1));
  if (playing_) reanchor();
}

void PlaybackController::request(int index) {
  wanted_ = index;
  if (loading_ < 0) startLoad(index);
}

void PlaybackController::startLoad(int index) {
  loading_ = index;
  const quint64 gen = generation_;
  auto* watcher = new QFutureWatcher<LoadResult>(this);
  connect(watcher, &QFutureWatcher<LoadResult>::finished, this, [this, watcher, gen, index] {
    watcher->deleteLater();
    if (gen != generation_) return;
    const LoadResult r = watcher->result();
    onLoaded(index, r.step, r.error);
  });
  std::shared_ptr<SessionSource> src = source_;
  const ThermalDisplaySettings settings = settings_;
  watcher->setFuture(QtConcurrent::run([src, index, settings]() -> LoadResult {
    try {
      PlaybackStepPtr loaded = src->loadStep(std::size_t(index));
      if (!loaded->frame) return {loaded, {}};
      auto step = std::make_shared<PlaybackStep>(*loaded);
      step->image = composeThermalImage(step->frame, step->overlay, settings);  // off the GUI thread
      return {step, {}};
    } catch (const std::exception& e) {
      return {nullptr, QString::fromStdString(e.what())};
    }
  }));
}

void PlaybackController::onLoaded(int index, PlaybackStepPtr step, const QString& error) {
  loading_ = -1;
  if (!step) {
    wanted_ = -1;
    pause();
    emit loadFailed(error);
    return;
  }
  if (wanted_ == index) wanted_ = -1;
  if (shown_ >= 0 && index > shown_ + 1) dropped_ += quint64(index - shown_ - 1);
  shown_ = index;
  current_ = step;
  ++delivered_;
  emit stepReady(step);
  emit positionChanged(shown_, stepCount());
  if (wanted_ >= 0) {
    startLoad(wanted_);  // a seek arrived while this one loaded
  } else if (playing_) {
    timer_.start(0);
  }
}

void PlaybackController::tick() {
  if (!playing_ || !source_) return;
  const int n = stepCount();
  const int base = std::max(shown_, wanted_);
  if (base >= n - 1) {
    if (loading_ < 0) {
      setPlaying(false);
      emit finished();
    }
    return;
  }
  if (loading_ >= 0) return;  // onLoaded() restarts the timer
  if (speed_ <= 0) {
    request(base + 1);
    return;
  }
  // Real-time pace: the step due now on the stream clock; the ones in between are dropped.
  const auto due = anchor_stamp_ns_ + std::int64_t(double(clock_.nsecsElapsed()) * speed_);
  const auto& stamps = source_->stepStamps();
  int target = int(std::upper_bound(stamps.begin(), stamps.end(), due) - stamps.begin()) - 1;
  target = std::clamp(target, base, n - 1);
  if (target > base) {
    request(target);
    return;
  }
  const double wait_ms = double(stamps[std::size_t(base) + 1] - due) / speed_ * 1e-6;
  timer_.start(int(std::clamp(std::ceil(wait_ms), 1.0, 1000.0)));
}

}  // namespace thermomap::gui

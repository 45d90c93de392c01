#pragma once
// Plays a SessionSource: play, pause, step, seek, speed (0.25x .. max). Steps are loaded on a worker, one
// request in flight at a time; while playing in real time, steps the loader could not reach in time are
// skipped (counted in droppedSteps()) instead of queueing up behind the clock.
#include <QElapsedTimer>
#include <QObject>
#include <QTimer>
#include <memory>

#include "thermomap/gui/session_source.h"
#include "thermomap/gui/thermal_image.h"

namespace thermomap::gui {

class PlaybackController : public QObject {
  Q_OBJECT
 public:
  explicit PlaybackController(QObject* parent = nullptr);
  ~PlaybackController() override;

  static constexpr double kMaxSpeed = 0;  // speed value meaning "as fast as the loader can"

  void setSource(std::shared_ptr<SessionSource> source);
  // The thermal view's settings: each loaded frame is composed with them on the loading worker.
  void setThermalSettings(const ThermalDisplaySettings& s) { settings_ = s; }
  const std::shared_ptr<SessionSource>& source() const { return source_; }
  int stepCount() const;
  int position() const { return shown_; }       // index of the last delivered step (-1: none)
  bool isPlaying() const { return playing_; }
  bool isLoading() const { return loading_ >= 0; }
  double speed() const { return speed_; }
  quint64 deliveredSteps() const { return delivered_; }
  quint64 droppedSteps() const { return dropped_; }
  const PlaybackStepPtr& currentStep() const { return current_; }

 public slots:
  void play();
  void pause();
  void setPlaying(bool on);
  void stepForward();
  void stepBack();
  void seek(int index);
  void setSpeed(double speed);  // 0 (kMaxSpeed) = max

 signals:
  void stepReady(thermomap::gui::PlaybackStepPtr step);
  void positionChanged(int index, int count);
  void playingChanged(bool playing);
  void loadFailed(const QString& message);
  void finished();  // playback reached the last step

 private:
  ThermalDisplaySettings settings_;
  void request(int index);
  void startLoad(int index);
  void onLoaded(int index, PlaybackStepPtr step, const QString& error);
  void tick();
  void reanchor();

  std::shared_ptr<SessionSource> source_;
  QTimer timer_;
  QElapsedTimer clock_;
  std::int64_t anchor_stamp_ns_ = 0;
  double speed_ = 1.0;
  bool playing_ = false;
  int shown_ = -1;
  int wanted_ = -1;
  int loading_ = -1;
  quint64 generation_ = 0;  // bumps on setSource; late results of an old source are ignored
  quint64 delivered_ = 0, dropped_ = 0;
  PlaybackStepPtr current_;
};

}  // namespace thermomap::gui

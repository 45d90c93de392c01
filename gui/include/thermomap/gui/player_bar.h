#pragma once
// Transport controls over a PlaybackController: step back, play/pause, step forward, seek slider, position,
// speed (0.25x .. max).
#include <QWidget>

class QAction;
class QComboBox;
class QLabel;
class QSlider;

namespace thermomap::gui {

class PlaybackController;

class PlayerBar : public QWidget {
  Q_OBJECT
 public:
  PlayerBar(PlaybackController* controller, QAction* play, QAction* stepBack, QAction* stepForward,
            QWidget* parent = nullptr);

  QSlider* slider() const { return slider_; }
  QComboBox* speedBox() const { return speed_; }
  // Speed factor of combo entry i (0 = max).
  static double speedAt(int i);
  static int speedCount();

 private slots:
  void onPosition(int index, int count);

 private:
  PlaybackController* controller_;
  QAction* play_;
  QSlider* slider_;
  QLabel* position_;
  QComboBox* speed_;
  bool dragging_ = false;
};

}  // namespace thermomap::gui

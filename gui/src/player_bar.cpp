#include "thermomap/gui/player_bar.h"

#include <QAction>
#include <QComboBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QSlider>
#include <QToolButton>

#include "thermomap/gui/playback_controller.h"

namespace thermomap::gui {

namespace {
struct SpeedEntry {
  const char* label;
  double factor;
};
constexpr SpeedEntry kSpeeds[] = {{"0.25x", 0.25}, {"0.5x", 0.5}, {"1x", 1.0}, {"2x", 2.0},
                                  {"4x", 4.0},     {"8x", 8.0},   {"max", PlaybackController::kMaxSpeed}};
QToolButton* button(QAction* a, QWidget* parent) {
  auto* b = new QToolButton(parent);
  b->setDefaultAction(a);
  b->setAutoRaise(true);
  b->setIconSize(QSize(22, 22));
  return b;
}
}  // namespace

double PlayerBar::speedAt(int i) { return kSpeeds[i].factor; }
int PlayerBar::speedCount() { return int(std::size(kSpeeds)); }

PlayerBar::PlayerBar(PlaybackController* controller, QAction* play, QAction* stepBack, QAction* stepForward,
                     QWidget* parent)
    : QWidget(parent),
      controller_(controller),
      play_(play),
      slider_(new QSlider(Qt::Horizontal, this)),
      position_(new QLabel(this)),
      speed_(new QComboBox(this)) {
  setObjectName("PlayerBar");
  auto* layout = new QHBoxLayout(this);
  layout->setContentsMargins(6, 2, 6, 2);
  layout->addWidget(button(stepBack, this));
  layout->addWidget(button(play, this));
  layout->addWidget(button(stepForward, this));
  slider_->setObjectName("PlayerSlider");
  slider_->setRange(0, 0);
  slider_->setEnabled(false);
  layout->addWidget(slider_, 1);
  position_->setObjectName("PlayerPosition");
  position_->setMinimumWidth(170);
  position_->setAlignment(Qt::AlignRight | Qt::AlignVCenter);
  layout->addWidget(position_);
  layout->addWidget(new QLabel(tr("Speed"), this));
  speed_->setObjectName("PlayerSpeed");
  for (const auto& s : kSpeeds) speed_->addItem(QString::fromLatin1(s.label), s.factor);
  speed_->setCurrentIndex(2);
  speed_->setToolTip(tr("Playback speed; 'max' plays as fast as frames can be loaded"));
  layout->addWidget(speed_);

  connect(speed_, qOverload<int>(&QComboBox::currentIndexChanged), this,
          [this](int i) { controller_->setSpeed(speedAt(i)); });
  connect(play_, &QAction::toggled, controller_, &PlaybackController::setPlaying);
  connect(stepBack, &QAction::triggered, controller_, &PlaybackController::stepBack);
  connect(stepForward, &QAction::triggered, controller_, &PlaybackController::stepForward);
  connect(controller_, &PlaybackController::playingChanged, this, [this](bool on) {
    QSignalBlocker block(play_);
    play_->setChecked(on);
    play_->setIcon(QIcon(on ? QStringLiteral(":/icons/pause.svg") : QStringLiteral(":/icons/play.svg")));
    play_->setText(on ? tr("&Pause") : tr("&Play"));
  });
  connect(controller_, &PlaybackController::positionChanged, this, &PlayerBar::onPosition);
  connect(slider_, &QSlider::sliderPressed, this, [this] { dragging_ = true; });
  connect(slider_, &QSlider::sliderReleased, this, [this] {
    dragging_ = false;
    controller_->seek(slider_->value());
  });
  // Seeks while dragging too; the controller coalesces them to the newest position.
  connect(slider_, &QSlider::valueChanged, this, [this](int v) {
    if (dragging_ || !slider_->isSliderDown()) {
      if (v != controller_->position()) controller_->seek(v);
    }
  });
  onPosition(-1, 0);
}

void PlayerBar::onPosition(int index, int count) {
  slider_->setEnabled(count > 0);
  {
    QSignalBlocker block(slider_);
    slider_->setRange(0, std::max(0, count - 1));
    if (!slider_->isSliderDown() && index >= 0) slider_->setValue(index);
  }
  if (count == 0) {
    position_->setText(tr("no session"));
    return;
  }
  QString t;
  if (index >= 0 && controller_->source()) {
    const auto& stamps = controller_->source()->stepStamps();
    const double s = double(stamps[std::size_t(index)] - stamps.front()) * 1e-9;
    const double total = double(stamps.back() - stamps.front()) * 1e-9;
    t = QStringLiteral("  %1 / %2 s").arg(s, 0, 'f', 2).arg(total, 0, 'f', 1);
  }
  position_->setText(tr("step %1 / %2").arg(index + 1).arg(count) + t);
}

}  // namespace thermomap::gui

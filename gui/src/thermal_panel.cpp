#include "thermomap/gui/thermal_panel.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QSettings>
#include <QSlider>
#include <QSpinBox>
#include <QVBoxLayout>

#include "thermomap/gui/thermal_view.h"

namespace thermomap::gui {

ThermalPanel::ThermalPanel(QWidget* parent)
    : QWidget(parent),
      view_(new ThermalView(this)),
      palette_(new QComboBox(this)),
      range_(new QComboBox(this)),
      lo_(new QDoubleSpinBox(this)),
      hi_(new QDoubleSpinBox(this)),
      overlay_(new QCheckBox(tr("LiDAR overlay"), this)),
      tracked_(new QCheckBox(tr("Tracked points"), this)),
      point_size_(new QSpinBox(this)),
      opacity_(new QSlider(Qt::Horizontal, this)) {
  setObjectName("ThermalPanel");
  auto* top = new QVBoxLayout(this);
  top->setContentsMargins(0, 0, 0, 0);
  top->setSpacing(2);
  // Two rows of controls so the panel stays narrow beside the map view.
  auto* bar = new QHBoxLayout;
  bar->setContentsMargins(6, 2, 6, 0);
  auto* bar2 = new QHBoxLayout;
  bar2->setContentsMargins(6, 0, 6, 2);
  top->addLayout(bar);
  top->addLayout(bar2);
  top->addWidget(view_, 1);

  palette_->setObjectName("ThermalPalette");
  // The palettes the GUI offers are exactly those of the shared colormap module.
  for (const auto& name : colormapNames()) palette_->addItem(QString::fromStdString(name));
  bar->addWidget(new QLabel(tr("Palette"), this));
  bar->addWidget(palette_);

  range_->setObjectName("ThermalRangeMode");
  range_->addItem(tr("Auto (2-98 %)"), int(RangeMode::Auto));
  range_->addItem(tr("Locked"), int(RangeMode::Locked));
  range_->addItem(tr("Fixed"), int(RangeMode::Fixed));
  range_->setToolTip(tr("Auto: 2 % / 98 % quantiles of each frame. Locked: keep the current range. "
                        "Fixed: the range typed here."));
  bar->addWidget(new QLabel(tr("Range"), this));
  bar->addWidget(range_);
  for (QDoubleSpinBox* s : {lo_, hi_}) {
    s->setRange(-80, 1500);
    s->setDecimals(1);
    s->setSingleStep(0.5);
    s->setSuffix(QStringLiteral(" \u00b0C"));
    s->setKeyboardTracking(false);
    bar->addWidget(s);
  }
  lo_->setObjectName("ThermalRangeLo");
  hi_->setObjectName("ThermalRangeHi");
  bar->addStretch(1);
  overlay_->setObjectName("ThermalOverlay");
  bar2->addWidget(overlay_);
  point_size_->setObjectName("ThermalPointSize");
  point_size_->setRange(1, 9);
  point_size_->setSuffix(QStringLiteral(" px"));
  point_size_->setToolTip(tr("Overlay point size"));
  bar2->addWidget(point_size_);
  opacity_->setObjectName("ThermalOpacity");
  opacity_->setRange(0, 100);
  opacity_->setFixedWidth(90);
  opacity_->setToolTip(tr("Overlay opacity"));
  bar2->addWidget(new QLabel(tr("Opacity"), this));
  bar2->addWidget(opacity_);
  bar2->addSpacing(12);
  tracked_->setObjectName("ThermalTracked");
  tracked_->setToolTip(tr("Show the points the tracker aligns in this frame"));
  bar2->addWidget(tracked_);
  bar2->addStretch(1);

  loadSettings();

  connect(palette_, &QComboBox::currentTextChanged, this, [this](const QString& name) {
    if (auto cm = colormapFromName(name.toStdString())) view_->setColormap(*cm);
    saveSettings();
  });
  connect(range_, qOverload<int>(&QComboBox::currentIndexChanged), this, [this](int) {
    const auto mode = RangeMode(range_->currentData().toInt());
    if (mode == RangeMode::Fixed) view_->setFixedRangeC(lo_->value(), hi_->value());
    view_->setRangeMode(mode);
    syncRangeWidgets();
    saveSettings();
  });
  auto fixedChanged = [this] {
    view_->setFixedRangeC(lo_->value(), hi_->value());
    saveSettings();
  };
  connect(lo_, qOverload<double>(&QDoubleSpinBox::valueChanged), this, fixedChanged);
  connect(hi_, qOverload<double>(&QDoubleSpinBox::valueChanged), this, fixedChanged);
  connect(view_, &ThermalView::rangeChanged, this, [this](double lo, double hi) {
    if (view_->rangeMode() == RangeMode::Fixed) return;
    QSignalBlocker a(lo_), b(hi_);
    lo_->setValue(lo);
    hi_->setValue(hi);
  });
  connect(overlay_, &QCheckBox::toggled, this, [this](bool on) {
    view_->setOverlayVisible(on);
    point_size_->setEnabled(on);
    opacity_->setEnabled(on);
    saveSettings();
  });
  connect(tracked_, &QCheckBox::toggled, view_, &ThermalView::setTrackedVisible);
  connect(point_size_, qOverload<int>(&QSpinBox::valueChanged), this, [this](int v) {
    view_->setOverlayPointSize(v);
    saveSettings();
  });
  connect(opacity_, &QSlider::valueChanged, this, [this](int v) {
    view_->setOverlayOpacity(v / 100.0);
    saveSettings();
  });
}

void ThermalPanel::loadSettings() {
  QSettings s;
  const QString pal = s.value("thermal/palette", "iron").toString();
  const int mode = s.value("thermal/rangeMode", int(RangeMode::Auto)).toInt();
  const double lo = s.value("thermal/fixedLoC", 10.0).toDouble();
  const double hi = s.value("thermal/fixedHiC", 30.0).toDouble();
  const bool overlay = s.value("thermal/overlay", true).toBool();
  const int size = s.value("thermal/pointSize", 2).toInt();
  const int opacity = s.value("thermal/opacityPercent", 85).toInt();
  QSignalBlocker b1(palette_), b2(range_), b3(lo_), b4(hi_), b5(overlay_), b6(point_size_), b7(opacity_);
  palette_->setCurrentText(pal);
  if (auto cm = colormapFromName(palette_->currentText().toStdString())) view_->setColormap(*cm);
  range_->setCurrentIndex(std::max(0, range_->findData(mode)));
  lo_->setValue(lo);
  hi_->setValue(hi);
  view_->setFixedRangeC(lo, hi);
  view_->setRangeMode(RangeMode(range_->currentData().toInt()));
  overlay_->setChecked(overlay);
  view_->setOverlayVisible(overlay);
  point_size_->setValue(size);
  view_->setOverlayPointSize(size);
  opacity_->setValue(opacity);
  view_->setOverlayOpacity(opacity / 100.0);
  syncRangeWidgets();
}

void ThermalPanel::saveSettings() const {
  QSettings s;
  s.setValue("thermal/palette", palette_->currentText());
  s.setValue("thermal/rangeMode", range_->currentData().toInt());
  s.setValue("thermal/fixedLoC", lo_->value());
  s.setValue("thermal/fixedHiC", hi_->value());
  s.setValue("thermal/overlay", overlay_->isChecked());
  s.setValue("thermal/pointSize", point_size_->value());
  s.setValue("thermal/opacityPercent", opacity_->value());
}

void ThermalPanel::syncRangeWidgets() {
  const bool fixed = RangeMode(range_->currentData().toInt()) == RangeMode::Fixed;
  lo_->setEnabled(fixed);
  hi_->setEnabled(fixed);
}

}  // namespace thermomap::gui

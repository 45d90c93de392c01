#include "thermomap/gui/thermal_panel.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QSettings>
#include <QSlider>
#include <QSpinBox>
#include <QSplitter>
#include <QVBoxLayout>

#include "thermomap/gui/colour_scale_model.h"
#include "thermomap/gui/profile_plot.h"
#include "thermomap/gui/thermal_tool_table.h"
#include "thermomap/gui/thermal_view.h"

namespace thermomap::gui {

namespace {
QDoubleSpinBox* celsiusBox(QWidget* parent, const char* name) {
  auto* s = new QDoubleSpinBox(parent);
  s->setObjectName(name);
  s->setRange(-80, 1500);
  s->setDecimals(1);
  s->setSingleStep(0.5);
  s->setSuffix(QStringLiteral(" \u00b0C"));
  s->setKeyboardTracking(false);
  return s;
}
}  // namespace

ThermalPanel::ThermalPanel(QWidget* parent)
    : QWidget(parent),
      view_(new ThermalView(this)),
      model_(new ColourScaleModel(this)),
      palette_(new QComboBox(this)),
      range_(new QComboBox(this)),
      lo_(celsiusBox(this, "ThermalRangeLo")),
      hi_(celsiusBox(this, "ThermalRangeHi")),
      overlay_(new QCheckBox(tr("LiDAR overlay"), this)),
      tracked_(new QCheckBox(tr("Tracked points"), this)),
      point_size_(new QSpinBox(this)),
      opacity_(new QSlider(Qt::Horizontal, this)) {
  setObjectName("ThermalPanel");
  auto* top = new QVBoxLayout(this);
  top->setContentsMargins(0, 0, 0, 0);
  top->setSpacing(2);
  buildColourControls();  // rows 1 and 3
  // Row 2: the LiDAR overlay.
  auto* bar2 = new QHBoxLayout;
  bar2->setContentsMargins(6, 0, 6, 2);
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
  buildToolControls();

  top->addLayout(layout_rows_[0]);
  top->addLayout(bar2);
  top->addLayout(layout_rows_[1]);
  top->addWidget(split_, 1);

  loadSettings();

  connect(model_, &ColourScaleModel::changed, this, &ThermalPanel::applyModel);
  connect(palette_, &QComboBox::currentTextChanged, this, [this](const QString& name) {
    if (auto cm = colormapFromName(name.toStdString())) model_->setColormap(*cm);
    saveSettings();
  });
  connect(range_, qOverload<int>(&QComboBox::currentIndexChanged), this, [this](int) {
    const auto mode = RangeMode(range_->currentData().toInt());
    if (mode == RangeMode::Fixed) model_->setManualRangeK(lo_->value() + kZeroCelsiusK, hi_->value() + kZeroCelsiusK);
    model_->setRangeMode(mode, std::pair{view_->scale().lo_k, view_->scale().hi_k});
    syncRangeWidgets();
    saveSettings();
  });
  auto manualChanged = [this] {
    model_->setManualRangeK(lo_->value() + kZeroCelsiusK, hi_->value() + kZeroCelsiusK);
    saveSettings();
  };
  connect(lo_, qOverload<double>(&QDoubleSpinBox::valueChanged), this, manualChanged);
  connect(hi_, qOverload<double>(&QDoubleSpinBox::valueChanged), this, manualChanged);
  connect(percentile_, qOverload<int>(&QSpinBox::valueChanged), this, [this](int p) {
    model_->setPercentiles(p / 100.0, 1.0 - p / 100.0);
    saveSettings();
  });
  connect(view_, &ThermalView::rangeChanged, this, [this](double lo, double hi) {
    if (view_->rangeMode() == RangeMode::Fixed) return;
    QSignalBlocker a(lo_), b(hi_);
    lo_->setValue(lo);
    hi_->setValue(hi);
  });
  connect(iso_mode_, qOverload<int>(&QComboBox::currentIndexChanged), this, &ThermalPanel::writeIsotherm);
  connect(iso_lo_, qOverload<double>(&QDoubleSpinBox::valueChanged), this, &ThermalPanel::writeIsotherm);
  connect(iso_hi_, qOverload<double>(&QDoubleSpinBox::valueChanged), this, &ThermalPanel::writeIsotherm);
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

void ThermalPanel::buildColourControls() {
  auto* bar = new QHBoxLayout;
  bar->setContentsMargins(6, 2, 6, 0);
  palette_->setObjectName("ThermalPalette");
  // The palettes the GUI offers are exactly those of the shared colormap module.
  for (const auto& name : colormapNames()) palette_->addItem(QString::fromStdString(name));
  bar->addWidget(new QLabel(tr("Palette"), this));
  bar->addWidget(palette_);
  range_->setObjectName("ThermalRangeMode");
  range_->addItem(tr("Auto"), int(RangeMode::Auto));
  range_->addItem(tr("Locked"), int(RangeMode::Locked));
  range_->addItem(tr("Manual"), int(RangeMode::Fixed));
  range_->setToolTip(tr("Auto: percentiles of each frame (and of the map). Locked: keep the current range. "
                        "Manual: the range typed here. The map view uses the same range."));
  bar->addWidget(new QLabel(tr("Range"), this));
  bar->addWidget(range_);
  percentile_ = new QSpinBox(this);
  percentile_->setObjectName("ThermalPercentile");
  percentile_->setRange(0, 20);
  percentile_->setSuffix(QStringLiteral(" %"));
  percentile_->setToolTip(tr("Auto range: clip this share of the pixels at each end (2 %: the 2-98 % percentiles)"));
  bar->addWidget(percentile_);
  bar->addWidget(lo_);
  bar->addWidget(hi_);
  bar->addStretch(1);
  layout_rows_[0] = bar;

  auto* bar3 = new QHBoxLayout;
  bar3->setContentsMargins(6, 0, 6, 2);
  iso_mode_ = new QComboBox(this);
  iso_mode_->setObjectName("ThermalIsothermMode");
  iso_mode_->addItem(tr("Off"), int(IsothermMode::Off));
  iso_mode_->addItem(tr("Above"), int(IsothermMode::Above));
  iso_mode_->addItem(tr("Below"), int(IsothermMode::Below));
  iso_mode_->addItem(tr("Between"), int(IsothermMode::Between));
  iso_mode_->setToolTip(tr("Isotherm / alarm: values in the band keep the palette, the rest are grey (image and map)"));
  iso_lo_ = celsiusBox(this, "ThermalIsothermLo");
  iso_hi_ = celsiusBox(this, "ThermalIsothermHi");
  bar3->addWidget(new QLabel(tr("Isotherm"), this));
  bar3->addWidget(iso_mode_);
  bar3->addWidget(iso_lo_);
  bar3->addWidget(iso_hi_);
  bar3->addSpacing(12);
  layout_rows_[1] = bar3;
}

void ThermalPanel::buildToolControls() {
  QHBoxLayout* bar3 = layout_rows_[1];
  tool_mode_ = new QComboBox(this);
  tool_mode_->setObjectName("ThermalToolMode");
  tool_mode_->addItem(tr("Click spot / drag box"), int(ToolMode::Auto));
  tool_mode_->addItem(tr("Spot"), int(ToolMode::Spot));
  tool_mode_->addItem(tr("Box"), int(ToolMode::Box));
  tool_mode_->addItem(tr("Polygon"), int(ToolMode::Polygon));
  tool_mode_->addItem(tr("Line"), int(ToolMode::Line));
  tool_mode_->addItem(tr("Select / move"), int(ToolMode::Move));
  tool_mode_->setToolTip(tr("What the left button places on the image. Polygon: click the vertices, double-click "
                            "or right-click to close. Right-click a tool to delete it."));
  auto* clear = new QPushButton(tr("Clear tools"), this);
  clear->setObjectName("ThermalClearTools");
  bar3->addWidget(new QLabel(tr("Tools"), this));
  bar3->addWidget(tool_mode_);
  bar3->addWidget(clear);
  bar3->addStretch(1);
  connect(tool_mode_, qOverload<int>(&QComboBox::currentIndexChanged), this,
          [this](int) { view_->setToolMode(ToolMode(tool_mode_->currentData().toInt())); });
  connect(clear, &QPushButton::clicked, view_, &ThermalView::clearTools);

  split_ = new QSplitter(Qt::Vertical, this);
  split_->setObjectName("ThermalToolSplit");
  split_->setChildrenCollapsible(true);
  split_->addWidget(view_);
  auto* lower = new QSplitter(Qt::Horizontal, split_);
  table_ = new ThermalToolTable(view_, lower);
  plot_ = new ProfilePlot(lower);
  lower->addWidget(table_);
  lower->addWidget(plot_);
  split_->addWidget(lower);
  split_->setStretchFactor(0, 3);
  split_->setStretchFactor(1, 2);
  lower->setStretchFactor(0, 1);
  lower->setStretchFactor(1, 1);
  split_->setSizes({600, 200});  // the tool table and the profile start readable, not squeezed
  connect(view_, &ThermalView::regionsChanged, this, &ThermalPanel::showProfile);
  connect(view_, &ThermalView::toolSelected, this, &ThermalPanel::showProfile);
}

void ThermalPanel::showProfile() {
  const ViewTool* line = nullptr;
  if (const ViewTool* s = view_->tool(view_->selectedTool()); s && s->tool.kind == inspect::ImageToolKind::Line)
    line = s;
  for (auto it = view_->tools().rbegin(); !line && it != view_->tools().rend(); ++it)
    if (it->tool.kind == inspect::ImageToolKind::Line) line = &*it;
  if (!line || !line->measured) {
    plot_->clear();
    return;
  }
  std::vector<double> y;
  for (double k : line->reading.profile.temp_k) y.push_back(k - kZeroCelsiusK);
  plot_->setProfile(line->reading.profile.distance_px, std::move(y), tr("%1: \u00b0C along the line (px)").arg(line->name));
}

void ThermalPanel::writeIsotherm() {
  Isotherm iso;
  iso.mode = IsothermMode(iso_mode_->currentData().toInt());
  iso.lo_k = iso_lo_->value() + kZeroCelsiusK;
  iso.hi_k = iso_hi_->value() + kZeroCelsiusK;
  iso_lo_->setEnabled(iso.mode == IsothermMode::Above || iso.mode == IsothermMode::Between);
  iso_hi_->setEnabled(iso.mode == IsothermMode::Below || iso.mode == IsothermMode::Between);
  model_->setIsotherm(iso);
  saveSettings();
}

void ThermalPanel::applyModel() { view_->applyColourModel(*model_); }

void ThermalPanel::loadSettings() {
  QSettings s;
  const QString pal = s.value("thermal/palette", "iron").toString();
  const int mode = s.value("thermal/rangeMode", int(RangeMode::Auto)).toInt();
  const double lo = s.value("thermal/fixedLoC", 10.0).toDouble();
  const double hi = s.value("thermal/fixedHiC", 30.0).toDouble();
  const int pct = s.value("thermal/percentile", 2).toInt();
  const int iso = s.value("thermal/isothermMode", int(IsothermMode::Off)).toInt();
  const double iso_lo = s.value("thermal/isothermLoC", 30.0).toDouble();
  const double iso_hi = s.value("thermal/isothermHiC", 40.0).toDouble();
  const bool overlay = s.value("thermal/overlay", true).toBool();
  const int size = s.value("thermal/pointSize", 2).toInt();
  const int opacity = s.value("thermal/opacityPercent", 85).toInt();
  QSignalBlocker b1(palette_), b2(range_), b3(lo_), b4(hi_), b5(overlay_), b6(point_size_), b7(opacity_),
      b8(percentile_), b9(iso_mode_), b10(iso_lo_), b11(iso_hi_), b12(model_);
  palette_->setCurrentText(pal);
  if (auto cm = colormapFromName(palette_->currentText().toStdString())) model_->setColormap(*cm);
  range_->setCurrentIndex(std::max(0, range_->findData(mode)));
  lo_->setValue(lo);
  hi_->setValue(hi);
  percentile_->setValue(pct);
  model_->setPercentiles(pct / 100.0, 1.0 - pct / 100.0);
  model_->setManualRangeK(lo + kZeroCelsiusK, hi + kZeroCelsiusK);
  model_->setRangeMode(RangeMode(range_->currentData().toInt()), std::pair{view_->scale().lo_k, view_->scale().hi_k});
  iso_mode_->setCurrentIndex(std::max(0, iso_mode_->findData(iso)));
  iso_lo_->setValue(iso_lo);
  iso_hi_->setValue(iso_hi);
  Isotherm is;
  is.mode = IsothermMode(iso_mode_->currentData().toInt());
  is.lo_k = iso_lo + kZeroCelsiusK;
  is.hi_k = iso_hi + kZeroCelsiusK;
  model_->setIsotherm(is);
  iso_lo_->setEnabled(is.mode == IsothermMode::Above || is.mode == IsothermMode::Between);
  iso_hi_->setEnabled(is.mode == IsothermMode::Below || is.mode == IsothermMode::Between);
  overlay_->setChecked(overlay);
  view_->setOverlayVisible(overlay);
  point_size_->setValue(size);
  view_->setOverlayPointSize(size);
  opacity_->setValue(opacity);
  view_->setOverlayOpacity(opacity / 100.0);
  syncRangeWidgets();
  applyModel();
  b12.unblock();
  emit model_->changed();  // the map follows the loaded settings too
}

void ThermalPanel::saveSettings() const {
  QSettings s;
  s.setValue("thermal/palette", palette_->currentText());
  s.setValue("thermal/rangeMode", range_->currentData().toInt());
  s.setValue("thermal/fixedLoC", lo_->value());
  s.setValue("thermal/fixedHiC", hi_->value());
  s.setValue("thermal/percentile", percentile_->value());
  s.setValue("thermal/isothermMode", iso_mode_->currentData().toInt());
  s.setValue("thermal/isothermLoC", iso_lo_->value());
  s.setValue("thermal/isothermHiC", iso_hi_->value());
  s.setValue("thermal/overlay", overlay_->isChecked());
  s.setValue("thermal/pointSize", point_size_->value());
  s.setValue("thermal/opacityPercent", opacity_->value());
}

void ThermalPanel::syncRangeWidgets() {
  const auto mode = RangeMode(range_->currentData().toInt());
  lo_->setEnabled(mode == RangeMode::Fixed);
  hi_->setEnabled(mode == RangeMode::Fixed);
  percentile_->setEnabled(mode == RangeMode::Auto);
}

}  // namespace thermomap::gui

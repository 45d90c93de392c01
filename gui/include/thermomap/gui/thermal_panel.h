#pragma once
// ThermalView with its controls: palette, range mode (auto / locked / fixed) and fixed range, LiDAR overlay
// toggle, point size and opacity. Settings persist in QSettings ("thermal/...").
#include <QWidget>

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QSlider;
class QSpinBox;

namespace thermomap::gui {

class ThermalView;

class ThermalPanel : public QWidget {
  Q_OBJECT
 public:
  explicit ThermalPanel(QWidget* parent = nullptr);
  ThermalView* view() const { return view_; }
  QComboBox* paletteBox() const { return palette_; }
  QComboBox* rangeBox() const { return range_; }
  QCheckBox* overlayBox() const { return overlay_; }
  // Re-reads QSettings (after the preferences dialog changed them).
  void loadSettings();

 private:
  void saveSettings() const;
  void syncRangeWidgets();

  ThermalView* view_;
  QComboBox* palette_;
  QComboBox* range_;
  QDoubleSpinBox* lo_;
  QDoubleSpinBox* hi_;
  QCheckBox* overlay_;
  QCheckBox* tracked_;
  QSpinBox* point_size_;
  QSlider* opacity_;
};

}  // namespace thermomap::gui

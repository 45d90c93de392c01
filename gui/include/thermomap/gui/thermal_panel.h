#pragma once
// ThermalView with its controls: palette, range mode (auto from percentiles / locked / manual lo-hi),
// isotherm / alarm band, LiDAR overlay toggle, point size and opacity, the tool mode, and below the image
// the tool table (with ΔT) and the line profile plot. The colour controls write the ColourScaleModel the
// panel owns (the main window hands the same model's scale to the map view). Settings persist in QSettings
// ("thermal/...").
#include <QWidget>

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QHBoxLayout;
class QSlider;
class QSpinBox;
class QSplitter;

namespace thermomap::gui {

class ColourScaleModel;
class ProfilePlot;
class ThermalToolTable;
class ThermalView;

class ThermalPanel : public QWidget {
  Q_OBJECT
 public:
  explicit ThermalPanel(QWidget* parent = nullptr);
  ThermalView* view() const { return view_; }
  ColourScaleModel* colourModel() const { return model_; }
  ThermalToolTable* toolTable() const { return table_; }
  ProfilePlot* profilePlot() const { return plot_; }
  QComboBox* paletteBox() const { return palette_; }
  QComboBox* rangeBox() const { return range_; }
  QDoubleSpinBox* rangeLo() const { return lo_; }
  QDoubleSpinBox* rangeHi() const { return hi_; }
  QSpinBox* percentileBox() const { return percentile_; }
  QComboBox* isothermBox() const { return iso_mode_; }
  QDoubleSpinBox* isothermLo() const { return iso_lo_; }
  QDoubleSpinBox* isothermHi() const { return iso_hi_; }
  QComboBox* toolModeBox() const { return tool_mode_; }
  QCheckBox* overlayBox() const { return overlay_; }
  // Re-reads QSettings (after the preferences dialog changed them).
  void loadSettings();

 private:
  void buildColourControls();
  void buildToolControls();
  void saveSettings() const;
  void syncRangeWidgets();
  void applyModel();    // model -> view
  void writeIsotherm();  // isotherm widgets -> model
  void showProfile();    // the selected line tool (else the last one) in the plot

  ThermalView* view_;
  ColourScaleModel* model_;
  ThermalToolTable* table_ = nullptr;
  ProfilePlot* plot_ = nullptr;
  QSplitter* split_ = nullptr;
  QHBoxLayout* layout_rows_[2] = {nullptr, nullptr};  // colour row, isotherm + tools row
  QComboBox* palette_;
  QComboBox* range_;
  QDoubleSpinBox* lo_;
  QDoubleSpinBox* hi_;
  QSpinBox* percentile_ = nullptr;
  QComboBox* iso_mode_ = nullptr;
  QDoubleSpinBox* iso_lo_ = nullptr;
  QDoubleSpinBox* iso_hi_ = nullptr;
  QComboBox* tool_mode_ = nullptr;
  QCheckBox* overlay_;
  QCheckBox* tracked_;
  QSpinBox* point_size_;
  QSlider* opacity_;
};

}  // namespace thermomap::gui

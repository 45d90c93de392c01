#pragma once
// The one colour-range model of the thermal view and the map: the palette, the range mode (auto from
// percentiles of what each view shows, locked to a range, manual lo / hi) and the isotherm / alarm band.
// The thermal panel's controls write it; the main window hands its ColorScale to the map view, the panel to
// the thermal view, so both draw the same palette, range and isotherm.
#include <QObject>
#include <optional>
#include <utility>

#include "thermomap/gui/thermal_image.h"
#include "thermomap/mapping/colormap.h"

namespace thermomap::gui {

class ColourScaleModel : public QObject {
  Q_OBJECT
 public:
  explicit ColourScaleModel(QObject* parent = nullptr);

  Colormap colormap() const { return colormap_; }
  RangeMode rangeMode() const { return mode_; }
  // Manual (RangeMode::Fixed) and locked ranges, kelvin.
  std::pair<double, double> manualRangeK() const { return manual_k_; }
  std::pair<double, double> lockedRangeK() const { return locked_k_; }
  double percentileLo() const { return q_lo_; }
  double percentileHi() const { return q_hi_; }
  const Isotherm& isotherm() const { return isotherm_; }

  // The fixed range the views must use; nullopt in Auto (each view takes its own percentiles).
  std::optional<std::pair<double, double>> fixedRangeK() const;
  // The scale a view draws with; `auto_range_k` is the view's own percentile range (used in Auto).
  ColorScale scale(std::pair<double, double> auto_range_k) const;

 public slots:
  void setColormap(Colormap cm);
  // Locked: keeps `current_k` (the range the views show now); Fixed: the manual range.
  void setRangeMode(RangeMode mode, std::optional<std::pair<double, double>> current_k = std::nullopt);
  void setManualRangeK(double lo_k, double hi_k);
  void setPercentiles(double q_lo, double q_hi);
  void setIsotherm(const Isotherm& iso);

 signals:
  void changed();

 private:
  Colormap colormap_ = Colormap::Iron;
  RangeMode mode_ = RangeMode::Auto;
  std::pair<double, double> manual_k_{kZeroCelsiusK + 10, kZeroCelsiusK + 30};
  std::pair<double, double> locked_k_{kZeroCelsiusK, kZeroCelsiusK + 30};
  double q_lo_ = 0.02, q_hi_ = 0.98;
  Isotherm isotherm_;
};

}  // namespace thermomap::gui

#include "thermomap/gui/colour_scale_model.h"

#include <algorithm>

namespace thermomap::gui {

ColourScaleModel::ColourScaleModel(QObject* parent) : QObject(parent) { setObjectName("ColourScaleModel"); }

std::optional<std::pair<double, double>> ColourScaleModel::fixedRangeK() const {
  switch (mode_) {
    case RangeMode::Auto: return std::nullopt;
    case RangeMode::Locked: return locked_k_;
    case RangeMode::Fixed: return manual_k_;
  }
  return std::nullopt;
}

ColorScale ColourScaleModel::scale(std::pair<double, double> auto_range_k) const {
  const auto r = fixedRangeK().value_or(auto_range_k);
  ColorScale s = ColorScale::fixed(colormap_, r.first, r.second);
  s.isotherm = isotherm_;
  return s;
}

void ColourScaleModel::setColormap(Colormap cm) {
  if (cm == colormap_) return;
  colormap_ = cm;
  emit changed();
}

void ColourScaleModel::setRangeMode(RangeMode mode, std::optional<std::pair<double, double>> current_k) {
  if (mode == RangeMode::Locked && current_k && current_k->second > current_k->first) locked_k_ = *current_k;
  if (mode == mode_ && mode != RangeMode::Locked) return;
  mode_ = mode;
  emit changed();
}

void ColourScaleModel::setManualRangeK(double lo_k, double hi_k) {
  if (!(hi_k > lo_k)) hi_k = lo_k + 0.1;
  if (manual_k_ == std::pair{lo_k, hi_k}) return;
  manual_k_ = {lo_k, hi_k};
  if (mode_ == RangeMode::Fixed) emit changed();
}

void ColourScaleModel::setPercentiles(double q_lo, double q_hi) {
  q_lo = std::clamp(q_lo, 0.0, 1.0);
  q_hi = std::clamp(q_hi, q_lo, 1.0);
  if (q_lo == q_lo_ && q_hi == q_hi_) return;
  q_lo_ = q_lo;
  q_hi_ = q_hi;
  if (mode_ == RangeMode::Auto) emit changed();
}

void ColourScaleModel::setIsotherm(const Isotherm& iso) {
  Isotherm v = iso;
  if (v.mode == IsothermMode::Between && v.hi_k < v.lo_k) std::swap(v.lo_k, v.hi_k);
  if (v.mode == isotherm_.mode && v.lo_k == isotherm_.lo_k && v.hi_k == isotherm_.hi_k) return;
  isotherm_ = v;
  emit changed();
}

}  // namespace thermomap::gui

// MapView: the histogram of the drawn points' values beside the scalar bar (as the thermal view has beside its
// colour bar), painted into the rendered image on the render side, aligned with the bar's own rectangle.
#include <QPainter>
#include <algorithm>
#include <cmath>

#include "map_view_impl.h"

namespace thermomap::gui {

void MapView::Impl::drawHistogram(QImage& img) {
  if (img.isNull() || !scalarBar->GetVisibility() || !shown || shown->size() == 0) return;
  double range[2];
  lut->GetTableRange(range);
  if (!(range[1] > range[0])) return;
  constexpr int kBins = 48;
  if (histOf != shown.get() || histLo != range[0] || histHi != range[1]) {
    histBins.assign(kBins, 0);
    const double k = kBins / (range[1] - range[0]);
    for (float v : shown->scalars) {
      if (!std::isfinite(v)) continue;
      const int b = int(std::floor((v - range[0]) * k));
      if (b >= 0 && b < kBins) ++histBins[std::size_t(b)];
    }
    histOf = shown.get();
    histLo = range[0];
    histHi = range[1];
  }
  const int peak = *std::max_element(histBins.begin(), histBins.end());
  if (peak == 0) return;
  int rect[4];  // x, y (from the bottom), width, height of the colour bar, in pixels
  scalarBar->GetScalarBarRect(rect, renderer);
  if (rect[2] <= 0 || rect[3] <= 0) return;
  const int h = img.height();
  const double bin_h = double(rect[3]) / kBins, max_len = 36.0;
  QPainter p(&img);
  p.setPen(Qt::NoPen);
  p.setBrush(QColor(230, 230, 230, 170));
  for (int b = 0; b < kBins; ++b) {
    if (!histBins[std::size_t(b)]) continue;
    const double len = std::max(1.0, max_len * std::sqrt(double(histBins[std::size_t(b)]) / peak));  // sqrt: tails show
    const double y_top = h - (rect[1] + (b + 1) * bin_h);
    p.drawRect(QRectF(rect[0] - 3 - len, y_top, len, std::max(1.0, bin_h - 0.5)));
  }
}

std::vector<int> MapView::scaleHistogram() const {
  std::vector<int> bins;
  if (d_->thread) d_->thread->sync([&bins, d = d_.get()] { bins = d->histBins; });
  else bins = d_->histBins;
  return bins;
}

}  // namespace thermomap::gui

#include "thermomap/gui/thermal_view.h"

#include <QMouseEvent>
#include <QPainter>
#include <algorithm>
#include <cmath>

#include "thermomap/gui/colour_scale_model.h"

namespace thermomap::gui {

namespace {
constexpr int kBarWidth = 16;
constexpr int kHistWidth = 26;  // the frame's histogram, between the image and the bar
constexpr int kBarMargin = 64 + kHistWidth;  // room right of the image for the histogram, the bar and its labels

double toC(double k) { return k - kZeroCelsiusK; }

QColor rgb(const Rgb8& c) { return QColor(c.r, c.g, c.b); }
}  // namespace

ThermalImagePtr composeThermalImage(ThermalFramePtr frame, std::vector<OverlayPoint> overlay,
                                    const ThermalDisplaySettings& st) {
  auto out = std::make_shared<ThermalImage>();
  out->generation = st.generation;
  out->frame = std::move(frame);
  out->overlay = std::move(overlay);
  if (!out->frame || out->frame->empty()) return out;
  const ThermalFrame& f = *out->frame;
  const std::size_t n = f.counts.size();
  auto kelvin = std::make_shared<std::vector<float>>(n);
  st.radiometry.countsToKelvin(f.counts.data(), kelvin->data(), n);
  ColorScale scale;
  scale.colormap = st.colormap;
  scale.isotherm = st.isotherm;
  switch (st.range_mode) {
    case RangeMode::Auto: {
      const ColorScale q = ColorScale::fromQuantiles(st.colormap, kelvin->data(), n, st.q_lo, st.q_hi);
      scale.lo_k = q.lo_k;
      scale.hi_k = q.hi_k;
      break;
    }
    case RangeMode::Locked:
      scale.lo_k = st.locked_lo_k;
      scale.hi_k = st.locked_hi_k;
      break;
    case RangeMode::Fixed:
      scale.lo_k = st.fixed_lo_c + kZeroCelsiusK;
      scale.hi_k = st.fixed_hi_c + kZeroCelsiusK;
      break;
  }
  out->lo_k = scale.lo_k;
  out->hi_k = scale.hi_k;
  if (st.fixed_depth_m) {
    out->depth_range = *st.fixed_depth_m;
  } else if (!out->overlay.empty()) {
    std::vector<float> d;
    d.reserve(out->overlay.size());
    for (const auto& p : out->overlay) d.push_back(p.depth_m);
    auto at = [&d](double q) {
      auto k = std::size_t(q * double(d.size() - 1));
      std::nth_element(d.begin(), d.begin() + std::ptrdiff_t(k), d.end());
      return d[k];
    };
    float lo = at(0.02), hi = at(0.98);
    if (hi - lo < 0.5f) hi = lo + 0.5f;
    out->depth_range = {lo, hi};
  }
  const int w = f.width, h = f.height;
  QImage img(w, h, QImage::Format_RGB888);
  // ColorScale writes packed RGB888 rows; QImage rows are 4-byte aligned, so map row by row.
  for (int y = 0; y < h; ++y)
    scale.map(kelvin->data() + std::size_t(y) * w, std::size_t(w), reinterpret_cast<Rgb8*>(img.scanLine(y)));
  if (st.overlay_visible && !out->overlay.empty() && st.opacity > 0) {
    // Far points first so the nearest surface wins where points overlap.
    std::vector<const OverlayPoint*> order;
    order.reserve(out->overlay.size());
    for (const auto& p : out->overlay) order.push_back(&p);
    std::sort(order.begin(), order.end(), [](auto a, auto b) { return a->depth_m > b->depth_m; });
    const int a = int(std::lround(st.opacity * 256));
    const int size = std::clamp(st.point_size, 1, 15);
    const int half = (size - 1) / 2;
    for (const OverlayPoint* p : order) {
      const QRgb c = overlayColorFor(p->depth_m, out->depth_range);
      const int cx = int(std::lround(p->u)), cy = int(std::lround(p->v));
      for (int y = cy - half; y < cy - half + size; ++y) {
        if (y < 0 || y >= h) continue;
        uchar* row = img.scanLine(y);
        for (int x = cx - half; x < cx - half + size; ++x) {
          if (x < 0 || x >= w) continue;
          uchar* px = row + 3 * x;
          px[0] = uchar((qRed(c) * a + px[0] * (256 - a)) >> 8);
          px[1] = uchar((qGreen(c) * a + px[1] * (256 - a)) >> 8);
          px[2] = uchar((qBlue(c) * a + px[2] * (256 - a)) >> 8);
        }
      }
    }
  }
  // Painted as RGB32 (the raster engine's native format): the conversion happens here, on the worker.
  out->composed = img.convertToFormat(QImage::Format_RGB32);
  out->kelvin = std::move(kelvin);
  return out;
}

QRgb overlayColorFor(float depth_m, std::pair<float, float> r) {
  const auto& table = colormapTable(Colormap::Turbo);
  const float t = (depth_m - r.first) / std::max(1e-3f, r.second - r.first);
  const int i = std::clamp(int(std::lround(t * 255.f)), 0, 255);
  const Rgb8 c = table[std::size_t(i)];
  return qRgb(c.r, c.g, c.b);
}

ThermalView::ThermalView(QWidget* parent) : QWidget(parent) {
  setObjectName("ThermalView");
  setMouseTracking(true);
  setFocusPolicy(Qt::ClickFocus);  // Delete removes the selected tool
  setMinimumSize(320, 256);
  setAttribute(Qt::WA_OpaquePaintEvent);
  scale_.colormap = Colormap::Iron;
  settings_.colormap = Colormap::Iron;
  settings_.radiometry.mode = Radiometry::Mode::TemperatureLinear;
  settings_.radiometry.kelvin_per_count = 0.04;
}

void ThermalView::settingsChanged() {
  ++settings_.generation;
  recompute();
  emit displaySettingsChanged();
}

void ThermalView::setColormap(Colormap cm) {
  if (settings_.colormap == cm) return;
  settings_.colormap = cm;
  scale_.colormap = cm;
  settingsChanged();
}

void ThermalView::setRangeMode(RangeMode mode) {
  settings_.range_mode = mode;
  // Locked keeps the range the automatic mode last chose.
  settings_.locked_lo_k = scale_.lo_k;
  settings_.locked_hi_k = scale_.hi_k;
  settingsChanged();
}

void ThermalView::setLockedRangeK(double lo_k, double hi_k) {
  if (!(hi_k > lo_k)) hi_k = lo_k + 0.1;
  settings_.range_mode = RangeMode::Locked;
  settings_.locked_lo_k = lo_k;
  settings_.locked_hi_k = hi_k;
  settingsChanged();
}

void ThermalView::setIsotherm(const Isotherm& iso) {
  settings_.isotherm = iso;
  scale_.isotherm = iso;
  settingsChanged();
}

void ThermalView::applyColourModel(const ColourScaleModel& m) {
  settings_.colormap = m.colormap();
  scale_.colormap = m.colormap();
  settings_.q_lo = m.percentileLo();
  settings_.q_hi = m.percentileHi();
  settings_.range_mode = m.rangeMode();
  settings_.fixed_lo_c = m.manualRangeK().first - kZeroCelsiusK;
  settings_.fixed_hi_c = m.manualRangeK().second - kZeroCelsiusK;
  settings_.locked_lo_k = m.lockedRangeK().first;
  settings_.locked_hi_k = m.lockedRangeK().second;
  settings_.isotherm = m.isotherm();
  scale_.isotherm = m.isotherm();
  settingsChanged();
}

void ThermalView::setFixedRangeC(double lo_c, double hi_c) {
  if (hi_c <= lo_c) hi_c = lo_c + 0.1;
  settings_.fixed_lo_c = lo_c;
  settings_.fixed_hi_c = hi_c;
  settingsChanged();
}

void ThermalView::setQuantiles(double q_lo, double q_hi) {
  settings_.q_lo = std::clamp(q_lo, 0.0, 1.0);
  settings_.q_hi = std::clamp(q_hi, settings_.q_lo, 1.0);
  settingsChanged();
}

void ThermalView::setRadiometry(const Radiometry& r) {
  settings_.radiometry = r;
  settingsChanged();
}

void ThermalView::setOverlayVisible(bool on) {
  settings_.overlay_visible = on;
  settingsChanged();
}

void ThermalView::setOverlayPointSize(int px) {
  settings_.point_size = std::clamp(px, 1, 15);
  settingsChanged();
}

void ThermalView::setOverlayOpacity(double a) {
  settings_.opacity = std::clamp(a, 0.0, 1.0);
  settingsChanged();
}

void ThermalView::setOverlayDepthRange(std::optional<std::pair<float, float>> near_far_m) {
  settings_.fixed_depth_m = near_far_m;
  settingsChanged();
}

void ThermalView::showStep(const PlaybackStepPtr& step) {
  if (!step || !step->frame) {
    clear();
    return;
  }
  setFrame(step->frame, step->overlay);
}

void ThermalView::setFrame(ThermalFramePtr frame, std::vector<OverlayPoint> overlay) {
  frame_ = std::move(frame);
  overlay_ = std::move(overlay);
  recompute();
}

void ThermalView::setImage(ThermalImagePtr image) {
  if (!image) return;
  if (image->generation != settings_.generation) {  // settings changed while it was composed
    setFrame(image->frame, image->overlay);
    return;
  }
  frame_ = image->frame;
  overlay_ = image->overlay;
  adopt(std::move(image));
}

void ThermalView::setTrackedPixels(std::vector<QPointF> pixels) {
  tracked_ = std::move(pixels);
  if (tracked_visible_) update();
}

void ThermalView::setTrackedVisible(bool on) {
  tracked_visible_ = on;
  update();
}

void ThermalView::clear() {
  frame_.reset();
  tracked_.clear();
  overlay_.clear();
  kelvin_.reset();
  composed_ = QImage();
  histogram_.clear();
  for (auto& t : tools_) t.measured = false;
  update();
}

void ThermalView::recompute() {
  if (!frame_ || frame_->empty()) {
    update();
    return;
  }
  ++composed_here_;
  adopt(composeThermalImage(frame_, overlay_, settings_));
}

void ThermalView::adopt(ThermalImagePtr image) {
  const bool range_moved = image->lo_k != scale_.lo_k || image->hi_k != scale_.hi_k;
  kelvin_ = image->kelvin;
  scale_.lo_k = image->lo_k;
  scale_.hi_k = image->hi_k;
  depth_range_ = image->depth_range;
  composed_ = image->composed;  // implicitly shared: no copy
  if (kelvin_) histogram_ = inspect::temperatureHistogram(kelvin_->data(), kelvin_->size(), scale_.lo_k, scale_.hi_k, 48);
  if (range_moved) emit rangeChanged(toC(scale_.lo_k), toC(scale_.hi_k));
  updateStats();
  update();
}

QRgb ThermalView::overlayColor(float depth_m) const { return overlayColorFor(depth_m, depth_range_); }

std::optional<double> ThermalView::temperatureCAt(int x, int y) const {
  if (!radiometric_ || !frame_ || !kelvin_ || kelvin_->empty() || x < 0 || y < 0 || x >= frame_->width || y >= frame_->height)
    return std::nullopt;
  return toC((*kelvin_)[std::size_t(y) * frame_->width + x]);
}

QRectF ThermalView::imageRect() const {
  const int w = frame_ ? frame_->width : 640, h = frame_ ? frame_->height : 512;
  const QRectF avail(4, 4, std::max(10, width() - kBarMargin - 8), std::max(10, height() - 8));
  const double s = std::min(avail.width() / w, avail.height() / h);
  const QSizeF size(w * s, h * s);
  return QRectF(avail.topLeft() + QPointF((avail.width() - size.width()) / 2, (avail.height() - size.height()) / 2),
                size);
}

QPointF ThermalView::widgetToImage(const QPointF& p) const {
  const QRectF r = imageRect();
  const int w = frame_ ? frame_->width : 640, h = frame_ ? frame_->height : 512;
  return {(p.x() - r.left()) / r.width() * w, (p.y() - r.top()) / r.height() * h};
}

QPointF ThermalView::imageToWidget(const QPointF& p) const {
  const QRectF r = imageRect();
  const int w = frame_ ? frame_->width : 640, h = frame_ ? frame_->height : 512;
  return {r.left() + p.x() * r.width() / w, r.top() + p.y() * r.height() / h};
}

void ThermalView::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.fillRect(rect(), palette().color(QPalette::Window).darker(140));
  if (composed_.isNull()) {
    p.setPen(palette().color(QPalette::Text));
    p.drawText(rect(), Qt::AlignCenter, tr("No thermal frame"));
    return;
  }
  const QRectF ir = imageRect();
  p.setRenderHint(QPainter::SmoothPixmapTransform, ir.width() < composed_.width());
  p.drawImage(ir, composed_);
  const QRectF bar(ir.right() + 12 + kHistWidth, ir.top() + 8, kBarWidth, ir.height() - 16);
  paintColourBar(p, bar);
  paintHistogram(p, bar);

  p.setRenderHint(QPainter::Antialiasing);
  if (tracked_visible_ && !tracked_.empty()) {
    p.setPen(QPen(QColor(80, 255, 120), 1.2));
    for (const QPointF& t : tracked_) {
      const QPointF c = imageToWidget(t + QPointF(0.5, 0.5));
      p.drawLine(c - QPointF(2.5, 0), c + QPointF(2.5, 0));
      p.drawLine(c - QPointF(0, 2.5), c + QPointF(0, 2.5));
    }
  }
  paintTools(p);
  paintReadout(p);
}

void ThermalView::paintColourBar(QPainter& p, const QRectF& bar) {
  // Through the scale itself, so steps and the isotherm band show on the bar as in the image.
  for (int i = 0; i < int(bar.height()); ++i) {
    const double v = 1.0 - double(i) / std::max(1.0, bar.height() - 1);
    p.fillRect(QRectF(bar.left(), bar.top() + i, bar.width(), 1.0), rgb(scale_.map(scale_.lo_k + v * (scale_.hi_k - scale_.lo_k))));
  }
  p.setPen(palette().color(QPalette::WindowText));
  p.drawRect(bar);
  QFont f = font();
  f.setPointSizeF(f.pointSizeF() * 0.85);
  p.setFont(f);
  for (int i = 0; i <= 4; ++i) {
    const double s = double(i) / 4;
    const double c = toC(scale_.lo_k + (scale_.hi_k - scale_.lo_k) * s);
    const double y = bar.bottom() - s * bar.height();
    p.drawLine(QPointF(bar.right(), y), QPointF(bar.right() + 3, y));
    p.drawText(QRectF(bar.right() + 5, y - 8, kBarMargin, 16), Qt::AlignLeft | Qt::AlignVCenter,
               QString::number(c, 'f', std::abs(scale_.hi_k - scale_.lo_k) < 5 ? 2 : 1));
  }
  p.drawText(QRectF(bar.left() - 4, bar.top() - 18, kBarMargin, 14), Qt::AlignLeft, QStringLiteral("\u00b0C"));
}

void ThermalView::paintReadout(QPainter& p) {
  QStringList lines;
  if (cursor_px_ && !radiometric_)
    lines << QStringLiteral("(%1, %2)  intensity %3  (8-bit camera: no temperature)")
                 .arg(cursor_px_->x())
                 .arg(cursor_px_->y())
                 .arg(frame_->at(cursor_px_->x(), cursor_px_->y()));
  if (cursor_px_) {
    if (auto c = temperatureCAt(cursor_px_->x(), cursor_px_->y()))
      lines << QStringLiteral("(%1, %2)  %3 \u00b0C  [%4]")
                   .arg(cursor_px_->x())
                   .arg(cursor_px_->y())
                   .arg(*c, 0, 'f', 2)
                   .arg(frame_->at(cursor_px_->x(), cursor_px_->y()));
  }
  int shown = 0;
  for (const ViewTool& t : tools_) {
    if (!radiometric_ || !t.measured || t.reading.stats.pixels == 0) continue;
    if (++shown > 4) break;  // the tool table has them all
    const auto& s = t.reading.stats;
    lines << (t.tool.kind == inspect::ImageToolKind::Spot
                  ? QStringLiteral("%1  %2 \u00b0C").arg(t.name).arg(s.mean_k - kZeroCelsiusK, 0, 'f', 2)
                  : QStringLiteral("%1  min %2  max %3  mean %4 \u00b0C")
                        .arg(t.name)
                        .arg(s.min_k - kZeroCelsiusK, 0, 'f', 2)
                        .arg(s.max_k - kZeroCelsiusK, 0, 'f', 2)
                        .arg(s.mean_k - kZeroCelsiusK, 0, 'f', 2));
  }
  if (lines.isEmpty()) return;
  const QRectF ir = imageRect();
  const QFontMetrics fm(font());
  int wmax = 0;
  for (const auto& l : lines) wmax = std::max(wmax, fm.horizontalAdvance(l));
  const QRectF box(ir.left() + 6, ir.bottom() - 6 - fm.height() * lines.size() - 6, wmax + 12,
                   fm.height() * lines.size() + 6);
  p.setPen(Qt::NoPen);
  p.setBrush(QColor(0, 0, 0, 160));
  p.drawRoundedRect(box, 4, 4);
  p.setPen(Qt::white);
  for (int i = 0; i < lines.size(); ++i)
    p.drawText(QPointF(box.left() + 6, box.top() + 3 + fm.ascent() + i * fm.height()), lines[i]);
}

void ThermalView::mouseMoveEvent(QMouseEvent* e) {
  if (!frame_) return;
  const QPointF ip = widgetToImage(e->pos());
  const QPoint px(int(std::floor(ip.x())), int(std::floor(ip.y())));
  if (px.x() >= 0 && px.y() >= 0 && px.x() < frame_->width && px.y() < frame_->height) {
    cursor_px_ = px;
    if (!radiometric_)
      emit cursorReadout(QStringLiteral("x %1  y %2  intensity %3 (8-bit non-radiometric camera: no temperature)")
                             .arg(px.x())
                             .arg(px.y())
                             .arg(frame_->at(px.x(), px.y())));
    else if (auto c = temperatureCAt(px.x(), px.y()))
      emit cursorReadout(QStringLiteral("x %1  y %2  %3 \u00b0C  (%4 counts)")
                             .arg(px.x())
                             .arg(px.y())
                             .arg(*c, 0, 'f', 2)
                             .arg(frame_->at(px.x(), px.y())));
  } else {
    cursor_px_.reset();
  }
  if (e->buttons() & Qt::LeftButton) toolDrag(ip);
  update();
}

void ThermalView::leaveEvent(QEvent*) {
  cursor_px_.reset();
  update();
}

void ThermalView::resizeEvent(QResizeEvent*) { update(); }

}  // namespace thermomap::gui

// ThermalView's measurement tools: placing them with the mouse, moving and deleting them, measuring them on
// every frame (thermomap/inspect/image_tools.h, the numbers `thermomap-cli measure` prints) and drawing them.
#include <QKeyEvent>
#include <QMouseEvent>
#include <QPainter>
#include <algorithm>
#include <cmath>

#include "thermomap/gui/thermal_view.h"

namespace thermomap::gui {

using inspect::ImagePoint;
using inspect::ImageTool;
using inspect::ImageToolKind;

namespace {
QString prefix(ImageToolKind k) {
  switch (k) {
    case ImageToolKind::Spot: return QStringLiteral("Sp");
    case ImageToolKind::Box: return QStringLiteral("Bx");
    case ImageToolKind::Polygon: return QStringLiteral("Po");
    case ImageToolKind::Line: return QStringLiteral("Li");
  }
  return QStringLiteral("?");
}
QPointF qp(const ImagePoint& p) { return {p.x, p.y}; }
double segmentDistance(const QPointF& p, const QPointF& a, const QPointF& b) {
  const QPointF ab = b - a;
  const double len2 = QPointF::dotProduct(ab, ab);
  const double t = len2 > 0 ? std::clamp(QPointF::dotProduct(p - a, ab) / len2, 0.0, 1.0) : 0.0;
  const QPointF d = p - (a + t * ab);
  return std::hypot(d.x(), d.y());
}
RegionStats toRegion(const inspect::ToolStats& s) {
  RegionStats r;
  r.pixels = s.pixels;
  r.min_c = s.min_k - kZeroCelsiusK;
  r.max_c = s.max_k - kZeroCelsiusK;
  r.mean_c = s.mean_k - kZeroCelsiusK;
  return r;
}
}  // namespace

int ThermalView::addTool(ImageTool t) {
  (void)inspect::toolPixels(t, 1, 1);  // validates (throws InputError on a malformed tool)
  ViewTool v;
  v.id = next_tool_id_++;
  v.name = prefix(t.kind) + QString::number(v.id);
  v.tool = std::move(t);
  measure(v);
  tools_.push_back(std::move(v));
  emit toolsChanged();
  emit regionsChanged();
  update();
  return tools_.back().id;
}

bool ThermalView::removeTool(int id) {
  auto it = std::find_if(tools_.begin(), tools_.end(), [id](const ViewTool& t) { return t.id == id; });
  if (it == tools_.end()) return false;
  tools_.erase(it);
  if (selected_ == id) selected_ = 0;
  emit toolsChanged();
  emit regionsChanged();
  update();
  return true;
}

bool ThermalView::moveTool(int id, double dx, double dy) {
  for (ViewTool& t : tools_)
    if (t.id == id) {
      t.tool.translate(dx, dy);
      measure(t);
      emit regionsChanged();
      update();
      return true;
    }
  return false;
}

bool ThermalView::setToolObject(int id, const inspect::ToolObject& object) {
  for (ViewTool& t : tools_)
    if (t.id == id) {
      const inspect::ToolObject old = t.tool.object;
      t.tool.object = object;
      try {
        (void)inspect::toolPixels(t.tool, 1, 1);
      } catch (const InputError&) {
        t.tool.object = old;
        return false;
      }
      measure(t);
      emit regionsChanged();
      update();
      return true;
    }
  return false;
}

void ThermalView::clearTools() {
  tools_.clear();
  selected_ = 0;
  polygon_draft_.clear();
  emit toolsChanged();
  emit regionsChanged();
  update();
}

const ViewTool* ThermalView::tool(int id) const {
  for (const ViewTool& t : tools_)
    if (t.id == id) return &t;
  return nullptr;
}

void ThermalView::selectTool(int id) {
  if (id != 0 && !tool(id)) id = 0;
  if (selected_ == id) return;
  selected_ = id;
  emit toolSelected(id);
  update();
}

void ThermalView::setToolMode(ToolMode mode) {
  tool_mode_ = mode;
  polygon_draft_.clear();
  update();
}

std::optional<double> ThermalView::deltaTK(int a, int b) const {
  const ViewTool* ta = tool(a);
  const ViewTool* tb = tool(b);
  if (!ta || !tb || !ta->measured || !tb->measured || ta->reading.stats.pixels == 0 || tb->reading.stats.pixels == 0)
    return std::nullopt;
  return inspect::deltaTK(ta->reading, tb->reading);
}

void ThermalView::measure(ViewTool& t) const {
  t.measured = false;
  if (!frame_ || frame_->empty() || !radiometric_) return;
  t.reading = inspect::measureTool(*frame_, settings_.radiometry, t.tool);
  t.measured = true;
}

void ThermalView::updateStats() {
  for (ViewTool& t : tools_) measure(t);
  emit regionsChanged();
}

std::optional<RegionStats> ThermalView::lastStats(ImageToolKind kind) const {
  for (auto it = tools_.rbegin(); it != tools_.rend(); ++it)
    if (it->tool.kind == kind && it->measured) return toRegion(it->reading.stats);
  return std::nullopt;
}
std::optional<RegionStats> ThermalView::spotStats() const { return lastStats(ImageToolKind::Spot); }
std::optional<RegionStats> ThermalView::boxStats() const { return lastStats(ImageToolKind::Box); }

void ThermalView::setSpot(const QPoint& px) { addTool(ImageTool::spot(px.x() + 0.5, px.y() + 0.5, 3)); }

void ThermalView::setBox(const QRect& r0) {
  const QRect r = r0.normalized();
  addTool(ImageTool::box(r.left(), r.top(), r.width(), r.height()));
}

int ThermalView::toolAt(const QPointF& ip) const {
  const double tol = 4.0 * std::max(1.0, double(frame_ ? frame_->width : 640) / std::max(1.0, imageRect().width()));
  for (auto it = tools_.rbegin(); it != tools_.rend(); ++it) {
    const auto& pts = it->tool.points;
    switch (it->tool.kind) {
      case ImageToolKind::Spot:
        if (std::hypot(ip.x() - pts[0].x, ip.y() - pts[0].y) <= tol + it->tool.spot_size_px / 2.0) return it->id;
        break;
      case ImageToolKind::Box:
        if (QRectF(qp(pts[0]), qp(pts[1]) + QPointF(1, 1)).adjusted(-tol, -tol, tol, tol).contains(ip)) return it->id;
        break;
      case ImageToolKind::Line:
        if (segmentDistance(ip, qp(pts[0]), qp(pts[1])) <= tol) return it->id;
        break;
      case ImageToolKind::Polygon: {
        QPolygonF poly;
        for (const auto& p : pts) poly << qp(p);
        if (poly.containsPoint(ip, Qt::OddEvenFill)) return it->id;
        for (int i = 0; i < poly.size(); ++i)
          if (segmentDistance(ip, poly[i], poly[(i + 1) % poly.size()]) <= tol) return it->id;
        break;
      }
    }
  }
  return 0;
}

void ThermalView::mousePressEvent(QMouseEvent* e) {
  if (!frame_) return;
  setFocus(Qt::MouseFocusReason);
  const QPointF ip = widgetToImage(e->pos());
  if (e->button() == Qt::RightButton) {
    if (!polygon_draft_.empty()) {
      finishPolygon();
    } else if (const int id = toolAt(ip)) {
      removeTool(id);  // a right click deletes the tool under the cursor
    }
    return;
  }
  if (e->button() != Qt::LeftButton) return;
  if (tool_mode_ == ToolMode::Polygon) {
    polygon_draft_.push_back({ip.x(), ip.y()});
    update();
    return;
  }
  if (tool_mode_ == ToolMode::Move) {
    selectTool(toolAt(ip));
    move_last_ = ip;
    return;
  }
  drag_start_ = ip;
  drag_now_ = ip;
}

void ThermalView::toolDrag(const QPointF& ip) {
  if (tool_mode_ == ToolMode::Move && move_last_ && selected_) {
    // Whole pixels for boxes and spots so they keep covering whole pixels.
    QPointF d = ip - *move_last_;
    const ViewTool* t = tool(selected_);
    if (t && t->tool.kind == ImageToolKind::Box) d = QPointF(std::round(d.x()), std::round(d.y()));
    if (d.isNull()) return;
    moveTool(selected_, d.x(), d.y());
    *move_last_ += d;
    return;
  }
  if (drag_start_) drag_now_ = ip;
}

void ThermalView::mouseReleaseEvent(QMouseEvent* e) {
  if (e->button() != Qt::LeftButton) return;
  if (move_last_) {
    toolDrag(widgetToImage(e->pos()));  // the drag's end (a move event need not carry the button)
    move_last_.reset();
    return;
  }
  if (!frame_ || !drag_start_) return;
  const QPointF a = *drag_start_, b = widgetToImage(e->pos());
  drag_start_.reset();
  drag_now_.reset();
  const QPoint pa(int(std::floor(a.x())), int(std::floor(a.y())));
  const QPoint pb(int(std::floor(b.x())), int(std::floor(b.y())));
  const bool click = std::abs(pa.x() - pb.x()) <= 2 && std::abs(pa.y() - pb.y()) <= 2;
  int id = 0;
  switch (tool_mode_) {
    case ToolMode::Auto:
      if (click) {
        setSpot(pb);  // a click is a spot meter
      } else {
        setBox(QRect(pa, pb));
      }
      id = tools_.back().id;
      break;
    case ToolMode::Spot:
      setSpot(pb);
      id = tools_.back().id;
      break;
    case ToolMode::Box:
      if (click) return;
      setBox(QRect(pa, pb));
      id = tools_.back().id;
      break;
    case ToolMode::Line:
      if (click) return;
      id = addTool(ImageTool::line({pa.x() + 0.5, pa.y() + 0.5}, {pb.x() + 0.5, pb.y() + 0.5}));
      break;
    default:
      return;
  }
  selectTool(id);
}

void ThermalView::mouseDoubleClickEvent(QMouseEvent* e) {
  if (tool_mode_ == ToolMode::Polygon && e->button() == Qt::LeftButton) finishPolygon();
}

void ThermalView::finishPolygon() {
  std::vector<ImagePoint> pts = std::move(polygon_draft_);
  polygon_draft_.clear();
  // A double click also delivered a press: drop a repeated last vertex.
  while (pts.size() >= 2 && std::hypot(pts.back().x - pts[pts.size() - 2].x, pts.back().y - pts[pts.size() - 2].y) < 1.0)
    pts.pop_back();
  if (pts.size() >= 3) selectTool(addTool(ImageTool::polygon(std::move(pts))));
  update();
}

void ThermalView::keyPressEvent(QKeyEvent* e) {
  if ((e->key() == Qt::Key_Delete || e->key() == Qt::Key_Backspace) && selected_) {
    removeTool(selected_);
  } else if (e->key() == Qt::Key_Escape) {
    polygon_draft_.clear();
    drag_start_.reset();
    update();
  } else if ((e->key() == Qt::Key_Return || e->key() == Qt::Key_Enter) && !polygon_draft_.empty()) {
    finishPolygon();
  } else {
    QWidget::keyPressEvent(e);
  }
}

void ThermalView::paintTools(QPainter& p) {
  auto w = [this](const ImagePoint& ip) { return imageToWidget(qp(ip)); };
  QFont f = font();
  f.setBold(true);
  p.setFont(f);
  for (const ViewTool& t : tools_) {
    const bool sel = t.id == selected_;
    const QColor c = sel ? QColor(255, 230, 80) : Qt::white;
    p.setPen(QPen(QColor(0, 0, 0, 150), 3.0));  // a dark halo so the tool reads on any palette
    QPointF label;
    for (int pass = 0; pass < 2; ++pass) {
      if (pass == 1) p.setPen(QPen(c, sel ? 2.0 : 1.4));
      const auto& pts = t.tool.points;
      switch (t.tool.kind) {
        case ImageToolKind::Spot: {
          const QPointF cc = w(pts[0]);
          p.setBrush(Qt::NoBrush);
          p.drawEllipse(cc, 6, 6);
          p.drawLine(cc - QPointF(10, 0), cc - QPointF(3, 0));
          p.drawLine(cc + QPointF(3, 0), cc + QPointF(10, 0));
          p.drawLine(cc - QPointF(0, 10), cc - QPointF(0, 3));
          p.drawLine(cc + QPointF(0, 3), cc + QPointF(0, 10));
          label = cc + QPointF(9, -9);
          break;
        }
        case ImageToolKind::Box: {
          const QRectF r(w(pts[0]), w({pts[1].x + 1, pts[1].y + 1}));
          p.setBrush(Qt::NoBrush);
          p.drawRect(r);
          label = r.topLeft() + QPointF(3, -4);
          break;
        }
        case ImageToolKind::Line:
          p.drawLine(w(pts[0]), w(pts[1]));
          p.drawEllipse(w(pts[0]), 2.5, 2.5);
          p.drawEllipse(w(pts[1]), 2.5, 2.5);
          label = w(pts[0]) + QPointF(4, -6);
          break;
        case ImageToolKind::Polygon: {
          QPolygonF poly;
          for (const auto& q : pts) poly << w(q);
          p.setBrush(Qt::NoBrush);
          p.drawPolygon(poly);
          label = poly.boundingRect().topLeft() + QPointF(3, -4);
          break;
        }
      }
    }
    // Hottest / coldest pixel of an area tool.
    if (t.measured && t.reading.stats.pixels > 1 && t.tool.kind != ImageToolKind::Spot) {
      p.setPen(QPen(QColor(255, 60, 40), 1.5));
      const QPointF hi = w(t.reading.stats.max_at);
      p.drawLine(hi - QPointF(4, 4), hi + QPointF(4, 4));
      p.drawLine(hi - QPointF(4, -4), hi + QPointF(4, -4));
      p.setPen(QPen(QColor(80, 160, 255), 1.5));
      const QPointF lo = w(t.reading.stats.min_at);
      p.drawLine(lo - QPointF(4, 4), lo + QPointF(4, 4));
      p.drawLine(lo - QPointF(4, -4), lo + QPointF(4, -4));
    }
    p.setPen(QColor(0, 0, 0, 180));
    p.drawText(label + QPointF(1, 1), t.name);
    p.setPen(c);
    p.drawText(label, t.name);
  }
  p.setFont(font());
  // What is being drawn.
  p.setPen(QPen(QColor(255, 230, 80), 1.2, Qt::DashLine));
  p.setBrush(Qt::NoBrush);
  if (drag_start_ && drag_now_) {
    if (tool_mode_ == ToolMode::Line)
      p.drawLine(imageToWidget(*drag_start_), imageToWidget(*drag_now_));
    else
      p.drawRect(QRectF(imageToWidget(*drag_start_), imageToWidget(*drag_now_)).normalized());
  }
  if (!polygon_draft_.empty()) {
    QPolygonF poly;
    for (const auto& q : polygon_draft_) poly << w(q);
    p.drawPolyline(poly);
  }
}

void ThermalView::paintHistogram(QPainter& p, const QRectF& bar) {
  if (histogram_.empty()) return;
  const int peak = *std::max_element(histogram_.begin(), histogram_.end());
  if (peak <= 0) return;
  // Bins from the bottom (lo) to the top (hi) of the bar; bars grow to the left of it.
  const double bin_h = bar.height() / double(histogram_.size());
  p.setPen(Qt::NoPen);
  p.setBrush(palette().color(QPalette::WindowText));
  p.setOpacity(0.6);
  for (std::size_t i = 0; i < histogram_.size(); ++i) {
    const double len = (bar.left() - 4 - (bar.left() - 26)) * double(histogram_[i]) / peak;
    const double y = bar.bottom() - (i + 1) * bin_h;
    p.drawRect(QRectF(bar.left() - 3 - len, y, len, std::max(1.0, bin_h - 0.5)));
  }
  p.setOpacity(1.0);
}

}  // namespace thermomap::gui

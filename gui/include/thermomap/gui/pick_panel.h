#pragma once
// The map view's pick readout (a dock of the main window): x, y, z, temperature, number of views and the
// distance to the rig path of the last pick; the distance and temperature difference of two picks; and the
// thumbnail of the keyframe that saw the point (the one that textured the mesh face, else the nearest keyframe
// whose image holds the point), with the point marked. Keyframe images come from the open map store.
#include <QLabel>
#include <QString>
#include <QWidget>
#include <memory>
#include <optional>

#include "thermomap/gui/map_pick.h"

namespace thermomap {
class MapStore;
}

namespace thermomap::gui {

// One line for the status bar: "x y z m · 21.4 °C · 3 views · 2.31 m from the path".
QString describePick(const PickResult& p);
QString describeMeasure(const PickResult& a, const PickResult& b);  // "Δ 1.234 m · ΔT +2.1 K"

class PickPanel : public QWidget {
  Q_OBJECT
 public:
  explicit PickPanel(QWidget* parent = nullptr);
  ~PickPanel() override;
  // The map store the keyframe thumbnails come from (empty: none).
  void setMapStore(const QString& path);
  void showPick(const PickResult& p);
  void showMeasure(const PickResult& a, const PickResult& b);
  // The keyframe id of the thumbnail shown (-1 none) and the pixel the point is marked at.
  std::int64_t thumbnailKeyframe() const { return thumb_kf_; }
  std::optional<QPointF> thumbnailPixel() const { return thumb_px_; }
  const QImage& thumbnail() const { return thumb_; }

 private:
  void showThumbnail(const PickResult& p);
  struct Store;
  std::unique_ptr<Store> store_;
  QLabel* text_ = nullptr;
  QLabel* image_ = nullptr;
  std::int64_t thumb_kf_ = -1;
  std::optional<QPointF> thumb_px_;
  QImage thumb_;
};

}  // namespace thermomap::gui

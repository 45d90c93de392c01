// MapView: a region outlined on the map and the camera flown to it (the Anomalies panel's selection).
#include <algorithm>
#include <cmath>

#include "map_view_impl.h"

namespace thermomap::gui {

void MapView::setHighlight(const std::vector<Eigen::Vector3d>& segments) {
  d_->highlightSegments = segments.size() / 2;
  d_->highlight.defer(segments, false);
  render();
}

std::size_t MapView::highlightSegmentCount() const { return d_->highlightSegments; }

void MapView::focusOn(const Eigen::Vector3d& center, const Eigen::Vector3d& from_direction, double radius) {
  d_->follow = false;
  const Eigen::Vector3d dir =
      from_direction.norm() > 1e-9 ? from_direction.normalized() : Eigen::Vector3d(0, -1, 0.5).normalized();
  const double dist = std::max(3.0, 6.0 * radius);  // the region and its surroundings
  d_->focus = center;
  d_->exec([d = d_.get(), center, dir, dist] {
    // The map's up (a tracked map is in its first camera's frame: -y), unless the view is along it (a floor or a
    // ceiling seen from above or below): then any perpendicular.
    Eigen::Vector3d up = d->upAxis();
    if (std::abs(up.dot(dir)) > 0.95) up = std::abs(dir.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
    d->placeCamera(center + dir * dist, center, up);
  });
  render();
}

std::optional<Eigen::Vector3d> MapView::focusPoint() const { return d_->focus; }

}  // namespace thermomap::gui

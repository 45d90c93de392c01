#pragma once
// The raw thermal frame through a palette (shared colormaps of core/mapping), the temperature in degrees
// Celsius under the cursor (the camera's radiometry, never counts / 256), spot and box min/max/mean, a
// colour bar, and the LiDAR points projected into the image coloured by depth.
#include <QImage>
#include <QWidget>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "thermomap/geometry/radiometry.h"
#include "thermomap/gui/session_source.h"
#include "thermomap/gui/thermal_image.h"
#include "thermomap/mapping/colormap.h"

namespace thermomap::gui {

struct RegionStats {
  int pixels = 0;
  double min_c = 0, max_c = 0, mean_c = 0;
};

class ThermalView : public QWidget {
  Q_OBJECT
 public:
  explicit ThermalView(QWidget* parent = nullptr);

  // --- settings
  void setColormap(Colormap cm);
  Colormap colormap() const { return settings_.colormap; }
  void setRangeMode(RangeMode mode);
  RangeMode rangeMode() const { return settings_.range_mode; }
  void setFixedRangeC(double lo_c, double hi_c);  // used in RangeMode::Fixed
  void setQuantiles(double q_lo, double q_hi);
  void setRadiometry(const Radiometry& r);
  // false: an 8-bit non-radiometric camera (KITTI): the readouts show intensities and say why, no temperature.
  void setRadiometric(bool on) { radiometric_ = on; update(); }
  const Radiometry& radiometry() const { return settings_.radiometry; }
  void setOverlayVisible(bool on);
  bool overlayVisible() const { return settings_.overlay_visible; }
  void setOverlayPointSize(int px);  // square side in image pixels
  int overlayPointSize() const { return settings_.point_size; }
  void setOverlayOpacity(double a);  // 0..1
  double overlayOpacity() const { return settings_.opacity; }
  // Depth range of the overlay colours; unset = from the 2%/98% quantiles of each scan's depths.
  void setOverlayDepthRange(std::optional<std::pair<float, float>> near_far_m);

  // --- content
  void showStep(const PlaybackStepPtr& step);
  void setFrame(ThermalFramePtr frame, std::vector<OverlayPoint> overlay = {});
  // A frame composed elsewhere (a worker); recomposed here only if the settings changed meanwhile.
  void setImage(ThermalImagePtr image);
  void clear();
  const ThermalDisplaySettings& displaySettings() const { return settings_; }
  const ThermalFramePtr& frame() const { return frame_; }
  // Optional layer: the tracker's points in this frame (drawn in widget space, not into the image).
  void setTrackedPixels(std::vector<QPointF> pixels);
  void setTrackedVisible(bool on);
  bool trackedVisible() const { return tracked_visible_; }

  // --- queries (readout, tests)
  std::optional<double> temperatureCAt(int x, int y) const;
  const ColorScale& scale() const { return scale_; }
  // The composed image at image resolution: palette + overlay, as painted.
  const QImage& composedImage() const { return composed_; }
  std::uint64_t composedFrames() const { return composed_here_; }  // images composed on this (GUI) thread
  QRgb overlayColor(float depth_m) const;
  std::pair<float, float> overlayDepthRange() const { return depth_range_; }
  const std::vector<OverlayPoint>& overlayPoints() const { return overlay_; }
  // Widget <-> image pixel mapping of the current layout.
  QPointF widgetToImage(const QPointF& p) const;
  QPointF imageToWidget(const QPointF& p) const;
  void setSpot(const QPoint& image_px);
  void setBox(const QRect& image_rect);
  void clearRegions();
  std::optional<RegionStats> spotStats() const { return spot_stats_; }
  std::optional<RegionStats> boxStats() const { return box_stats_; }

  QSize sizeHint() const override { return {640, 512}; }

 signals:
  void cursorReadout(const QString& text);
  void rangeChanged(double lo_c, double hi_c);
  void displaySettingsChanged();
  void regionsChanged();

 protected:
  void paintEvent(QPaintEvent*) override;
  void mouseMoveEvent(QMouseEvent*) override;
  void mousePressEvent(QMouseEvent*) override;
  void mouseReleaseEvent(QMouseEvent*) override;
  void leaveEvent(QEvent*) override;
  void resizeEvent(QResizeEvent*) override;

 private:
  bool radiometric_ = true;
  void recompute();       // compose the current frame with the current settings (GUI thread)
  void recolour() { recompute(); }
  void adopt(ThermalImagePtr image);
  void settingsChanged();  // bump the generation, recompose, tell the bridge
  void updateStats();
  RegionStats statsIn(const QRect& r) const;
  QRectF imageRect() const;  // where the image is painted in the widget
  void paintColourBar(QPainter& p, const QRectF& bar);
  void paintReadout(QPainter& p);

  ThermalFramePtr frame_;
  std::vector<OverlayPoint> overlay_;
  std::shared_ptr<const std::vector<float>> kelvin_;
  ThermalDisplaySettings settings_;
  ColorScale scale_;
  std::pair<float, float> depth_range_{0.5f, 30.f};
  QImage composed_;
  std::uint64_t composed_here_ = 0;
  std::vector<QPointF> tracked_;
  bool tracked_visible_ = false;
  std::optional<QPoint> cursor_px_;
  std::optional<QPoint> spot_;
  std::optional<QRect> box_;
  std::optional<QPoint> drag_start_;
  std::optional<RegionStats> spot_stats_, box_stats_;
};

}  // namespace thermomap::gui

#pragma once
// The raw thermal frame through a palette (shared colormaps of core/mapping), the temperature in degrees
// Celsius under the cursor (the camera's radiometry, never counts / 256), the measurement tools (spot, box,
// polygon, line with its profile: thermomap/inspect/image_tools.h, in image coordinates, measured again on
// every frame), a colour bar with the frame's histogram beside it, and the LiDAR points projected into the
// image coloured by depth.
#include <QImage>
#include <QWidget>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "thermomap/geometry/radiometry.h"
#include "thermomap/gui/session_source.h"
#include "thermomap/inspect/image_tools.h"
#include "thermomap/gui/thermal_image.h"
#include "thermomap/mapping/colormap.h"

namespace thermomap::gui {

class ColourScaleModel;

struct RegionStats {
  int pixels = 0;
  double min_c = 0, max_c = 0, mean_c = 0;
};

// A measurement tool placed on the view: its geometry and object parameters, and its reading on the frame
// shown (NaN stats without a radiometric frame).
struct ViewTool {
  int id = 0;
  QString name;  // "Sp1", "Bx2", "Po3", "Li4" (FLIR's habit)
  inspect::ImageTool tool;
  inspect::ToolReading reading;
  bool measured = false;  // reading is from the current frame
};

// What a left click / drag does on the view. Auto: a click is a spot, a drag a box.
enum class ToolMode { Auto, Spot, Box, Polygon, Line, Move };

class ThermalView : public QWidget {
  Q_OBJECT
 public:
  explicit ThermalView(QWidget* parent = nullptr);

  // --- settings
  void setColormap(Colormap cm);
  Colormap colormap() const { return settings_.colormap; }
  void setRangeMode(RangeMode mode);
  // Locked with a given range (the colour model's, shared with the map).
  void setLockedRangeK(double lo_k, double hi_k);
  // Isotherm / alarm band of the palette (ColorScale::isotherm).
  void setIsotherm(const Isotherm& iso);
  // Palette, range mode and range, percentiles and isotherm of the shared colour model, in one recomposition.
  void applyColourModel(const ColourScaleModel& model);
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
  // Shortcuts: a 3x3 spot meter / a box (inclusive corners) added as tools; the stats of the last of each.
  void setSpot(const QPoint& image_px);
  void setBox(const QRect& image_rect);
  void clearRegions() { clearTools(); }
  std::optional<RegionStats> spotStats() const;
  std::optional<RegionStats> boxStats() const;

  // --- measurement tools (thermal_view_tools.cpp)
  int addTool(inspect::ImageTool tool);  // the new tool's id; throws InputError on a malformed tool
  bool removeTool(int id);
  bool moveTool(int id, double dx_px, double dy_px);
  bool setToolObject(int id, const inspect::ToolObject& object);
  void clearTools();
  const std::vector<ViewTool>& tools() const { return tools_; }
  const ViewTool* tool(int id) const;
  int selectedTool() const { return selected_; }  // 0: none
  void selectTool(int id);
  void setToolMode(ToolMode mode);
  ToolMode toolMode() const { return tool_mode_; }
  // a's mean minus b's mean, kelvin; nullopt when either is unknown or unmeasured.
  std::optional<double> deltaTK(int a, int b) const;
  // Frame histogram over the colour range (the bars beside the colour scale).
  const std::vector<int>& histogram() const { return histogram_; }

  QSize sizeHint() const override { return {640, 512}; }

 signals:
  void cursorReadout(const QString& text);
  void rangeChanged(double lo_c, double hi_c);
  void displaySettingsChanged();
  void regionsChanged();   // tool readings changed (a new frame, a tool moved or edited)
  void toolsChanged();     // tools added, removed or renamed
  void toolSelected(int id);
  // "Show on map": the tool as the patch of surface it covers on the keyframe shown (the 3D view answers it
  // with inspect::pointsSeenByTool, thermomap/inspect/tool_patch.h).
  void toolOnMapRequested(int id);

 protected:
  void paintEvent(QPaintEvent*) override;
  void mouseMoveEvent(QMouseEvent*) override;
  void mousePressEvent(QMouseEvent*) override;
  void mouseReleaseEvent(QMouseEvent*) override;
  void mouseDoubleClickEvent(QMouseEvent*) override;
  void keyPressEvent(QKeyEvent*) override;
  void leaveEvent(QEvent*) override;
  void resizeEvent(QResizeEvent*) override;

 private:
  bool radiometric_ = true;
  void recompute();       // compose the current frame with the current settings (GUI thread)
  void recolour() { recompute(); }
  void adopt(ThermalImagePtr image);
  void settingsChanged();  // bump the generation, recompose, tell the bridge
  void updateStats();
  void measure(ViewTool& t) const;
  int toolAt(const QPointF& image_pos) const;  // topmost tool near an image position, 0: none
  void toolDrag(const QPointF& image_pos);
  void finishPolygon();
  void paintTools(QPainter& p);
  void paintHistogram(QPainter& p, const QRectF& bar);
  std::optional<RegionStats> lastStats(inspect::ImageToolKind kind) const;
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
  std::vector<ViewTool> tools_;
  int next_tool_id_ = 1;
  int selected_ = 0;
  ToolMode tool_mode_ = ToolMode::Auto;
  std::optional<QPointF> drag_start_;  // image position where the left button went down
  std::optional<QPointF> drag_now_;
  std::optional<QPointF> move_last_;   // Move mode: last image position of the drag
  std::vector<inspect::ImagePoint> polygon_draft_;
  std::vector<int> histogram_;
};

}  // namespace thermomap::gui

#pragma once
// The 3D view (VTK rendering off screen on its own thread, the image painted here; or, by THERMOMAP_MAP_WIDGET,
// a QVTKOpenGLStereoWidget / QVTKOpenGLNativeWidget on the GUI thread; behind a pimpl so VTK headers stay in
// map_view.cpp):
// the thermographic cloud coloured by temperature, or a raw LiDAR scan coloured by height, with a scalar
// bar; the estimated trajectory, the ground truth, keyframe frusta, loop edges, the rig; a camera that
// follows the rig or is free. Large clouds render through a level-of-detail subsample shown while the
// user moves the camera, so a million points stay fluid.
#include <QImage>
#include <QWidget>
#include <cstdint>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "thermomap/geometry/se3.h"
#include "thermomap/gui/display_cloud.h"
#include "thermomap/gui/map_pick.h"
#include "thermomap/io/types.h"
#include "thermomap/mapping/colormap.h"
#include "thermomap/mapping/map_types.h"

namespace thermomap {
struct TexturedMesh;
}

namespace thermomap::gui {

class MapView : public QWidget {
  Q_OBJECT
 public:
  explicit MapView(QWidget* parent = nullptr);
  ~MapView() override;

  enum class ColourMode { None, Temperature, Height };

  // A raw scan in the LiDAR frame (or placed with T_world_lidar), coloured by height; replaces the cloud.
  void showScan(const LidarScanPtr& scan, const std::optional<SE3>& T_world_lidar = std::nullopt);
  // The thermographic map, coloured by temperature (NaN = no temperature, grey); replaces the scan.
  // (Builds the display cloud on the calling thread; a run hands over clouds prepared by its worker.)
  void setCloud(std::shared_ptr<const ThermoCloud> cloud);
  // A cloud prepared off the GUI thread (O(1) here: VTK wraps its arrays); lod = the subsample drawn while
  // the camera moves (made here when absent and the cloud is above the interactive budget).
  void setDisplayCloud(DisplayCloudPtr cloud, DisplayCloudPtr lod = nullptr);
  // The textured mesh (TSDF + thermal atlas, `buildTexturedMesh`): the atlas through the palette and the fixed
  // range (else the atlas's 2-98% quantiles) as a texture; hides the cloud while shown. Null removes it.
  void setTexturedMesh(std::shared_ptr<const TexturedMesh> mesh);
  std::size_t meshTriangleCount() const;
  // While a run streams: renders at most ~5 per second.
  void setStreaming(bool on);
  bool streaming() const;
  void setTrajectory(const std::vector<Eigen::Vector3d>& positions);
  void setGroundTruth(const std::vector<Eigen::Vector3d>& positions);
  void setKeyframes(const std::vector<SE3>& T_world_cam);
  void setLoopEdges(const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& edges);
  void setRigPose(const std::optional<SE3>& T_world_cam);
  // A region outlined on the map (consecutive point pairs are segments, drawn bright over everything else),
  // e.g. the selected anomaly's boundary; empty removes it.
  void setHighlight(const std::vector<Eigen::Vector3d>& segments);
  std::size_t highlightSegmentCount() const;
  // Flies the camera to a point, looking at it from `from_direction` (e.g. a surface's normal) at a distance
  // that frames `radius` metres; stops following the rig.
  void focusOn(const Eigen::Vector3d& center, const Eigen::Vector3d& from_direction, double radius);
  std::optional<Eigen::Vector3d> focusPoint() const;
  // The histogram drawn beside the scalar bar at the last render: 48 bins of the drawn points' values over the
  // bar's range, bottom to top (empty before a render with a bar).
  std::vector<int> scaleHistogram() const;
  void clearAll();

  void setColormap(Colormap cm);
  // Temperature display range in kelvin; unset = 2 % / 98 % quantiles of the cloud.
  void setTemperatureRange(std::optional<std::pair<double, double>> lo_hi_k);
  // The shared colour model's scale (palette, range, isotherm; map_view_colour.cpp): auto_range = the cloud's
  // own percentiles instead of scale.lo_k / hi_k. Applies the palette and range above when they change.
  void setColorScale(const ColorScale& scale, bool auto_range);
  const ColorScale& colorScale() const { return colour_scale_; }
  bool colorScaleAutoRange() const { return !colour_range_; }
  void setPointSize(int px);
  // Points drawn while the camera moves (the still frame draws all of them).
  void setInteractivePointBudget(int points);

  ColourMode colourMode() const;
  std::size_t pointCount() const;          // points in the displayed cloud / scan
  std::size_t trajectoryPointCount() const;
  std::size_t keyframeCount() const;
  std::size_t loopEdgeCount() const;
  std::size_t displayedPointCount() const;  // points drawn when still (<= pointCount(): level of detail)
  std::uint64_t renderCount() const;
  double maxRenderMs() const;
  std::pair<double, double> scalarRange() const;  // of the colour mapping (deg C or metres; a section's own)
  bool following() const;
  // Level of detail: whether the subsample is shown (the camera is moving) and its size.
  bool lodActive() const;
  std::size_t lodPointCount() const;
  // What the interactor style reports when the user starts/stops moving the camera (tests, benchmarks).
  void simulateInteraction(bool moving);
  // One render now, bypassing the coalescing (benchmarks; waits for the render thread); its wall time in ms.
  double renderImmediately();
  bool softwareOpenGL() const;  // the renderer found at start-up (decides the point budgets)
  QImage grabImage();

  // Inspection (map_view_inspect.cpp, docs/gui.md "Inspecting the map").
  enum class CameraPreset { Top, Front, Side, FitAll, FollowRig };
  // Top / front / side / fit-all frame the map (robust bounds of the cloud, mesh and path) in that direction.
  void setCameraPreset(CameraPreset p);
  CameraSnapshot camera() const;  // as of the last render
  // Puts the camera at eye looking at focal (e.g. a keyframe's pose: inside a corridor); stops following.
  void setCameraPose(const Eigen::Vector3d& eye, const Eigen::Vector3d& focal, const Eigen::Vector3d& up);
  // Where a map point shows in the view's widget (as of the last render); nullopt behind the eye.
  std::optional<QPointF> projectToWidget(const Eigen::Vector3d& p_map) const;
  // Fly / walk: drag turns about the eye, wheel walks (corridors, tunnels); off: orbit about the focal point.
  void setFlyMode(bool on);
  bool flyMode() const;
  void flyStep(double forward_m, double right_m, double up_m);
  // Eye-dome lighting (vtkEDLShading): depth-edge shading so a cloud reads as surfaces.
  void setEyeDomeLighting(bool on);
  bool eyeDomeLighting() const;
  // The full map (views per point) to pick from; without it the drawn cloud is picked.
  void setPickCloud(std::shared_ptr<const ThermoCloud> cloud);
  // What is under widget pixel `pos`: the mesh when shown (else the cloud), inside the section. A left click
  // without a drag does this, keeps the last two picks (marked in the view) and emits picked(), then measured().
  PickResult pickAt(const QPoint& pos, bool mesh_only = false) const;
  const std::vector<PickResult>& picks() const;
  void clearPicks();
  // Isotherm / alarm colouring of the cloud and the mesh (ColorScale::isotherm); Off shows the palette.
  void setIsotherm(const Isotherm& iso);
  Isotherm isotherm() const;
  std::size_t isothermPointCount() const;  // drawn (still) cloud points inside the band
  std::size_t isothermTexelCount() const;  // mesh atlas texels inside the band
  // Section: only what is inside the box is drawn and picked; the colour range follows the visible points.
  void setSection(const std::optional<SectionBox>& box);
  std::optional<SectionBox> section() const;
  std::size_t visiblePointCount() const;  // drawn (still) cloud points inside the section (all without one)
  const std::vector<Eigen::Vector3d>& trajectory() const;

 signals:
  void picked(const thermomap::gui::PickResult& p);
  void measured(const thermomap::gui::PickResult& a, const thermomap::gui::PickResult& b);
  void hovered(const thermomap::gui::PickResult& p);  // the mesh under the cursor (no button held), throttled

 public slots:
  void setFollow(bool on);
  void resetView();
  void render();  // coalesced: at most one render per ~30 ms (200 ms while streaming); none while hidden

 protected:
  void showEvent(QShowEvent* e) override;

 private:
  void renderNow();
  void forwardInput(QEvent* e);
  bool inspectInput(QEvent* e);  // clicks (pick), hover, walking keys; true when consumed
  void initInspection();  // the toolbar, hover timer, clipping planes
  void updateMarks();
  void hoverPick();
  void updateSectionRange();  // threaded: mouse and wheel to the render thread's interactor
  void onRendered(const QImage& image, double ms, bool requested);
  struct Impl;
  std::unique_ptr<Impl> d_;
  ColorScale colour_scale_;
  std::optional<std::pair<double, double>> colour_range_;
  bool colour_scale_set_ = false;
};

}  // namespace thermomap::gui

Q_DECLARE_METATYPE(thermomap::gui::PickResult)

#pragma once
// The map view's private state (gui/src only: map_view.cpp, map_view_inspect.cpp): every VTK object, the GUI
// side's copies of what it shows, and the render-side helpers. VTK headers stay out of map_view.h.
#include <QElapsedTimer>
#include <QTimer>
#include <array>
#include <atomic>
#include <mutex>

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCommand.h>
#include <vtkFloatArray.h>
#include <vtkGenericRenderWindowInteractor.h>
#include <vtkIdTypeArray.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkPlaneCollection.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkRenderPass.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkSmartPointer.h>
#include <vtkUnsignedCharArray.h>

#include "map_mesh_layer.h"
#include "thermomap/gui/display_cloud.h"
#include "map_view_parts.h"
#include "map_view_style.h"
#include "thermomap/gui/map_pick.h"
#include "thermomap/gui/map_view.h"
#include "thermomap/mapping/texture_atlas.h"

namespace thermomap::gui {

using namespace mapview;  // map_view_parts.h

using PendingLines = std::array<std::optional<std::pair<std::vector<Eigen::Vector3d>, bool>>, 7>;

// What a pick reads, copied (shared pointers to immutable data), so the hover pick can run on a worker.
struct PickScene {
  CameraSnapshot cam;
  int widget_w = 1, widget_h = 1;
  std::shared_ptr<const TexturedMesh> mesh;
  std::shared_ptr<const ThermoCloud> cloud;
  DisplayCloudPtr shown;
  std::optional<SectionBox> section;
  std::shared_ptr<const std::vector<Eigen::Vector3d>> path;
};

struct MapView::Impl {
  // Threaded (default): VTK renders off screen on its own thread, the GUI paints the image (MapCanvas).
  // Stereo: QVTKOpenGLStereoWidget (THERMOMAP_MAP_WIDGET=stereo); Native: QVTKOpenGLNativeWidget (=native);
  // both render on the GUI thread.
  enum class Backend { Threaded, Stereo, Native } backend = Backend::Threaded;
  MapView* q = nullptr;
  QWidget* widget = nullptr;  // the canvas or the QVTK widget
  MapCanvas* canvas = nullptr;
  vtkSmartPointer<vtkRenderWindow> window;
  vtkSmartPointer<vtkGenericRenderWindowInteractor> iren;  // threaded: mouse events forwarded to it
  std::unique_ptr<RenderThread> thread;
  bool inFlight = false;          // threaded: a render job is running (GUI thread)
  std::mutex moveMutex;
  MouseInput lastMove;            // the newest mouse move not yet given to the interactor
  bool moveQueued = false;
  // Queries answered on the GUI thread (the VTK side may be on the render thread).
  std::size_t qPoints = 0, qDisplayed = 0, qLodPoints = 0;
  ColourMode qMode = ColourMode::None;
  std::pair<double, double> qRange{0, 1};
  std::atomic<bool> lodShown{false};
  std::size_t highlightSegments = 0;     // GUI thread: the outline drawn (segments)
  std::optional<Eigen::Vector3d> focus;  // GUI thread: the last focusOn centre
  bool rFollow = false;            // render side copies of follow / rigPose
  std::optional<SE3> rRigPose;

  // Runs a VTK job where the VTK objects live: the render thread (threaded) or here.
  void exec(std::function<void()> job) {
    if (thread) thread->post(std::move(job));
    else job();
  }
  PendingLines takePending() {
    PendingLines p;
    LineLayer* layers[7] = {&trajectory, &groundTruth, &keyframes, &loops, &rig, &marks, &highlight};
    for (int i = 0; i < 7; ++i) {
      p[std::size_t(i)] = std::move(layers[i]->pending);
      layers[i]->pending.reset();
    }
    return p;
  }
  // GUI thread: what the view shows; the VTK side follows in exec().
  void show(DisplayCloudPtr full, DisplayCloudPtr lodc, ColourMode m) {
    if (full && !lodc && full->size() > this->lod()) lodc = subsample(*full, this->lod());
    qShown = full;
    qPoints = full ? full->source_points : 0;
    qMode = full ? m : ColourMode::None;
    qRange = full ? full->range : std::pair<double, double>{0, 1};
    qDisplayed = full ? full->size() : 0;
    qLodPoints = lodc ? lodc->size() : 0;
    exec([this, full, lodc, m] { setDisplay(full, lodc, m); });
  }
  // Render side: the image of the last render.
  // The image, with the histogram of the drawn points beside the scalar bar (map_view_histogram.cpp).
  QImage readImage() {
    QImage img = readRenderWindow(window);
    drawHistogram(img);
    return img;
  }
  void drawHistogram(QImage& img);  // render side
  // Render side: the histogram last drawn (bins over the bar's range, bottom to top) and what it was made of.
  std::vector<int> histBins;
  const DisplayCloud* histOf = nullptr;
  double histLo = 0, histHi = 0;
  // Render side: size the off-screen window (and the interactor) to the canvas.
  void fitSize(int w, int h) {
    w = std::max(w, 16), h = std::max(h, 16);
    const int* cur = window->GetSize();
    if (cur[0] != w || cur[1] != h) window->SetSize(w, h);
    if (iren) iren->UpdateSize(w, h);
  }
  vtkNew<vtkRenderer> renderer;
  // Cloud / scan
  vtkNew<vtkPolyData> cloud;
  vtkNew<vtkPolyDataMapper> cloudMapper;
  vtkNew<vtkActor> cloudActor;
  // Level of detail: while the camera moves, a strided subsample replaces a cloud above the budget.
  vtkNew<vtkPolyData> lodCloud;
  vtkNew<vtkPolyDataMapper> lodMapper;
  vtkNew<vtkActor> lodActor;
  vtkNew<MapStyle> style;
  std::size_t lodBudget = 0;  // 0: pointBudgets().interactive
  std::size_t lod() const { return lodBudget ? lodBudget : pointBudgets().interactive; }
  bool interacting = false;
  bool warmedUp = false;
  // The drawn arrays (VTK wraps them without copying) and 0..n-1 shared by connectivity and offsets.
  DisplayCloudPtr shown, shownLod;
  std::vector<vtkIdType> identity;
  bool streaming = false;
  bool dirty = false;
  bool softwareGl = true;
  std::uint64_t renders = 0;
  double lastRenderMs = 0, maxRenderMs = 0;
  vtkNew<vtkLookupTable> lut;
  vtkNew<vtkScalarBarActor> scalarBar;
  LineLayer trajectory, groundTruth, keyframes, loops, rig, marks, highlight;  // highlight: a selected anomaly
  std::unique_ptr<MapMeshLayer> mesh;          // render side
  std::shared_ptr<const TexturedMesh> meshData;  // GUI side
  std::size_t qMeshTriangles = 0;
  bool meshShown = false;                       // render side
  std::pair<double, double> meshRangeC{0, 1};   // render side: the mesh's colour scale
  std::shared_ptr<const ThermoCloud> thermo;
  ColourMode mode = ColourMode::None;
  Colormap colormap = Colormap::Iron;
  Colormap guiColormap = Colormap::Iron;  // the GUI side's copy (the mesh's colour scale is made there)
  std::optional<std::pair<double, double>> fixedRangeK;
  std::pair<double, double> range{0, 1};
  std::size_t points = 0, keyframeCount = 0, loopEdgeCount = 0;
  std::optional<SE3> rigPose;
  bool follow = false;
  bool cameraPlaced = false;
  QTimer renderTimer;
  QElapsedTimer sinceRender;

  // Inspection (map_view_inspect.cpp). GUI side:
  DisplayCloudPtr qShown;                        // the still cloud drawn
  std::shared_ptr<const ThermoCloud> pickSource; // the full map (views per point), else qShown is picked
  std::vector<Eigen::Vector3d> qTrajectory;
  Isotherm qIso;
  std::optional<SectionBox> qSection;
  std::optional<std::pair<double, double>> qSectionRangeC;  // colour range of the visible points
  std::vector<PickResult> picks;                 // the last one or two clicks
  std::mutex cameraMutex;
  CameraSnapshot qCamera;                        // after each render
  QPoint pressPos;
  bool pressed = false;
  QTimer hoverTimer;
  QPoint hoverPos;
  bool hoverBusy = false;  // a hover pick runs on a worker
  std::atomic<std::size_t> isoPoints{0};
  // Render side:
  Isotherm iso;
  std::optional<SectionBox> section;
  std::optional<std::pair<double, double>> rangeOverride;  // section: the visible points' range
  vtkNew<vtkPlaneCollection> clipPlanes;
  bool edl = false;
  vtkSmartPointer<vtkRenderPass> edlPass;  // set while eye-dome lighting is on; off while the camera moves
  void applyEdl();                          // render side
  PickScene pickScene(const CameraSnapshot& cam) const;  // GUI side
  std::shared_ptr<const TexturedMesh> rMesh;
  bool qFly = false, qEdl = false;         // GUI side copies
  std::atomic<double> qStep{0.5};          // the fly step (set by a fit on the render side)

  ColorScale cloudScale() const {  // render side: what the cloud and the bar are drawn with
    const auto r = rangeOverride ? *rangeOverride : range;
    ColorScale s = ColorScale::fixed(colormap, r.first + kZeroCelsiusK, r.second + kZeroCelsiusK);
    s.isotherm = iso;
    return s;
  }
  ColorScale meshScale() const {
    ColorScale s;
    if (fixedRangeK) s = ColorScale::fixed(guiColormap, fixedRangeK->first, fixedRangeK->second);
    else if (qSectionRangeC)
      s = ColorScale::fixed(guiColormap, qSectionRangeC->first + kZeroCelsiusK, qSectionRangeC->second + kZeroCelsiusK);
    else s = ColorScale::fromQuantiles(guiColormap, meshData->atlas_k.data(), meshData->atlas_k.size(), 0.02, 0.98);
    s.isotherm = qIso;
    return s;
  }
  CameraSnapshot snapshot() {  // render side
    CameraSnapshot c;
    vtkCamera* cam = renderer->GetActiveCamera();
    cam->GetPosition(c.eye.data());
    cam->GetFocalPoint(c.focal.data());
    cam->GetViewUp(c.up.data());
    c.view_angle_deg = cam->GetViewAngle();
    const int* sz = window->GetSize();
    c.width = sz[0];
    c.height = sz[1];
    return c;
  }
  void publishCamera() {  // render side, after a render
    const CameraSnapshot c = snapshot();
    std::lock_guard<std::mutex> lock(cameraMutex);
    qCamera = c;
  }
  void applyIsotherm();           // render side: the cloud's colours through the isotherm
  void applySection();            // render side: clipping planes of the cloud and the mesh
  void fitCamera(const Eigen::Vector3d& dir, const Eigen::Vector3d& up);  // render side
  // Render side: the camera at `eye` looking at `focal`, `up` made orthogonal to the view.
  void placeCamera(const Eigen::Vector3d& eye, const Eigen::Vector3d& focal, const Eigen::Vector3d& up) {
    vtkCamera* cam = renderer->GetActiveCamera();
    cam->SetPosition(eye.data());
    cam->SetFocalPoint(focal.data());
    cam->SetViewUp(up.data());
    cam->OrthogonalizeViewUp();
    renderer->ResetCameraClippingRange();
  }
  Eigen::Vector3d upAxis() const { return mode == ColourMode::Height ? Eigen::Vector3d(0, 0, 1) : Eigen::Vector3d(0, -1, 0); }
  Eigen::AlignedBox3d contentBounds() const;  // render side
  void applyColours() {
    if (mode == ColourMode::Temperature) {
      fillLookupTable(lut, colormap, ColorScale{}.nan_color);
      scalarBar->SetTitle("\xc2\xb0""C");
    } else {
      fillLookupTable(lut, Colormap::Turbo, ColorScale{}.nan_color);
      scalarBar->SetTitle("height m");
    }
    if (meshShown) {  // the bar tells the mesh's colour scale
      fillLookupTable(lut, colormap, ColorScale{}.nan_color);
      scalarBar->SetTitle("\xc2\xb0""C");
    }
    const auto r = rangeOverride ? *rangeOverride : range;
    lut->SetTableRange(meshShown ? meshRangeC.first : r.first, meshShown ? meshRangeC.second : r.second);
    if ((mode == ColourMode::Temperature || meshShown) && iso.active()) {  // the bar shows the isotherm too
      ColorScale s = cloudScale();
      if (meshShown) s.lo_k = meshRangeC.first + kZeroCelsiusK, s.hi_k = meshRangeC.second + kZeroCelsiusK;
      for (int i = 0; i < 256; ++i) {
        const Rgb8 c = s.map(s.lo_k + (s.hi_k - s.lo_k) * (i + 0.5) / 256.0);
        lut->SetTableValue(i, c.r / 255.0, c.g / 255.0, c.b / 255.0, 1.0);
      }
    }
    cloudMapper->SetScalarRange(r.first, r.second);
    scalarBar->SetVisibility((mode != ColourMode::None && points > 0) || meshShown);
    lodMapper->SetScalarRange(r.first, r.second);
    applyIsotherm();
  }

  // A poly data over a display cloud's arrays, without copying them.
  void wrap(vtkPolyData* pd, const DisplayCloudPtr& c) {
    const vtkIdType n = c ? vtkIdType(c->size()) : 0;
    if (std::size_t(n) + 1 > identity.size()) {
      const std::size_t old = identity.size();
      identity.resize(std::max<std::size_t>(std::size_t(n) + 1, 2 * old));
      for (std::size_t i = old; i < identity.size(); ++i) identity[i] = vtkIdType(i);
      // The old buffer moved: re-wrap the other poly data too.
      if (pd != cloud.GetPointer() && shown) wrapCells(cloud, vtkIdType(shown->size()));
      if (pd != lodCloud.GetPointer() && shownLod) wrapCells(lodCloud, vtkIdType(shownLod->size()));
    }
    vtkNew<vtkFloatArray> xyz;
    xyz->SetNumberOfComponents(3);
    if (n > 0) xyz->SetArray(const_cast<float*>(c->xyz.data()), 3 * n, 1);
    vtkNew<vtkPoints> pts;
    pts->SetData(xyz);
    vtkNew<vtkFloatArray> sc;
    sc->SetName(c && c->scalar == DisplayCloud::Scalar::Height ? "height_m" : "temperature_c");
    if (n > 0) sc->SetArray(const_cast<float*>(c->scalars.data()), n, 1);
    pd->SetPoints(pts);
    pd->GetPointData()->SetScalars(sc);
    wrapCells(pd, n);
    pd->Modified();
  }
  void wrapCells(vtkPolyData* pd, vtkIdType n) {
    vtkNew<vtkIdTypeArray> conn, offs;
    conn->SetArray(identity.data(), n, 1);
    offs->SetArray(identity.data(), n + 1, 1);
    vtkNew<vtkCellArray> cells;
    cells->SetData(offs, conn);
    pd->SetVerts(cells);
  }

  void setDisplay(DisplayCloudPtr full, DisplayCloudPtr lod, ColourMode m) {
    if (full && !lod && full->size() > this->lod()) lod = subsample(*full, this->lod());
    shown = full;
    shownLod = lod;
    wrap(cloud, full);
    wrap(lodCloud, lod);
    points = full ? full->source_points : 0;
    mode = full ? m : ColourMode::None;
    range = full ? full->range : std::pair<double, double>{0, 1};
    applyColours();
    updateLod();
    if (!cameraPlaced && full && full->size() > 0) {
      placeDefaultCamera();
      cameraPlaced = true;
    }
  }

  // A map (the first camera's frame: x right, y down, z forward) is seen obliquely from above with the
  // direction of travel up; a raw scan (LiDAR frame, z up) from above. Then zoomed to fit.
  void placeDefaultCamera() {
    if (mode == ColourMode::Temperature || meshShown) fitCamera(Eigen::Vector3d(0, 1.0, 0.55), Eigen::Vector3d(0, 0, 1));
    else fitCamera(Eigen::Vector3d(0, 0, -1), Eigen::Vector3d(0, 1, 0));
  }

  void updateLod() {
    const bool has = shown && shown->size() > 0;
    const bool lod = interacting && has && shownLod && shownLod->size() < shown->size();
    cloudActor->SetVisibility(has && !lod && !meshShown);
    lodActor->SetVisibility(has && lod && !meshShown);
    lodShown = has && lod;
    mesh->setMoving(interacting);
    applyEdl();
  }
  void onStartInteraction(vtkObject*, unsigned long, void*) {
    interacting = true;
    updateLod();
  }
  void onEndInteraction(vtkObject*, unsigned long, void*) {
    interacting = false;
    updateLod();
    // The still frame draws the full cloud again (asked on the GUI thread, whichever thread this is).
    QMetaObject::invokeMethod(q, [v = q] { v->render(); }, Qt::QueuedConnection);
  }

  // Layers changed since the last render become VTK data now; the clipping range must hold them too.
  void applyPending(PendingLines pend, bool follow_on, std::optional<SE3> rig_pose) {
    rFollow = follow_on;
    rRigPose = std::move(rig_pose);
    bool changed = false;
    LineLayer* layers[7] = {&trajectory, &groundTruth, &keyframes, &loops, &rig, &marks, &highlight};
    for (int i = 0; i < 7; ++i) {
      if (!pend[std::size_t(i)]) continue;
      changed = true;
      layers[i]->set(pend[std::size_t(i)]->first, pend[std::size_t(i)]->second);
    }
    if (changed && !rFollow) renderer->ResetCameraClippingRange();
    placeFollowCamera();
  }

  void placeFollowCamera() {
    if (!rFollow || !rRigPose) return;
    const SE3* rigPose = &*rRigPose;
    vtkCamera* cam = renderer->GetActiveCamera();
    // Behind and above the rig, looking along its optical axis (camera frame: z forward, y down).
    const Eigen::Vector3d c = rigPose->translation();
    const Eigen::Vector3d eye = *rigPose * Eigen::Vector3d(0, -1.5, -4.0);
    const Eigen::Vector3d focus = *rigPose * Eigen::Vector3d(0, 0, 3.0);
    const Eigen::Vector3d up = -(rigPose->rotation() * Eigen::Vector3d::UnitY());
    cam->SetPosition(eye.data());
    cam->SetFocalPoint(focus.data());
    cam->SetViewUp(up.data());
    (void)c;
    renderer->ResetCameraClippingRange();
  }
};

}  // namespace thermomap::gui

#include "thermomap/gui/map_view.h"

#include <QElapsedTimer>
#include <QTimer>
#include <QVBoxLayout>
#include <QVTKOpenGLNativeWidget.h>
#include <algorithm>
#include <cmath>
#include <cstring>

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkIdTypeArray.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkCommand.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkSmartPointer.h>
#include <vtkTextProperty.h>
#include <vtkImageData.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>

namespace thermomap::gui {

namespace {
constexpr double kFrustumDepthM = 0.4;

// Vertex cells 0..n-1 in one go (VTK 9 cell arrays take offsets + connectivity).
vtkSmartPointer<vtkCellArray> vertexCells(vtkIdType n) {
  auto conn = vtkSmartPointer<vtkIdTypeArray>::New();
  auto offs = vtkSmartPointer<vtkIdTypeArray>::New();
  conn->SetNumberOfValues(n);
  offs->SetNumberOfValues(n + 1);
  for (vtkIdType i = 0; i < n; ++i) {
    conn->SetValue(i, i);
    offs->SetValue(i, i);
  }
  offs->SetValue(n, n);
  auto cells = vtkSmartPointer<vtkCellArray>::New();
  cells->SetData(offs, conn);
  return cells;
}

std::pair<double, double> quantileRange(std::vector<float> v, double q_lo, double q_hi) {
  v.erase(std::remove_if(v.begin(), v.end(), [](float x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return {0, 1};
  auto at = [&v](double q) {
    auto k = std::size_t(q * double(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
    return double(v[k]);
  };
  double lo = at(q_lo), hi = at(q_hi);
  if (hi - lo < 1e-3) hi = lo + 1.0;
  return {lo, hi};
}

void fillLookupTable(vtkLookupTable* lut, Colormap cm, const Rgb8& nan) {
  const ColormapTable& t = colormapTable(cm);
  lut->SetNumberOfTableValues(256);
  for (int i = 0; i < 256; ++i) lut->SetTableValue(i, t[i].r / 255.0, t[i].g / 255.0, t[i].b / 255.0, 1.0);
  lut->SetNanColor(nan.r / 255.0, nan.g / 255.0, nan.b / 255.0, 1.0);
  lut->SetUseBelowRangeColor(false);
  lut->SetUseAboveRangeColor(false);
  lut->Build();
}

struct LineLayer {
  vtkNew<vtkPolyData> data;
  vtkNew<vtkPolyDataMapper> mapper;
  vtkNew<vtkActor> actor;
  std::size_t points = 0;

  void init(vtkRenderer* r, double red, double green, double blue, double width) {
    mapper->SetInputData(data);
    mapper->ScalarVisibilityOff();
    actor->SetMapper(mapper);
    actor->GetProperty()->SetColor(red, green, blue);
    actor->GetProperty()->SetLineWidth(float(width));
    actor->GetProperty()->LightingOff();
    actor->VisibilityOff();
    r->AddActor(actor);
  }
  // Segments given as consecutive point pairs, or a polyline when `strip`.
  void set(const std::vector<Eigen::Vector3d>& pts, bool strip) {
    vtkNew<vtkPoints> p;
    p->SetDataTypeToDouble();
    p->SetNumberOfPoints(vtkIdType(pts.size()));
    for (std::size_t i = 0; i < pts.size(); ++i) p->SetPoint(vtkIdType(i), pts[i].data());
    vtkNew<vtkCellArray> lines;
    if (strip && pts.size() >= 2) {
      lines->InsertNextCell(vtkIdType(pts.size()));
      for (std::size_t i = 0; i < pts.size(); ++i) lines->InsertCellPoint(vtkIdType(i));
    } else if (!strip) {
      for (std::size_t i = 0; i + 1 < pts.size(); i += 2) {
        const vtkIdType ids[2] = {vtkIdType(i), vtkIdType(i + 1)};
        lines->InsertNextCell(2, ids);
      }
    }
    data->SetPoints(p);
    data->SetLines(lines);
    data->Modified();
    points = pts.size();
    actor->SetVisibility(!pts.empty());
  }
};

// The 8 edges of a camera frustum (apex + image-plane rectangle at kFrustumDepthM) as point pairs.
void appendFrustum(const SE3& T_world_cam, double scale, std::vector<Eigen::Vector3d>& out) {
  const double z = kFrustumDepthM * scale, x = 0.5 * z, y = 0.4 * z;
  const Eigen::Vector3d c = T_world_cam.translation();
  const Eigen::Vector3d k[4] = {T_world_cam * Eigen::Vector3d(-x, -y, z), T_world_cam * Eigen::Vector3d(x, -y, z),
                                T_world_cam * Eigen::Vector3d(x, y, z), T_world_cam * Eigen::Vector3d(-x, y, z)};
  for (int i = 0; i < 4; ++i) {
    out.push_back(c);
    out.push_back(k[i]);
    out.push_back(k[i]);
    out.push_back(k[(i + 1) % 4]);
  }
}
}  // namespace

struct MapView::Impl {
  QVTKOpenGLNativeWidget* widget = nullptr;
  vtkNew<vtkGenericOpenGLRenderWindow> window;
  vtkNew<vtkRenderer> renderer;
  // Cloud / scan
  vtkNew<vtkPolyData> cloud;
  vtkNew<vtkPolyDataMapper> cloudMapper;
  vtkNew<vtkActor> cloudActor;
  // Level of detail: while the camera moves, a strided subsample replaces a cloud above the budget.
  vtkNew<vtkPolyData> lodCloud;
  vtkNew<vtkPolyDataMapper> lodMapper;
  vtkNew<vtkActor> lodActor;
  vtkNew<vtkInteractorStyleTrackballCamera> style;
  std::size_t lodBudget = 200000;
  bool interacting = false;
  bool warmedUp = false;
  vtkNew<vtkLookupTable> lut;
  vtkNew<vtkScalarBarActor> scalarBar;
  LineLayer trajectory, groundTruth, keyframes, loops, rig;
  std::shared_ptr<const ThermoCloud> thermo;
  ColourMode mode = ColourMode::None;
  Colormap colormap = Colormap::Iron;
  std::optional<std::pair<double, double>> fixedRangeK;
  std::pair<double, double> range{0, 1};
  std::size_t points = 0, keyframeCount = 0;
  std::optional<SE3> rigPose;
  bool follow = false;
  bool cameraPlaced = false;
  QTimer renderTimer;

  void applyColours() {
    if (mode == ColourMode::Temperature) {
      fillLookupTable(lut, colormap, ColorScale{}.nan_color);
      scalarBar->SetTitle("\xc2\xb0""C");
    } else {
      fillLookupTable(lut, Colormap::Turbo, ColorScale{}.nan_color);
      scalarBar->SetTitle("height m");
    }
    lut->SetTableRange(range.first, range.second);
    cloudMapper->SetScalarRange(range.first, range.second);
    scalarBar->SetVisibility(mode != ColourMode::None && points > 0);
    lodMapper->SetScalarRange(range.first, range.second);
  }

  void setPoints(const float* xyz, std::size_t n, std::vector<float> scalars, ColourMode m,
                 std::pair<double, double> r) {
    vtkNew<vtkPoints> pts;
    pts->SetDataTypeToFloat();
    pts->SetNumberOfPoints(vtkIdType(n));
    float* dst = static_cast<float*>(pts->GetVoidPointer(0));
    std::copy(xyz, xyz + 3 * n, dst);
    vtkNew<vtkFloatArray> s;
    s->SetName(m == ColourMode::Temperature ? "temperature_c" : "height_m");
    s->SetNumberOfValues(vtkIdType(n));
    std::copy(scalars.begin(), scalars.end(), s->GetPointer(0));
    cloud->SetPoints(pts);
    cloud->SetVerts(vertexCells(vtkIdType(n)));
    cloud->GetPointData()->SetScalars(s);
    cloud->Modified();
    // Subsample for interaction (every k-th point keeps the spatial spread of a LiDAR map).
    if (n > lodBudget) {
      const std::size_t k = (n + lodBudget - 1) / lodBudget, m = n / k;
      vtkNew<vtkPoints> lp;
      lp->SetDataTypeToFloat();
      lp->SetNumberOfPoints(vtkIdType(m));
      vtkNew<vtkFloatArray> ls;
      ls->SetNumberOfValues(vtkIdType(m));
      for (std::size_t i = 0; i < m; ++i) {
        lp->SetPoint(vtkIdType(i), xyz[3 * i * k], xyz[3 * i * k + 1], xyz[3 * i * k + 2]);
        ls->SetValue(vtkIdType(i), scalars[i * k]);
      }
      lodCloud->SetPoints(lp);
      lodCloud->SetVerts(vertexCells(vtkIdType(m)));
      lodCloud->GetPointData()->SetScalars(ls);
      lodCloud->Modified();
    }
    points = n;
    mode = m;
    range = r;
    applyColours();
    lodMapper->SetScalarRange(r.first, r.second);
    updateLod();
    if (!cameraPlaced && n > 0) {
      renderer->ResetCamera();
      cameraPlaced = true;
    }
  }

  void updateLod() {
    const bool lod = interacting && points > lodBudget;
    cloudActor->SetVisibility(points > 0 && !lod);
    lodActor->SetVisibility(points > 0 && lod);
  }
  void onStartInteraction(vtkObject*, unsigned long, void*) {
    interacting = true;
    updateLod();
  }
  void onEndInteraction(vtkObject*, unsigned long, void*) {
    interacting = false;
    updateLod();
    window->Render();
  }

  void placeFollowCamera() {
    if (!follow || !rigPose) return;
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

MapView::MapView(QWidget* parent) : QWidget(parent), d_(std::make_unique<Impl>()) {
  setObjectName("MapView");
  setMinimumWidth(320);
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  d_->widget = new QVTKOpenGLNativeWidget(this);
  d_->widget->setObjectName("MapViewVtk");
  d_->widget->setRenderWindow(d_->window);
  layout->addWidget(d_->widget);
  d_->window->AddRenderer(d_->renderer);
  d_->renderer->SetBackground(0.11, 0.12, 0.14);
  d_->renderer->SetBackground2(0.22, 0.24, 0.28);
  d_->renderer->GradientBackgroundOn();
  d_->window->GetInteractor()->SetInteractorStyle(d_->style);
  d_->style->AddObserver(vtkCommand::StartInteractionEvent, d_.get(), &Impl::onStartInteraction);
  d_->style->AddObserver(vtkCommand::EndInteractionEvent, d_.get(), &Impl::onEndInteraction);

  d_->cloudMapper->SetInputData(d_->cloud);
  d_->cloudMapper->SetLookupTable(d_->lut);
  d_->cloudMapper->SetColorModeToMapScalars();
  d_->cloudMapper->ScalarVisibilityOn();
  d_->cloudMapper->SetScalarModeToUsePointData();
  d_->cloudActor->SetMapper(d_->cloudMapper);
  d_->cloudActor->GetProperty()->SetPointSize(2.0f);
  d_->cloudActor->GetProperty()->LightingOff();
  d_->cloudActor->VisibilityOff();
  d_->renderer->AddActor(d_->cloudActor);
  d_->lodMapper->SetInputData(d_->lodCloud);
  d_->lodMapper->SetLookupTable(d_->lut);
  d_->lodMapper->SetColorModeToMapScalars();
  d_->lodMapper->ScalarVisibilityOn();
  d_->lodActor->SetMapper(d_->lodMapper);
  d_->lodActor->GetProperty()->SetPointSize(2.0f);
  d_->lodActor->GetProperty()->LightingOff();
  d_->lodActor->VisibilityOff();
  d_->renderer->AddActor(d_->lodActor);

  d_->scalarBar->SetLookupTable(d_->lut);
  d_->scalarBar->SetNumberOfLabels(5);
  d_->scalarBar->SetWidth(0.08);
  d_->scalarBar->SetHeight(0.6);
  d_->scalarBar->SetPosition(0.9, 0.2);
  d_->scalarBar->GetTitleTextProperty()->SetFontSize(14);
  d_->scalarBar->GetLabelTextProperty()->SetFontSize(12);
  d_->scalarBar->UnconstrainedFontSizeOn();
  d_->scalarBar->VisibilityOff();
  d_->renderer->AddViewProp(d_->scalarBar);

  d_->trajectory.init(d_->renderer, 1.0, 0.35, 0.2, 3.0);
  d_->groundTruth.init(d_->renderer, 0.3, 0.9, 0.4, 2.0);
  d_->keyframes.init(d_->renderer, 1.0, 0.85, 0.2, 1.0);
  d_->loops.init(d_->renderer, 0.9, 0.3, 0.9, 2.0);
  d_->rig.init(d_->renderer, 0.3, 0.85, 1.0, 2.5);

  d_->renderTimer.setSingleShot(true);
  d_->renderTimer.setInterval(30);
  connect(&d_->renderTimer, &QTimer::timeout, this, [this] {
    QElapsedTimer t;
    t.start();
    d_->window->Render();
    if (t.elapsed() > 100) qDebug("map view: render took %lld ms", t.elapsed());
  });
}

void MapView::showEvent(QShowEvent* e) {
  QWidget::showEvent(e);
  if (d_->warmedUp) return;
  d_->warmedUp = true;
  // Compile every shader the layers need (points with scalars, lines, scalar-bar text) once at start-up:
  // with software OpenGL a first compile takes hundreds of ms, which must not happen mid-run.
  QTimer::singleShot(0, this, [this] {
    if (d_->points > 0) return;  // real content arrived first
    const float xyz[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    d_->setPoints(xyz, 3, {0.f, 0.5f, 1.f}, ColourMode::Height, {0, 1});
    const std::vector<Eigen::Vector3d> seg = {Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX()};
    for (LineLayer* l : {&d_->trajectory, &d_->groundTruth, &d_->keyframes, &d_->loops, &d_->rig}) l->set(seg, true);
    d_->interacting = true;
    d_->lodActor->VisibilityOn();
    d_->window->Render();
    d_->interacting = false;
    clearAll();
    d_->window->Render();
  });
}

MapView::~MapView() = default;

void MapView::render() {
  if (!d_->renderTimer.isActive()) d_->renderTimer.start();
}

void MapView::showScan(const LidarScanPtr& scan, const std::optional<SE3>& T_world_lidar) {
  d_->thermo.reset();
  if (!scan) {
    d_->setPoints(nullptr, 0, {}, ColourMode::None, {0, 1});
    render();
    return;
  }
  const std::size_t n = scan->points.size();
  std::vector<float> xyz(3 * n), z(n);
  for (std::size_t i = 0; i < n; ++i) {
    const LidarPoint& p = scan->points[i];
    Eigen::Vector3d w(p.x, p.y, p.z);
    if (T_world_lidar) w = *T_world_lidar * w;
    xyz[3 * i] = float(w.x());
    xyz[3 * i + 1] = float(w.y());
    xyz[3 * i + 2] = float(w.z());
    z[i] = float(w.z());
  }
  const auto r = quantileRange(z, 0.02, 0.98);
  d_->setPoints(xyz.data(), n, std::move(z), ColourMode::Height, r);
  render();
}

void MapView::setCloud(std::shared_ptr<const ThermoCloud> cloud) {
  d_->thermo = cloud;
  if (!cloud || cloud->empty()) {
    d_->setPoints(nullptr, 0, {}, ColourMode::Temperature, {0, 1});
    render();
    return;
  }
  const std::size_t n = cloud->size();
  std::vector<float> c(n);
  for (std::size_t i = 0; i < n; ++i) c[i] = float(double(cloud->temp_k[i]) - kZeroCelsiusK);
  std::pair<double, double> r;
  if (d_->fixedRangeK)
    r = {d_->fixedRangeK->first - kZeroCelsiusK, d_->fixedRangeK->second - kZeroCelsiusK};
  else
    r = quantileRange(c, 0.02, 0.98);
  static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "packed xyz");
  d_->setPoints(cloud->xyz.front().data(), n, std::move(c), ColourMode::Temperature, r);
  render();
}

void MapView::setTrajectory(const std::vector<Eigen::Vector3d>& positions) {
  d_->trajectory.set(positions, true);
  render();
}

void MapView::setGroundTruth(const std::vector<Eigen::Vector3d>& positions) {
  d_->groundTruth.set(positions, true);
  render();
}

void MapView::setKeyframes(const std::vector<SE3>& poses) {
  std::vector<Eigen::Vector3d> segs;
  segs.reserve(poses.size() * 16);
  for (const SE3& T : poses) appendFrustum(T, 1.0, segs);
  d_->keyframes.set(segs, false);
  d_->keyframeCount = poses.size();
  render();
}

void MapView::setLoopEdges(const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& edges) {
  std::vector<Eigen::Vector3d> segs;
  for (const auto& [a, b] : edges) {
    segs.push_back(a);
    segs.push_back(b);
  }
  d_->loops.set(segs, false);
  render();
}

void MapView::setRigPose(const std::optional<SE3>& T_world_cam) {
  d_->rigPose = T_world_cam;
  std::vector<Eigen::Vector3d> segs;
  if (T_world_cam) appendFrustum(*T_world_cam, 2.0, segs);
  d_->rig.set(segs, false);
  d_->placeFollowCamera();
  render();
}

void MapView::clearAll() {
  d_->thermo.reset();
  d_->setPoints(nullptr, 0, {}, ColourMode::None, {0, 1});
  d_->trajectory.set({}, true);
  d_->groundTruth.set({}, true);
  d_->keyframes.set({}, false);
  d_->loops.set({}, false);
  d_->rig.set({}, false);
  d_->keyframeCount = 0;
  d_->rigPose.reset();
  d_->cameraPlaced = false;
  render();
}

void MapView::setColormap(Colormap cm) {
  d_->colormap = cm;
  d_->applyColours();
  render();
}

void MapView::setTemperatureRange(std::optional<std::pair<double, double>> lo_hi_k) {
  d_->fixedRangeK = lo_hi_k;
  if (d_->thermo) setCloud(d_->thermo);
}

void MapView::setPointSize(int px) {
  d_->cloudActor->GetProperty()->SetPointSize(float(std::clamp(px, 1, 10)));
  d_->lodActor->GetProperty()->SetPointSize(float(std::clamp(px, 1, 10)));
  render();
}

void MapView::setInteractivePointBudget(int points) { d_->lodBudget = std::size_t(std::max(1000, points)); }

bool MapView::lodActive() const { return d_->lodActor->GetVisibility() != 0; }

void MapView::simulateInteraction(bool moving) {
  d_->style->InvokeEvent(moving ? vtkCommand::StartInteractionEvent : vtkCommand::EndInteractionEvent);
}

std::size_t MapView::lodPointCount() const { return std::size_t(d_->lodCloud->GetNumberOfPoints()); }

MapView::ColourMode MapView::colourMode() const { return d_->mode; }
std::size_t MapView::pointCount() const { return d_->points; }
std::size_t MapView::trajectoryPointCount() const { return d_->trajectory.points; }
std::size_t MapView::keyframeCount() const { return d_->keyframeCount; }
std::pair<double, double> MapView::scalarRange() const { return d_->range; }
bool MapView::following() const { return d_->follow; }

void MapView::setFollow(bool on) {
  d_->follow = on;
  d_->placeFollowCamera();
  render();
}

void MapView::resetView() {
  d_->follow = false;
  d_->renderer->ResetCamera();
  render();
}

QImage MapView::grabImage() {
  // QOpenGLWidget::grabFramebuffer() cannot read VTK's own framebuffer; read the render window instead.
  d_->window->Render();
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(d_->window);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->Update();
  vtkImageData* img = grab->GetOutput();
  int dims[3];
  img->GetDimensions(dims);
  if (dims[0] <= 0 || dims[1] <= 0) return {};
  auto* px = static_cast<unsigned char*>(img->GetScalarPointer());
  QImage out(dims[0], dims[1], QImage::Format_RGB888);
  for (int y = 0; y < dims[1]; ++y)  // VTK images start at the bottom row
    std::memcpy(out.scanLine(dims[1] - 1 - y), px + std::size_t(y) * dims[0] * 3, std::size_t(dims[0]) * 3);
  return out;
}

}  // namespace thermomap::gui

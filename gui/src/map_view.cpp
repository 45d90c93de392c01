#include "thermomap/gui/map_view.h"

#include <QElapsedTimer>
#include <QMouseEvent>
#include <QOffscreenSurface>
#include <QOpenGLContext>
#include <QOpenGLFunctions>
#include <QPainter>
#include <QTimer>
#include <QVBoxLayout>
#include <QVTKOpenGLNativeWidget.h>
#include <QVTKOpenGLStereoWidget.h>
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <functional>
#include <future>
#include <mutex>
#include <string>
#include <thread>

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkGenericRenderWindowInteractor.h>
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
#include <vtkRenderWindow.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkSmartPointer.h>
#include <vtkTextProperty.h>
#include <vtkImageData.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>

#include "map_mesh_layer.h"
#include "map_view_parts.h"
#include "thermomap/mapping/texture_atlas.h"
#include "thermomap/gui/display_cloud.h"

#include "map_view_impl.h"

namespace thermomap::gui {


MapView::MapView(QWidget* parent) : QWidget(parent), d_(std::make_unique<Impl>()) {
  setObjectName("MapView");
  d_->softwareGl = detectSoftwareGl();
  setMinimumWidth(320);
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  d_->q = this;
  // By default VTK renders off screen on a thread of its own and the GUI thread only paints the image: with
  // software OpenGL (llvmpipe under Xvfb) a render costs 10-40 ms, 50-140 ms when another process loads the
  // cores, and on the GUI thread that was the longest event-loop stall left (docs/gui.md, bench_gui_stall).
  // THERMOMAP_MAP_WIDGET=stereo: VTK's render window in its own native GL window (QVTKOpenGLStereoWidget, a
  // window container) on the GUI thread; =native: QVTKOpenGLNativeWidget, a QOpenGLWidget, whose presence
  // makes Qt compose the *whole* top-level window through OpenGL on every repaint of any widget.
  const QString backend = qEnvironmentVariable("THERMOMAP_MAP_WIDGET");
  if (backend == QLatin1String("native")) {
    d_->backend = Impl::Backend::Native;
    auto gw = vtkSmartPointer<vtkGenericOpenGLRenderWindow>::New();
    auto* w = new QVTKOpenGLNativeWidget(this);
    w->setRenderWindow(gw);
    d_->window = gw;
    d_->widget = w;
  } else if (backend == QLatin1String("stereo")) {
    d_->backend = Impl::Backend::Stereo;
    auto gw = vtkSmartPointer<vtkGenericOpenGLRenderWindow>::New();
    auto* w = new QVTKOpenGLStereoWidget(this);
    w->setRenderWindow(gw);
    d_->window = gw;
    d_->widget = w;
  } else {
    d_->backend = Impl::Backend::Threaded;
    d_->window = vtkSmartPointer<vtkRenderWindow>::New();  // X11 GLX, its own display connection
    d_->window->SetOffScreenRendering(1);
    d_->window->SetSize(400, 300);
    d_->iren = vtkSmartPointer<vtkGenericRenderWindowInteractor>::New();
    d_->iren->SetRenderWindow(d_->window);
    d_->iren->EnableRenderOff();  // the interaction job renders once after each event and publishes the image
    d_->canvas = new MapCanvas(this);
    d_->canvas->setMouseTracking(true);  // the temperature under the cursor on the mesh (hover)
    d_->widget = d_->canvas;
  }
  d_->widget->setObjectName("MapViewVtk");
  layout->addWidget(d_->widget);
  d_->window->AddRenderer(d_->renderer);
  // No multisampling: with software OpenGL (Mesa llvmpipe under Xvfb) 8x MSAA multiplies the fill and
  // resolve cost of every render; points and thin lines do not need it.
  d_->window->SetMultiSamples(0);
  d_->renderer->SetBackground(0.11, 0.12, 0.14);
  d_->renderer->SetBackground2(0.22, 0.24, 0.28);
  d_->renderer->GradientBackgroundOn();
  if (d_->iren) d_->iren->SetInteractorStyle(d_->style);
  else d_->window->GetInteractor()->SetInteractorStyle(d_->style);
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
  d_->mesh = std::make_unique<MapMeshLayer>(d_->renderer);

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
  d_->marks.init(d_->renderer, 1.0, 1.0, 1.0, 3.0);
  d_->highlight.init(d_->renderer, 0.1, 1.0, 0.35, 3.5);
  initInspection();

  d_->renderTimer.setObjectName("MapViewRenderTimer");
  d_->renderTimer.setSingleShot(true);
  connect(&d_->renderTimer, &QTimer::timeout, this, &MapView::renderNow);
  if (d_->backend == Impl::Backend::Threaded) {
    // From here on every VTK object is touched on the render thread only.
    d_->thread = std::make_unique<RenderThread>();
    d_->exec([d = d_.get()] { d->iren->Initialize(); });
    d_->canvas->resized = [this] {
      d_->dirty = true;
      render();
    };
    d_->canvas->input = [this](QEvent* e) { forwardInput(e); };
  }
}

void MapView::forwardInput(QEvent* e) {
  if (inspectInput(e)) return;
  MouseInput in;
  in.type = e->type();
  if (auto* m = dynamic_cast<QMouseEvent*>(e)) {
    in.x = m->pos().x(), in.y = m->pos().y();
    in.button = m->button();
    in.ctrl = m->modifiers() & Qt::ControlModifier;
    in.shift = m->modifiers() & Qt::ShiftModifier;
  } else if (auto* w = dynamic_cast<QWheelEvent*>(e)) {
    in.x = int(w->position().x()), in.y = int(w->position().y());
    in.wheel = w->angleDelta().y();
  } else {
    return;
  }
  const int cw = d_->canvas->width(), ch = d_->canvas->height();
  Impl* d = d_.get();
  auto deliver = [d, cw, ch](const MouseInput& ev) {
    d->fitSize(cw, ch);
    d->iren->SetEventInformationFlipY(ev.x, ev.y, ev.ctrl, ev.shift);
    switch (ev.type) {
      case QEvent::MouseButtonPress:
        if (ev.button == Qt::LeftButton) d->iren->LeftButtonPressEvent();
        else if (ev.button == Qt::MiddleButton) d->iren->MiddleButtonPressEvent();
        else if (ev.button == Qt::RightButton) d->iren->RightButtonPressEvent();
        break;
      case QEvent::MouseButtonRelease:
        if (ev.button == Qt::LeftButton) d->iren->LeftButtonReleaseEvent();
        else if (ev.button == Qt::MiddleButton) d->iren->MiddleButtonReleaseEvent();
        else if (ev.button == Qt::RightButton) d->iren->RightButtonReleaseEvent();
        break;
      case QEvent::MouseMove: d->iren->MouseMoveEvent(); break;
      case QEvent::Wheel:
        if (ev.wheel > 0) d->iren->MouseWheelForwardEvent();
        else if (ev.wheel < 0) d->iren->MouseWheelBackwardEvent();
        break;
      default: return;
    }
    QElapsedTimer t;
    t.start();
    d->window->Render();
    d->publishCamera();
    QImage img = d->readImage();
    const double ms = double(t.nsecsElapsed()) * 1e-6;
    QMetaObject::invokeMethod(d->q, [v = d->q, img = std::move(img), ms] { v->onRendered(img, ms, false); },
                              Qt::QueuedConnection);
  };
  if (in.type != QEvent::MouseMove) {
    d_->thread->post([deliver, in] { deliver(in); });
    return;
  }
  // Moves are coalesced: the render thread takes the newest one when it gets to it.
  std::lock_guard<std::mutex> lock(d_->moveMutex);
  d_->lastMove = in;
  if (d_->moveQueued) return;
  d_->moveQueued = true;
  d_->thread->post([d, deliver] {
    MouseInput ev;
    {
      std::lock_guard<std::mutex> lock(d->moveMutex);
      ev = d->lastMove;
      d->moveQueued = false;
    }
    deliver(ev);
  });
}

void MapView::onRendered(const QImage& image, double ms, bool requested) {
  d_->lastRenderMs = ms;
  d_->maxRenderMs = std::max(d_->maxRenderMs, ms);
  if (!image.isNull()) {
    d_->canvas->image = image;
    d_->canvas->update();
  }
  if (!requested) return;
  d_->inFlight = false;
  if (d_->dirty) render();  // changed while it was drawn
}

void MapView::renderNow() {
  // Hidden (or minimised): nothing is drawn; the pending state is drawn when the view shows again.
  if (!isVisible() || !d_->widget->isVisible()) return;
  if (!d_->dirty) return;
  if (d_->inFlight) return;  // threaded: drawn again when the image in flight arrives
  d_->dirty = false;
  d_->sinceRender.start();
  ++d_->renders;
  PendingLines pend = d_->takePending();
  if (!d_->thread) {
    QElapsedTimer t;
    t.start();
    d_->applyPending(std::move(pend), d_->follow, d_->rigPose);
    d_->window->Render();
    d_->publishCamera();
    d_->lastRenderMs = double(t.nsecsElapsed()) * 1e-6;
    d_->maxRenderMs = std::max(d_->maxRenderMs, d_->lastRenderMs);
    return;
  }
  d_->inFlight = true;
  Impl* d = d_.get();
  const int w = d_->canvas->width(), h = d_->canvas->height();
  d_->thread->post([d, pend = std::move(pend), follow = d_->follow, rig = d_->rigPose, w, h]() mutable {
    QElapsedTimer t;
    t.start();
    d->fitSize(w, h);
    d->applyPending(std::move(pend), follow, std::move(rig));
    d->window->Render();
    d->publishCamera();
    QImage img = d->readImage();
    const double ms = double(t.nsecsElapsed()) * 1e-6;
    QMetaObject::invokeMethod(d->q, [v = d->q, img = std::move(img), ms] { v->onRendered(img, ms, true); },
                              Qt::QueuedConnection);
  });
}

void MapView::showEvent(QShowEvent* e) {
  QWidget::showEvent(e);
  if (d_->dirty) render();
  if (d_->warmedUp) return;
  d_->warmedUp = true;
  // Compile every shader the layers need (points with scalars, lines, scalar-bar text) once at start-up:
  // with software OpenGL a first compile takes hundreds of ms, which must not happen mid-run.
  QTimer::singleShot(0, this, [this] {
    if (d_->qDisplayed > 0) return;  // real content arrived first
    const int w = d_->widget->width(), h = d_->widget->height();
    d_->exec([d = d_.get(), w, h] {
      if (d->thread) d->fitSize(w, h);
      auto warm = std::make_shared<DisplayCloud>();
      warm->scalar = DisplayCloud::Scalar::Height;
      warm->xyz = {0, 0, 0, 1, 0, 0, 0, 1, 0};
      warm->scalars = {0.f, 0.5f, 1.f};
      warm->source_points = 3;
      d->setDisplay(warm, warm, ColourMode::Height);
      const std::vector<Eigen::Vector3d> seg = {Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX()};
      for (LineLayer* l : {&d->trajectory, &d->groundTruth, &d->keyframes, &d->loops, &d->rig, &d->highlight}) l->set(seg, true);
      d->interacting = true;
      d->lodActor->VisibilityOn();
      d->window->Render();
      d->interacting = false;
    });
    clearAll();
    d_->dirty = true;
    renderNow();
  });
}

MapView::~MapView() {
  if (d_->thread) {
    // The GL context is released on the thread that used it; then the thread ends.
    d_->thread->sync([d = d_.get()] {
      d->iren->SetRenderWindow(nullptr);
      d->window->Finalize();
    });
    d_->thread.reset();
  }
}

void MapView::render() {
  d_->dirty = true;
  // While a run streams, the map is drawn a few times a second (each software-GL render costs tens of ms).
  if (d_->renderTimer.isActive()) return;  // (setInterval() would restart it: it would never fire)
  // While streaming, a render every kStreamRenderIntervalMs at most, in its own event: a software-GL
  // render and the window composition that follows each cost tens of ms; one event must not do both.
  qint64 wait = 30;
  if (d_->streaming)
    wait = d_->sinceRender.isValid() ? std::max<qint64>(30, kStreamRenderIntervalMs - d_->sinceRender.elapsed())
                                     : kStreamRenderIntervalMs;
  d_->renderTimer.start(int(wait));
}


void MapView::setStreaming(bool on) {
  d_->streaming = on;
  if (!on && d_->dirty) render();
}

bool MapView::streaming() const { return d_->streaming; }

void MapView::showScan(const LidarScanPtr& scan, const std::optional<SE3>& T_world_lidar) {
  d_->thermo.reset();
  if (!scan) {
    d_->show(nullptr, nullptr, ColourMode::None);
    render();
    return;
  }
  const SE3* T = T_world_lidar ? &*T_world_lidar : nullptr;
  d_->show(makeDisplayScan(*scan, T, pointBudgets().still), nullptr, ColourMode::Height);
  render();
}

void MapView::setCloud(std::shared_ptr<const ThermoCloud> cloud) {
  d_->thermo = cloud;
  if (!cloud || cloud->empty()) {
    d_->show(nullptr, nullptr, ColourMode::Temperature);
    render();
    return;
  }
  setDisplayCloud(makeDisplayCloud(*cloud, pointBudgets().still, d_->fixedRangeK));
  d_->thermo = cloud;
}

void MapView::setDisplayCloud(DisplayCloudPtr cloud, DisplayCloudPtr lod) {
  d_->thermo.reset();
  const ColourMode m = !cloud ? ColourMode::None
                              : cloud->scalar == DisplayCloud::Scalar::Height ? ColourMode::Height
                                                                              : ColourMode::Temperature;
  d_->show(std::move(cloud), std::move(lod), m);
  render();
}

void MapView::setTrajectory(const std::vector<Eigen::Vector3d>& positions) {
  d_->qTrajectory = positions;
  d_->trajectory.defer(positions, true);
  render();
}

void MapView::setGroundTruth(const std::vector<Eigen::Vector3d>& positions) {
  d_->groundTruth.defer(positions, true);
  render();
}

void MapView::setKeyframes(const std::vector<SE3>& poses) {
  std::vector<Eigen::Vector3d> segs;
  segs.reserve(poses.size() * 16);
  for (const SE3& T : poses) appendFrustum(T, 1.0, segs);
  d_->keyframes.defer(std::move(segs), false);
  d_->keyframeCount = poses.size();
  render();
}

void MapView::setLoopEdges(const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& edges) {
  std::vector<Eigen::Vector3d> segs;
  for (const auto& [a, b] : edges) {
    segs.push_back(a);
    segs.push_back(b);
  }
  d_->loopEdgeCount = edges.size();
  d_->loops.defer(std::move(segs), false);
  render();
}

void MapView::setRigPose(const std::optional<SE3>& T_world_cam) {
  d_->rigPose = T_world_cam;
  std::vector<Eigen::Vector3d> segs;
  if (T_world_cam) appendFrustum(*T_world_cam, 2.0, segs);
  d_->rig.defer(std::move(segs), false);
  render();
}

void MapView::setTexturedMesh(std::shared_ptr<const TexturedMesh> mesh) {
  d_->meshData = mesh;
  d_->qMeshTriangles = mesh ? mesh->triangles.size() : 0;
  const ColorScale scale = mesh ? d_->meshScale() : ColorScale{};
  d_->exec([d = d_.get(), mesh, scale] {
    d->mesh->set(mesh, scale);
    d->rMesh = mesh;
    d->meshShown = d->mesh->shown();
    d->meshRangeC = {scale.lo_k - kZeroCelsiusK, scale.hi_k - kZeroCelsiusK};
    d->applyColours();
    d->updateLod();
    if (d->meshShown && !d->cameraPlaced) {
      d->placeDefaultCamera();
      d->cameraPlaced = true;
    }
    d->renderer->ResetCameraClippingRange();
  });
  render();
}

std::size_t MapView::meshTriangleCount() const { return d_->qMeshTriangles; }

void MapView::clearAll() {
  if (d_->meshData) setTexturedMesh(nullptr);
  d_->thermo.reset();
  d_->show(nullptr, nullptr, ColourMode::None);
  d_->trajectory.defer({}, true);
  d_->groundTruth.defer({}, true);
  d_->keyframes.defer({}, false);
  d_->loops.defer({}, false);
  d_->rig.defer({}, false);
  d_->highlight.defer({}, false);
  d_->highlightSegments = 0;
  d_->keyframeCount = 0;
  d_->loopEdgeCount = 0;
  d_->qTrajectory.clear();
  d_->pickSource.reset();
  clearPicks();
  if (d_->qSection) setSection(std::nullopt);
  d_->rigPose.reset();
  d_->exec([d = d_.get()] { d->cameraPlaced = false; });
  render();
}

void MapView::setColormap(Colormap cm) {
  d_->guiColormap = cm;
  std::optional<ColorScale> mesh_scale;
  if (d_->meshData) mesh_scale = d_->meshScale();
  d_->exec([d = d_.get(), cm, mesh_scale] {
    d->colormap = cm;
    d->applyColours();
    if (mesh_scale) d->mesh->recolour(*mesh_scale);
  });
  render();
}

void MapView::setTemperatureRange(std::optional<std::pair<double, double>> lo_hi_k) {
  d_->fixedRangeK = lo_hi_k;
  if (d_->thermo) setCloud(d_->thermo);
  if (d_->meshData) setTexturedMesh(d_->meshData);
}

void MapView::setPointSize(int px) {
  d_->exec([d = d_.get(), px] {
    d->cloudActor->GetProperty()->SetPointSize(float(std::clamp(px, 1, 10)));
    d->lodActor->GetProperty()->SetPointSize(float(std::clamp(px, 1, 10)));
  });
  render();
}

void MapView::setInteractivePointBudget(int points) { d_->lodBudget = std::size_t(std::max(1000, points)); }
bool MapView::softwareOpenGL() const { return d_->softwareGl; }

bool MapView::lodActive() const { return d_->lodShown; }

void MapView::simulateInteraction(bool moving) {
  auto job = [d = d_.get(), moving] {
    d->style->InvokeEvent(moving ? vtkCommand::StartInteractionEvent : vtkCommand::EndInteractionEvent);
  };
  if (d_->thread) d_->thread->sync(job);
  else job();
}

std::size_t MapView::lodPointCount() const { return d_->qLodPoints; }

double MapView::renderImmediately() {
  if (!d_->thread) {
    d_->dirty = true;
    renderNow();
    return d_->lastRenderMs;
  }
  // Threaded: one render job, waited for (benchmarks); the image is shown as any other.
  ++d_->renders;
  d_->dirty = false;
  PendingLines pend = d_->takePending();
  const int w = d_->canvas->width(), h = d_->canvas->height();
  QImage img;
  double ms = 0;
  d_->thread->sync([&, d = d_.get()] {
    QElapsedTimer t;
    t.start();
    d->fitSize(w, h);
    d->applyPending(std::move(pend), d_->follow, d_->rigPose);
    d->window->Render();
    d->publishCamera();
    img = d->readImage();
    ms = double(t.nsecsElapsed()) * 1e-6;
  });
  onRendered(img, ms, false);
  return ms;
}

std::size_t MapView::displayedPointCount() const { return d_->qDisplayed; }
std::size_t MapView::loopEdgeCount() const { return d_->loopEdgeCount; }
std::uint64_t MapView::renderCount() const { return d_->renders; }
double MapView::maxRenderMs() const { return d_->maxRenderMs; }

MapView::ColourMode MapView::colourMode() const { return d_->qMode; }
std::size_t MapView::pointCount() const { return d_->qPoints; }
std::size_t MapView::trajectoryPointCount() const { return d_->trajectory.points; }
std::size_t MapView::keyframeCount() const { return d_->keyframeCount; }
std::pair<double, double> MapView::scalarRange() const { return d_->qSectionRangeC ? *d_->qSectionRangeC : d_->qRange; }
bool MapView::following() const { return d_->follow; }

void MapView::setFollow(bool on) {
  d_->follow = on;
  render();
}

void MapView::resetView() {
  d_->follow = false;
  d_->exec([d = d_.get()] { d->placeDefaultCamera(); });
  render();
}

QImage MapView::grabImage() {
  // QOpenGLWidget::grabFramebuffer() cannot read VTK's own framebuffer; read the render window instead.
  PendingLines pend = d_->takePending();
  QImage img;
  const int w = d_->widget->width(), h = d_->widget->height();
  auto job = [&, d = d_.get()] {
    if (d->thread) d->fitSize(w, h);
    d->applyPending(std::move(pend), d_->follow, d_->rigPose);
    d->window->Render();
    d->publishCamera();
    img = d->readImage();
  };
  if (d_->thread) d_->thread->sync(job);  // screenshots and tests wait for it
  else job();
  return img;
}

}  // namespace thermomap::gui

// The map view's inspection side: camera presets and fit, fly mode, eye-dome lighting, picking and the
// two-point measure, isotherm colouring of the cloud, section boxes (docs/gui.md "Inspecting the map").
#include <QFutureWatcher>
#include <QKeyEvent>
#include <QtConcurrent/QtConcurrentRun>
#include <QMouseEvent>
#include <cmath>

#include <vtkEDLShading.h>
#include <vtkOpenGLRenderer.h>
#include <vtkPlane.h>
#include <vtkRenderStepsPass.h>

#include "map_view_impl.h"

namespace thermomap::gui {
namespace mapview {
vtkStandardNewMacro(MapStyle);
}

namespace {
constexpr int kClickSlopPx = 3;     // a press and release closer than this is a click, not a drag
constexpr double kPickTolPx = 4.0;  // cloud points within this many pixels of the ray are candidates
constexpr int kHoverMs = 60;

std::size_t countIsotherm(const DisplayCloud& c, const Isotherm& iso) {
  std::size_t n = 0;
  for (float t : c.scalars)
    if (std::isfinite(t) && iso.contains(double(t) + kZeroCelsiusK)) ++n;
  return n;
}
}  // namespace

// ---- render side -------------------------------------------------------------------------------------------

void MapView::Impl::applyIsotherm() {
  const bool on = iso.active() && mode == ColourMode::Temperature;
  auto colour = [&](vtkPolyData* pd, vtkPolyDataMapper* mapper, const DisplayCloudPtr& c) {
    pd->GetPointData()->RemoveArray("iso_rgb");
    if (!on || !c || c->size() == 0) {
      mapper->SetScalarModeToUsePointData();
      mapper->SetColorModeToMapScalars();
      return;
    }
    const ColorScale s = cloudScale();
    const std::size_t n = c->size();
    std::vector<float> k(n);
    for (std::size_t i = 0; i < n; ++i) k[i] = c->scalars[i] + float(kZeroCelsiusK);
    vtkNew<vtkUnsignedCharArray> rgb;
    rgb->SetName("iso_rgb");
    rgb->SetNumberOfComponents(3);
    rgb->SetNumberOfTuples(vtkIdType(n));
    s.map(k.data(), n, reinterpret_cast<Rgb8*>(rgb->GetPointer(0)));
    pd->GetPointData()->AddArray(rgb);
    mapper->SetScalarModeToUsePointFieldData();
    mapper->SelectColorArray("iso_rgb");
    mapper->SetColorModeToDirectScalars();
  };
  colour(cloud, cloudMapper, shown);
  colour(lodCloud, lodMapper, shownLod);
  const std::size_t drawn = on && shown ? countIsotherm(*shown, iso) : 0;
  isoPoints = drawn;
}

void MapView::Impl::applySection() {
  clipPlanes->RemoveAllItems();
  if (section) {
    for (int k = 0; k < 3; ++k)
      for (int side : {-1, 1}) {
        const Eigen::Vector3d a = section->axes.col(k);
        const Eigen::Vector3d o = section->centre + double(side) * section->half[k] * a;
        const Eigen::Vector3d n = -double(side) * a;  // towards the centre: the kept side
        vtkNew<vtkPlane> plane;
        plane->SetOrigin(o.data());
        plane->SetNormal(n.data());
        clipPlanes->AddItem(plane);
      }
  }
  vtkPlaneCollection* planes = section ? clipPlanes.GetPointer() : nullptr;
  cloudMapper->SetClippingPlanes(planes);
  lodMapper->SetClippingPlanes(planes);
  mesh->setClippingPlanes(planes);
}

Eigen::AlignedBox3d MapView::Impl::contentBounds() const {
  Eigen::AlignedBox3d box;
  if (shown && shown->size() > 0) box.extend(robustBounds(shown->xyz.data(), shown->size()));
  if (rMesh && !rMesh->vertices.empty()) box.extend(robustBounds(rMesh->vertices[0].data(), rMesh->vertices.size()));
  if (trajectory.data->GetNumberOfPoints() > 0 && trajectory.actor->GetVisibility()) {
    double b[6];
    trajectory.data->GetBounds(b);
    box.extend(Eigen::Vector3d(b[0], b[2], b[4]));
    box.extend(Eigen::Vector3d(b[1], b[3], b[5]));
  }
  if (section && !box.isEmpty()) {  // a section frames what it leaves
    Eigen::AlignedBox3d s;
    for (int i = 0; i < 8; ++i) {
      Eigen::Vector3d c = section->centre;
      for (int k = 0; k < 3; ++k) c += ((i >> k) & 1 ? 1.0 : -1.0) * section->half[k] * section->axes.col(k);
      s.extend(c);
    }
    box = box.intersection(s);
  }
  return box;
}

void MapView::Impl::fitCamera(const Eigen::Vector3d& dir_in, const Eigen::Vector3d& up_in) {
  vtkCamera* cam = renderer->GetActiveCamera();
  const Eigen::AlignedBox3d box = contentBounds();
  const Eigen::Vector3d f = dir_in.normalized();
  Eigen::Vector3d up = up_in - up_in.dot(f) * f;
  if (up.norm() < 1e-6) up = std::abs(f.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitY();
  up.normalize();
  if (box.isEmpty() || !box.sizes().allFinite()) {
    cam->SetFocalPoint(0, 0, 0);
    const Eigen::Vector3d eye = -f;
    cam->SetPosition(eye.data());
    cam->SetViewUp(up.data());
    renderer->ResetCamera();
    return;
  }
  const Eigen::Vector3d r = f.cross(up).normalized();
  const Eigen::Vector3d c = box.center();
  const int* sz = window->GetSize();
  const double aspect = double(std::max(1, sz[0])) / double(std::max(1, sz[1]));
  const double angle = 30.0;
  const double tv = std::tan(0.5 * angle * 3.14159265358979 / 180.0) * 0.96, th = tv * aspect;  // 4 % margin
  double d = 0.5;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d o = box.corner(Eigen::AlignedBox3d::CornerType(i)) - c;
    d = std::max({d, std::abs(o.dot(r)) / th - o.dot(f), std::abs(o.dot(up)) / tv - o.dot(f)});
  }
  const Eigen::Vector3d eye = c - d * f;
  cam->SetViewAngle(angle);
  cam->SetFocalPoint(c.data());
  cam->SetPosition(eye.data());
  cam->SetViewUp(up.data());
  style->stepM = std::max(0.05, box.sizes().norm() / 60.0);
  qStep = style->stepM;
  renderer->ResetCameraClippingRange();
}

// ---- GUI side ----------------------------------------------------------------------------------------------

void MapView::setCameraPreset(CameraPreset p) {
  if (p == CameraPreset::FollowRig) {
    setFollow(true);
    return;
  }
  d_->follow = false;
  d_->exec([d = d_.get(), p] {
    const Eigen::Vector3d u = d->upAxis();
    const Eigen::Vector3d fwd = d->mode == ColourMode::Height ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitZ();
    vtkCamera* cam = d->renderer->GetActiveCamera();
    Eigen::Vector3d dir, up;
    switch (p) {
      case CameraPreset::Top: dir = -u, up = fwd; break;
      case CameraPreset::Front: dir = fwd, up = u; break;
      case CameraPreset::Side: dir = u.cross(fwd), up = u; break;
      default:
        cam->GetDirectionOfProjection(dir.data());
        cam->GetViewUp(up.data());
    }
    d->fitCamera(dir, up);
  });
  render();
}

void MapView::setCameraPose(const Eigen::Vector3d& eye, const Eigen::Vector3d& focal, const Eigen::Vector3d& up) {
  d_->follow = false;
  d_->exec([d = d_.get(), eye, focal, up] { d->placeCamera(eye, focal, up); });
  render();
}

CameraSnapshot MapView::camera() const {
  std::lock_guard<std::mutex> lock(d_->cameraMutex);
  return d_->qCamera;
}

std::optional<QPointF> MapView::projectToWidget(const Eigen::Vector3d& p) const {
  const CameraSnapshot c = camera();
  if (!c.valid()) return std::nullopt;
  const auto px = c.project(p);
  if (!px) return std::nullopt;
  // The render window may lag a resize: scale to the widget.
  const double sx = double(d_->widget->width()) / c.width, sy = double(d_->widget->height()) / c.height;
  return QPointF(px->x() * sx, px->y() * sy);
}

void MapView::setFlyMode(bool on) {
  d_->exec([d = d_.get(), on] { d->style->fly = on; });
  d_->qFly = on;
}
bool MapView::flyMode() const { return d_->qFly; }

void MapView::flyStep(double forward_m, double right_m, double up_m) {
  d_->follow = false;
  d_->exec([d = d_.get(), forward_m, right_m, up_m] {
    d->style->SetCurrentRenderer(d->renderer);
    d->style->walk(forward_m, right_m, up_m);
  });
  render();
}

void MapView::Impl::applyEdl() {
  auto* gl = vtkOpenGLRenderer::SafeDownCast(renderer);
  if (!gl) return;
  // Software OpenGL shades a full-window EDL pass at ~5 fps (bench_gui_map3d): while the camera moves the
  // plain points are drawn, as the level of detail does.
  vtkRenderPass* want = edl && !interacting ? edlPass.GetPointer() : nullptr;
  if (gl->GetPass() != want) gl->SetPass(want);
}

void MapView::setEyeDomeLighting(bool on) {
  d_->qEdl = on;
  d_->exec([d = d_.get(), on] {
    d->edl = on;
    if (on && !d->edlPass) {
      vtkNew<vtkRenderStepsPass> basic;
      auto edl = vtkSmartPointer<vtkEDLShading>::New();
      edl->SetDelegatePass(basic);
      d->edlPass = edl;
    }
    d->applyEdl();
  });
  render();
}
bool MapView::eyeDomeLighting() const { return d_->qEdl; }

void MapView::setPickCloud(std::shared_ptr<const ThermoCloud> cloud) { d_->pickSource = std::move(cloud); }

namespace {
PickResult pickIn(const PickScene& s, const QPoint& pos, bool mesh_only) {
  PickResult r;
  if (!s.cam.valid()) return r;
  const double sx = double(s.cam.width) / std::max(1, s.widget_w), sy = double(s.cam.height) / std::max(1, s.widget_h);
  Eigen::Vector3d o, dir;
  s.cam.rayThrough(pos.x() * sx, pos.y() * sy, o, dir);
  const SectionBox* sec = s.section ? &*s.section : nullptr;
  const double tol = kPickTolPx * s.cam.radiansPerPixel();
  if (s.mesh) {
    r = pickMesh(*s.mesh, o, dir, sec);
  } else if (!mesh_only) {
    // A LiDAR cloud has gaps of several pixels between its rings up close: the tolerance widens until a point is
    // found (the nearest surface then, not one far behind it through a gap).
    for (double widen : {1.0, 3.0, 8.0}) {
      if (s.cloud && !s.cloud->empty()) {
        r = pickCloud(*s.cloud, o, dir, widen * tol, sec);
      } else if (s.shown && s.shown->size() > 0) {
        r = pickPoints(s.shown->xyz.data(), nullptr, nullptr, s.shown->size(), o, dir, widen * tol, sec);
        if (r.hit && s.shown->scalar == DisplayCloud::Scalar::Temperature)
          r.temp_k = double(s.shown->scalars[r.index]) + kZeroCelsiusK;
      }
      if (r.hit) break;
    }
  }
  if (!r.hit) return r;
  if (r.on_mesh && s.cloud && !s.cloud->empty()) {  // views: the nearest map point's, within 10 cm
    const Eigen::Vector3f p = r.xyz.cast<float>();
    float best = 0.1f * 0.1f;
    for (std::size_t i = 0; i < s.cloud->size(); ++i) {
      const float d2 = (s.cloud->xyz[i] - p).squaredNorm();
      if (d2 < best) best = d2, r.views = s.cloud->views[i];
    }
  }
  if (s.path) r.path_distance_m = distanceToPath(*s.path, r.xyz);
  return r;
}
}  // namespace

PickScene MapView::Impl::pickScene(const CameraSnapshot& cam) const {
  PickScene s;
  s.cam = cam;
  s.widget_w = widget->width(), s.widget_h = widget->height();
  s.mesh = meshData;
  s.cloud = pickSource;
  s.shown = qShown;
  s.section = qSection;
  s.path = std::make_shared<const std::vector<Eigen::Vector3d>>(qTrajectory);
  return s;
}

PickResult MapView::pickAt(const QPoint& pos, bool mesh_only) const { return pickIn(d_->pickScene(camera()), pos, mesh_only); }

// The hover readout: a pick on a worker (a pass over a large mesh costs up to ~20 ms), one in flight, the
// newest position taken when it ends; the result is dropped when the mesh changed meanwhile.
void MapView::hoverPick() {
  if (d_->hoverBusy || !d_->meshData) return;
  d_->hoverBusy = true;
  PickScene s = d_->pickScene(camera());
  auto* watcher = new QFutureWatcher<PickResult>(this);
  const QPoint pos = d_->hoverPos;
  connect(watcher, &QFutureWatcher<PickResult>::finished, this, [this, watcher, mesh = s.mesh, pos] {
    watcher->deleteLater();
    d_->hoverBusy = false;
    if (mesh == d_->meshData) emit hovered(watcher->result());
    if (d_->hoverPos != pos && !d_->hoverTimer.isActive()) d_->hoverTimer.start(kHoverMs);  // moved meanwhile
  });
  watcher->setFuture(QtConcurrent::run([s = std::move(s), pos] { return pickIn(s, pos, true); }));
}

const std::vector<PickResult>& MapView::picks() const { return d_->picks; }

void MapView::clearPicks() {
  d_->picks.clear();
  updateMarks();
}

void MapView::updateMarks() {
  std::vector<Eigen::Vector3d> segs;
  const CameraSnapshot cam = camera();
  for (const PickResult& p : d_->picks) {
    // A cross about 12 pixels wide at the point's distance.
    const double dist = cam.valid() ? (p.xyz - cam.eye).norm() : 5.0;
    const double s = std::max(0.01, 6.0 * dist * (cam.valid() ? cam.radiansPerPixel() : 0.002));
    for (int k = 0; k < 3; ++k) {
      segs.push_back(p.xyz - s * Eigen::Vector3d::Unit(k));
      segs.push_back(p.xyz + s * Eigen::Vector3d::Unit(k));
    }
  }
  if (d_->picks.size() == 2) {
    segs.push_back(d_->picks[0].xyz);
    segs.push_back(d_->picks[1].xyz);
  }
  d_->marks.defer(std::move(segs), false);
  render();
}

bool MapView::inspectInput(QEvent* e) {
  switch (e->type()) {
    case QEvent::MouseButtonPress: {
      auto* m = static_cast<QMouseEvent*>(e);
      d_->pressed = m->button() == Qt::LeftButton;
      d_->pressPos = m->pos();
      d_->hoverTimer.stop();
      return false;
    }
    case QEvent::MouseButtonRelease: {
      auto* m = static_cast<QMouseEvent*>(e);
      if (m->button() == Qt::LeftButton && d_->pressed && (m->pos() - d_->pressPos).manhattanLength() <= kClickSlopPx) {
        const PickResult r = pickAt(m->pos());
        if (r.hit) {
          if (d_->picks.size() >= 2) d_->picks.clear();
          d_->picks.push_back(r);
          updateMarks();
        }
        emit picked(r);
        if (r.hit && d_->picks.size() == 2) emit measured(d_->picks[0], d_->picks[1]);
      }
      d_->pressed = false;
      return false;
    }
    case QEvent::MouseMove: {
      auto* m = static_cast<QMouseEvent*>(e);
      if (m->buttons() != Qt::NoButton) return false;
      if (d_->meshData) {
        d_->hoverPos = m->pos();
        if (!d_->hoverTimer.isActive()) d_->hoverTimer.start(kHoverMs);
      }
      return true;  // the interactor has nothing to do with a move without a button
    }
    case QEvent::Leave: d_->hoverTimer.stop(); return true;
    case QEvent::KeyPress: {
      auto* k = static_cast<QKeyEvent*>(e);
      double step = d_->qStep;  // the fly step of the last fit (the GUI does not wait for the render thread)
      if (k->modifiers() & Qt::ShiftModifier) step *= 5;
      switch (k->key()) {
        case Qt::Key_W: case Qt::Key_Up: flyStep(step, 0, 0); break;
        case Qt::Key_S: case Qt::Key_Down: flyStep(-step, 0, 0); break;
        case Qt::Key_A: case Qt::Key_Left: flyStep(0, -step, 0); break;
        case Qt::Key_D: case Qt::Key_Right: flyStep(0, step, 0); break;
        case Qt::Key_E: case Qt::Key_PageUp: flyStep(0, 0, step); break;
        case Qt::Key_Q: case Qt::Key_PageDown: flyStep(0, 0, -step); break;
        case Qt::Key_Escape: clearPicks(); break;
        default: e->ignore(); return true;
      }
      e->accept();
      return true;
    }
    default: return false;
  }
}

void MapView::setIsotherm(const Isotherm& iso) {
  d_->qIso = iso;
  std::optional<ColorScale> mesh_scale;
  if (d_->meshData) mesh_scale = d_->meshScale();
  d_->exec([d = d_.get(), iso, mesh_scale] {
    d->iso = iso;
    d->applyColours();
    if (mesh_scale) d->mesh->recolour(*mesh_scale);
  });
  render();
}

Isotherm MapView::isotherm() const { return d_->qIso; }

std::size_t MapView::isothermPointCount() const {
  if (!d_->qIso.active() || !d_->qShown || d_->qShown->scalar != DisplayCloud::Scalar::Temperature) return 0;
  return countIsotherm(*d_->qShown, d_->qIso);
}

std::size_t MapView::isothermTexelCount() const {
  if (!d_->qIso.active() || !d_->meshData) return 0;
  std::size_t n = 0;
  for (float t : d_->meshData->atlas_k)
    if (std::isfinite(t) && d_->qIso.contains(double(t))) ++n;
  return n;
}

void MapView::updateSectionRange() {
  d_->qSectionRangeC.reset();
  const DisplayCloudPtr& c = d_->qShown;
  if (!d_->qSection || d_->fixedRangeK || !c || c->scalar != DisplayCloud::Scalar::Temperature) return;
  std::vector<float> v;
  for (std::size_t i = 0; i < c->size(); ++i)
    if (std::isfinite(c->scalars[i]) &&
        d_->qSection->contains(Eigen::Vector3d(c->xyz[3 * i], c->xyz[3 * i + 1], c->xyz[3 * i + 2])))
      v.push_back(c->scalars[i]);
  if (v.size() < 10) return;
  auto at = [&v](double q) {
    const auto k = std::size_t(q * double(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
    return double(v[k]);
  };
  double lo = at(0.02), hi = at(0.98);
  if (hi - lo < 1e-3) hi = lo + 1.0;
  d_->qSectionRangeC = std::make_pair(lo, hi);
}

void MapView::setSection(const std::optional<SectionBox>& box) {
  d_->qSection = box;
  updateSectionRange();
  std::optional<ColorScale> mesh_scale;
  if (d_->meshData) mesh_scale = d_->meshScale();
  d_->exec([d = d_.get(), box, range = d_->qSectionRangeC, mesh_scale] {
    d->section = box;
    d->rangeOverride = range;
    d->applySection();
    if (mesh_scale) {
      d->mesh->recolour(*mesh_scale);
      d->meshRangeC = {mesh_scale->lo_k - kZeroCelsiusK, mesh_scale->hi_k - kZeroCelsiusK};
    }
    d->applyColours();
    d->renderer->ResetCameraClippingRange();
  });
  render();
}

std::optional<SectionBox> MapView::section() const { return d_->qSection; }

std::size_t MapView::visiblePointCount() const {
  const DisplayCloudPtr& c = d_->qShown;
  if (!c) return 0;
  if (!d_->qSection) return c->size();
  std::size_t n = 0;
  for (std::size_t i = 0; i < c->size(); ++i)
    n += d_->qSection->contains(Eigen::Vector3d(c->xyz[3 * i], c->xyz[3 * i + 1], c->xyz[3 * i + 2]));
  return n;
}

const std::vector<Eigen::Vector3d>& MapView::trajectory() const { return d_->qTrajectory; }

}  // namespace thermomap::gui

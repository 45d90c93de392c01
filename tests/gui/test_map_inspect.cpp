// The inspection workspace's map view on a small simulated corridor: a map store written from simulated
// keyframes with the true poses (tests/mapping/sim_map_fixture.h; the tracker is not in the loop, so the map's
// frame is the simulator's, moved into the first camera's frame as a run's map is), opened in the real window.
// A real mouse click (QTest::mouseClick on the map view's canvas) at the projected position of a known wall point
// picks it on the textured mesh and on the cloud: coordinates and temperature against the simulator's truth.
// Also: camera presets and the fit, the two-point measure and the keyframe thumbnail, a section box, isotherm
// counts against a direct count, and the temperature under the cursor on the mesh.
#include <QAction>
#include <QLabel>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QtTest>
#include <cmath>

#include "../mapping/sim_map_fixture.h"
#include "gui_test_main.h"
#include "thermomap/gui/main_window.h"
#include "thermomap/gui/map_document.h"
#include "thermomap/gui/map_view.h"
#include "thermomap/gui/pick_panel.h"
#include "thermomap/mapping/map_store.h"
#include "thermomap/mapping/texture_atlas.h"

using namespace thermomap;
using namespace thermomap::gui;

namespace {

struct WallPoint {
  Vec3 sim, map;       // the point in the simulator's and the map's frame
  Vec3 eye_map;        // the keyframe camera that sees it, map frame
  Vec3 up_map;
  double apparent_k = 0;
  std::size_t keyframe = 0;
};

// Background of the map view: its grey-blue gradient.
int surfacePixels(const QImage& img) {
  int n = 0;
  for (int y = 0; y < img.height(); y += 2)
    for (int x = 0; x < img.width() * 4 / 5; x += 2) {
      const QRgb p = img.pixel(x, y);
      const int r = qRed(p), g = qGreen(p), b = qBlue(p);
      if (!(r < 64 && g < 68 && b < 76 && b >= r + 5)) ++n;
    }
  return n;
}

}  // namespace

class TestMapInspect : public QObject {
  Q_OBJECT
  QTemporaryDir tmp_;
  simmap::SimMap sim_;
  SE3 T_map_sim_;
  std::unique_ptr<MainWindow> w_;
  MapView* v_ = nullptr;
  LoadedMapPtr map_;
  TexturedMeshPtr mesh_;

  Vec3 toSim(const Eigen::Vector3d& p_map) const { return T_map_sim_.inverse() * p_map; }

  // A wall point seen by keyframe k: the ray `side` of its optical axis; valid when it hits static geometry
  // 1.5-6 m away, not at a grazing angle.
  std::optional<WallPoint> wallPoint(std::size_t k, double side, double lift) const {
    const KeyframeData& kf = sim_.keyframes[k];
    const double t = sim_.keyframe_times[k];
    const SE3 T_sim_cam = T_map_sim_.inverse() * kf.T_world_cam;
    const Vec3 eye = T_sim_cam.translation();
    const Vec3 dir = (T_sim_cam.rotation() * Vec3(side, lift, 1.0)).normalized();
    const sim::RayHit h = sim_.setup.scene.intersect(eye, dir, t, 0.0, 20.0);
    if (!h.hit || h.object != -1 || h.distance_m < 1.5 || h.distance_m > 4.5 || std::abs(h.normal_world.dot(dir)) < 0.25)
      return std::nullopt;
    const PinholeRadTan& cam = sim_.setup.calibration().camera;  // in the keyframe's image, with a margin
    const auto px = cam.project(T_sim_cam.inverse() * h.point_world);
    if (!px || px->x() < 20 || px->y() < 20 || px->x() > cam.width - 20 || px->y() > cam.height - 20) return std::nullopt;
    WallPoint w;
    w.sim = h.point_world;
    w.map = T_map_sim_ * h.point_world;
    w.eye_map = kf.T_world_cam.translation();
    w.up_map = -(kf.T_world_cam.rotation() * Vec3::UnitY());
    w.apparent_k = sim_.setup.scene.apparentTemperatureK(h.material, h.point_local, t, h.object);
    w.keyframe = k;
    qInfo("wall point of keyframe %zu: %s at %.2f m, |n.d| %.2f", k,
          sim_.setup.scene.materials()[std::size_t(h.material)].name.c_str(), h.distance_m, std::abs(h.normal_world.dot(dir)));
    return w;
  }
  WallPoint findWallPoint(std::size_t k, double lift = 0.0) const {
    for (double side : {0.35, -0.35, 0.3, -0.3, 0.4, -0.4})
      if (auto w = wallPoint(k, side, lift)) return *w;
    qFatal("no wall point in view of keyframe %zu", k);
  }
  void lookFrom(const WallPoint& p) {
    v_->setCameraPose(p.eye_map, p.map, p.up_map);
    v_->grabImage();  // renders now: the camera the click is projected with
  }
  QWidget* canvas() const { return v_->findChild<QWidget*>("MapViewVtk"); }
  // A real click at the wall point seen from its keyframe; what the view reports.
  PickResult clickFromKeyframe(const WallPoint& p) {
    lookFrom(p);
    QSignalSpy picked(v_, &MapView::picked);
    QTest::mouseClick(canvas(), Qt::LeftButton, Qt::NoModifier, clickPos(p.map));
    if (picked.count() != 1) qFatal("a click gave %d picks", int(picked.count()));
    return picked.first().first().value<PickResult>();
  }
  QPoint clickPos(const Vec3& p_map) const {
    const auto px = v_->projectToWidget(p_map);
    if (!px) qFatal("the point is behind the camera");
    return px->toPoint();
  }

 private slots:
  void initTestCase() {
    sim::SimOptions o;
    o.scene = "building-corridor";
    o.fast = true;
    o.seed = 5;
    sim_ = simmap::simulateKeyframes(o, 2.0, 0.4);
    QVERIFY(sim_.keyframes.size() >= 4);
    // A run's map frame is its first camera's: x right, y down, z forward.
    T_map_sim_ = sim_.keyframes[0].T_world_cam.inverse();
    std::vector<KeyframeData> kfs = sim_.keyframes;
    std::vector<TimedPose> traj;
    for (KeyframeData& kf : kfs) {
      kf.T_world_cam = T_map_sim_ * kf.T_world_cam;
      traj.push_back({kf.stamp_ns, kf.T_world_cam});
    }
    sim_.keyframes = kfs;  // in the map frame from here on
    const QString result = tmp_.filePath("result");
    QDir().mkpath(result);
    writeMapStore(result.toStdString(), "simulated building-corridor", sim_.setup.calibration(), kfs, traj);

    w_ = std::make_unique<MainWindow>();
    w_->resize(1400, 800);
    w_->show();
    QVERIFY(QTest::qWaitForWindowExposed(w_.get()));
    v_ = w_->mapView();
    QSignalSpy opened(w_->mapDocument(), &MapDocument::opened);
    w_->openPath(result + "/map.tmdb");
    QVERIFY(QTest::qWaitFor([&] { return opened.count() == 1; }, 30000));
    map_ = opened.first().first().value<LoadedMapPtr>();
    QVERIFY(map_->outcome->cloud && map_->outcome->cloud->size() > 1000);
    std::size_t warm = 0;
    for (float k : map_->outcome->cloud->temp_k) warm += std::isfinite(k);
    qInfo("map: %zu keyframes, %zu points, %zu with a temperature", kfs.size(), map_->outcome->cloud->size(), warm);
    QVERIFY(warm > 2000);  // the camera sees a part of the LiDAR's 360 degrees
  }

  // An opened map fills the view; top / front / side look along the map's axes and frame it too.
  void presetsAndFit() {
    const DisplayCloud& c = *map_->display;
    const Eigen::AlignedBox3d box = robustBounds(c.xyz.data(), c.size());
    auto framed = [&](const char* what) {
      v_->grabImage();
      const CameraSnapshot cam = v_->camera();
      QVERIFY(cam.valid());
      double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
      for (int i = 0; i < 8; ++i) {
        const auto p = cam.project(box.corner(Eigen::AlignedBox3d::CornerType(i)));
        QVERIFY2(p, what);
        x0 = std::min(x0, p->x()), x1 = std::max(x1, p->x()), y0 = std::min(y0, p->y()), y1 = std::max(y1, p->y());
      }
      qInfo("%s: the map's box spans x %.0f..%.0f of %d, y %.0f..%.0f of %d", what, x0, x1, cam.width, y0, y1, cam.height);
      QVERIFY2(x0 >= -1 && x1 <= cam.width + 1 && y0 >= -1 && y1 <= cam.height + 1, what);  // all of it in view
      QVERIFY2(x1 - x0 >= 0.85 * cam.width || y1 - y0 >= 0.85 * cam.height, what);         // and filling it
    };
    framed("on open");
    const std::pair<MapView::CameraPreset, Vec3> presets[] = {{MapView::CameraPreset::Top, Vec3(0, 1, 0)},
                                                             {MapView::CameraPreset::Front, Vec3(0, 0, 1)},
                                                             {MapView::CameraPreset::Side, Vec3(-1, 0, 0)}};
    for (const auto& [preset, dir] : presets) {
      v_->setCameraPreset(preset);
      framed("preset");
      QVERIFY((v_->camera().direction() - dir).norm() < 1e-6);
    }
    // Fit all keeps the direction.
    const Vec3 before = v_->camera().direction();
    v_->setCameraPreset(MapView::CameraPreset::FitAll);
    framed("fit all");
    QVERIFY((v_->camera().direction() - before).norm() < 1e-6);
    // Eye-dome lighting shades the same view differently (depth edges darkened).
    const QImage plain = v_->grabImage();
    v_->setEyeDomeLighting(true);
    const QImage edl = v_->grabImage();
    v_->setEyeDomeLighting(false);
    QVERIFY(!edl.isNull() && edl.size() == plain.size() && edl != plain);
    // Fly: W walks forward by the fly step, the direction unchanged.
    const CameraSnapshot c0 = v_->camera();
    v_->setFlyMode(true);
    canvas()->setFocus();
    QTest::keyClick(canvas(), Qt::Key_W);
    v_->grabImage();
    const CameraSnapshot c1 = v_->camera();
    QVERIFY((c1.eye - c0.eye).dot(c0.direction()) > 0.01);
    QVERIFY((c1.direction() - c0.direction()).norm() < 1e-6);
    v_->setFlyMode(false);
  }

  // The target of issue 16: a click on a known wall point of the textured mesh reads its position within 2 cm
  // and its temperature within 0.3 K of the simulator's.
  void pickOnTheMesh() {
    QSignalSpy ready(w_->mapDocument(), &MapDocument::meshReady);
    QSignalSpy failed(w_->mapDocument(), &MapDocument::failed);
    w_->actions().showMesh->setChecked(true);  // built on a worker from the map store
    QVERIFY(QTest::qWaitFor([&] { return ready.count() + failed.count() > 0; }, 120000));
    QVERIFY(failed.isEmpty());
    mesh_ = ready.first().first().value<TexturedMeshPtr>();
    QCOMPARE(v_->meshTriangleCount(), mesh_->triangles.size());

    const WallPoint p = findWallPoint(sim_.keyframes.size() / 2);
    const PickResult r = clickFromKeyframe(p);
    QVERIFY(r.hit && r.on_mesh);
    const double err_m = (r.xyz - p.map).norm(), err_k = r.temp_k - p.apparent_k;
    qInfo("mesh pick: %s; truth %.3f %.3f %.3f m, %.2f C: error %.1f mm, %+.2f K", qPrintable(describePick(r)),
          p.map.x(), p.map.y(), p.map.z(), p.apparent_k - kZeroCelsiusK, 1000 * err_m, err_k);
    QVERIFY2(err_m <= 0.02, qPrintable(QString::number(err_m)));
    QVERIFY2(std::abs(err_k) <= 0.3, qPrintable(QString::number(err_k)));
    QVERIFY(r.views > 0);
    QVERIFY(std::isfinite(r.path_distance_m) && r.path_distance_m > 0.5);
    QVERIFY(std::abs(r.path_distance_m - distanceToPath(v_->trajectory(), p.map)) < 0.03);

    // The thumbnail: a keyframe that sees the point, the point marked where the camera model projects it.
    PickPanel* panel = w_->pickPanel();
    QVERIFY(panel->thumbnailKeyframe() >= 0 && !panel->thumbnail().isNull());
    const KeyframeData& kf = sim_.keyframes[std::size_t(panel->thumbnailKeyframe())];
    const auto truth_px = sim_.setup.calibration().camera.project(kf.T_world_cam.inverse() * p.map);
    QVERIFY(truth_px && panel->thumbnailPixel());
    QVERIFY(std::hypot(panel->thumbnailPixel()->x() - truth_px->x(), panel->thumbnailPixel()->y() - truth_px->y()) < 2.0);

    // The temperature under the cursor (no button held) shows in the status bar.
    auto* readout = w_->findChild<QLabel*>("CursorReadout");
    QVERIFY(readout);
    QSignalSpy hovered(v_, &MapView::hovered);
    QTest::mouseMove(canvas(), clickPos(p.map) + QPoint(1, 0));
    QVERIFY(QTest::qWaitFor([&] { return hovered.count() > 0; }, 5000));
    const PickResult h = hovered.last().first().value<PickResult>();
    QVERIFY(h.hit && std::abs(h.temp_k - p.apparent_k) <= 0.3);
    QVERIFY2(readout->text().startsWith("Mesh:") && readout->text().contains(QString::number(h.temp_k - kZeroCelsiusK, 'f', 2)),
             qPrintable(readout->text()));
  }

  // A second click measures the distance and the temperature difference.
  void twoPointMeasure() {
    v_->clearPicks();
    const WallPoint a = findWallPoint(1), b = findWallPoint(1, 0.25);
    lookFrom(a);
    QSignalSpy measured(v_, &MapView::measured);
    QTest::mouseClick(canvas(), Qt::LeftButton, Qt::NoModifier, clickPos(a.map));
    QTest::mouseClick(canvas(), Qt::LeftButton, Qt::NoModifier, clickPos(b.map));
    QCOMPARE(measured.count(), 1);
    const PickResult ra = measured.first().at(0).value<PickResult>(), rb = measured.first().at(1).value<PickResult>();
    const double d = (rb.xyz - ra.xyz).norm(), d_truth = (b.map - a.map).norm();
    const double dt = rb.temp_k - ra.temp_k, dt_truth = b.apparent_k - a.apparent_k;
    qInfo("measure: %s; truth %.3f m, %+.2f K", qPrintable(describeMeasure(ra, rb)), d_truth, dt_truth);
    QVERIFY(d_truth > 0.3);
    QVERIFY(std::abs(d - d_truth) <= 0.04);
    QVERIFY(std::abs(dt - dt_truth) <= 0.6);
    QCOMPARE(v_->picks().size(), std::size_t(2));
    // A third click starts a new measure.
    QTest::mouseClick(canvas(), Qt::LeftButton, Qt::NoModifier, clickPos(a.map));
    QCOMPARE(v_->picks().size(), std::size_t(1));
  }

  // On the cloud: the front-most map point at the click, on the true wall within 2 cm, its temperature within
  // 0.3 K of the simulator's there.
  void pickOnTheCloud() {
    w_->actions().showMesh->setChecked(false);
    QCOMPARE(v_->meshTriangleCount(), std::size_t(0));
    const WallPoint p = findWallPoint(sim_.keyframes.size() / 2);
    const PickResult r = clickFromKeyframe(p);
    QVERIFY(r.hit && !r.on_mesh);
    QVERIFY((r.xyz - p.map).norm() < 0.15);  // near the click
    // The truth where that point is: the wall along the ray from the keyframe's eye through it.
    const Vec3 eye = toSim(p.eye_map), q = toSim(r.xyz);
    const double t = sim_.keyframe_times[p.keyframe];
    const sim::RayHit h = sim_.setup.scene.intersect(eye, (q - eye).normalized(), t, 0.0, 20.0);
    QVERIFY(h.hit);
    const double err_m = (h.point_world - q).norm();
    const double err_k = r.temp_k - sim_.setup.scene.apparentTemperatureK(h.material, h.point_local, t, h.object);
    qInfo("cloud pick: %s: %.1f mm from the wall, %+.2f K", qPrintable(describePick(r)), 1000 * err_m, err_k);
    QVERIFY2(err_m <= 0.02, qPrintable(QString::number(err_m)));
    QVERIFY2(std::abs(err_k) <= 0.3, qPrintable(QString::number(err_k)));
    QVERIFY(r.views > 0);
  }

  // A section box: the points outside are neither drawn nor picked; the colour range is the visible points'.
  void sectionBoxHidesPoints() {
    v_->clearPicks();
    const WallPoint p = findWallPoint(sim_.keyframes.size() / 2);
    lookFrom(p);
    const int all_pixels = surfacePixels(v_->grabImage());
    QVERIFY(v_->pickAt(clickPos(p.map)).hit);
    // A box around the first keyframe only: the wall point, 1 m+ beyond it, is outside.
    const Vec3 c0 = sim_.keyframes[0].T_world_cam.translation();
    const SectionBox box = SectionBox::aligned(c0 - Vec3(3, 3, 0.5), c0 + Vec3(3, 3, 3.4));
    QVERIFY(!box.contains(p.map));
    v_->setSection(box);
    std::size_t inside = 0;
    std::vector<float> temps;
    const DisplayCloud& c = *map_->display;
    for (std::size_t i = 0; i < c.size(); ++i) {
      const Vec3 q(c.xyz[3 * i], c.xyz[3 * i + 1], c.xyz[3 * i + 2]);
      if (!box.contains(q)) continue;
      ++inside;
      if (std::isfinite(c.scalars[i])) temps.push_back(c.scalars[i]);
    }
    QVERIFY(inside > 100 && inside < c.size());
    QVERIFY(temps.size() > 100);
    QCOMPARE(v_->visiblePointCount(), inside);
    const PickResult r = v_->pickAt(clickPos(p.map));
    QVERIFY(!r.hit || (box.contains(r.xyz) && (r.xyz - p.map).norm() > 0.3));
    const int section_pixels = surfacePixels(v_->grabImage());
    qInfo("surface pixels: all %d, section %d", all_pixels, section_pixels);
    QVERIFY(section_pixels < all_pixels * 3 / 4);
    std::sort(temps.begin(), temps.end());
    const double lo = temps[std::size_t(0.02 * double(temps.size() - 1))], hi = temps[std::size_t(0.98 * double(temps.size() - 1))];
    QVERIFY(std::abs(v_->scalarRange().first - lo) < 1e-4 && std::abs(v_->scalarRange().second - hi) < 1e-4);
    v_->setSection(std::nullopt);
    QCOMPARE(v_->visiblePointCount(), c.size());
    QVERIFY(v_->pickAt(clickPos(p.map)).hit);
    // The toolbar's slab across the path: a 2 m slab halfway along keeps some of the points.
    auto* slab = v_->findChild<QAction*>("mapSection");
    QVERIFY(slab);
    slab->setChecked(true);
    QVERIFY(v_->section() && std::abs(v_->section()->half.x() - 1.0) < 1e-9);
    QVERIFY(v_->visiblePointCount() > 100 && v_->visiblePointCount() < c.size() / 2);
    slab->setChecked(false);
    QVERIFY(!v_->section());
  }

  // Isotherm: the points and texels inside the band, against a direct count on the map; outside it, grey.
  void isothermCounts() {
    const ThermoCloud& cloud = *map_->outcome->cloud;
    QCOMPARE(map_->display->size(), cloud.size());  // every point drawn
    std::vector<float> t;
    for (float k : cloud.temp_k)
      if (std::isfinite(k)) t.push_back(k);
    std::nth_element(t.begin(), t.begin() + std::ptrdiff_t(t.size() / 2), t.end());
    Isotherm iso;
    iso.mode = IsothermMode::Above;
    iso.lo_k = t[t.size() / 2] + 0.0005;  // between data values: the count does not hinge on a rounding
    std::size_t above = 0;
    for (float k : cloud.temp_k) above += std::isfinite(k) && k >= iso.lo_k;
    lookFrom(findWallPoint(sim_.keyframes.size() / 2));  // the walls the camera saw, in colour
    auto colourful = [](const QImage& img) {
      int n = 0;
      for (int y = 0; y < img.height(); y += 2)
        for (int x = 0; x < img.width() * 4 / 5; x += 2) {
          const QRgb p = img.pixel(x, y);
          n += std::abs(qRed(p) - qGreen(p)) > 20 || std::abs(qGreen(p) - qBlue(p)) > 20;
        }
      return n;
    };
    const QImage img_before = v_->grabImage();
    const int before = colourful(img_before);
    v_->setIsotherm(iso);
    QCOMPARE(v_->isothermPointCount(), above);
    const QImage img_iso = v_->grabImage();
    const int with_iso = colourful(img_iso);
    if (qEnvironmentVariableIsSet("TM_SHOT")) {
      img_before.save(qEnvironmentVariable("TM_SHOT") + "-before.png");
      img_iso.save(qEnvironmentVariable("TM_SHOT") + "-isotherm.png");
    }
    qInfo("isotherm above %.2f C: %zu of %zu points; coloured pixels %d -> %d", iso.lo_k - kZeroCelsiusK, above,
          cloud.size(), before, with_iso);
    QVERIFY(with_iso < before * 3 / 4);  // the rest is grey now
    // Between: the band.
    iso.mode = IsothermMode::Between;
    iso.lo_k = t[t.size() / 2] - 0.5005;
    iso.hi_k = t[t.size() / 2] + 0.5005;
    v_->setIsotherm(iso);
    std::size_t between = 0;
    for (float k : cloud.temp_k) between += std::isfinite(k) && k >= iso.lo_k && k <= iso.hi_k;
    QCOMPARE(v_->isothermPointCount(), between);
    // The mesh's atlas through the same isotherm.
    QSignalSpy ready(w_->mapDocument(), &MapDocument::meshReady);
    w_->actions().showMesh->setChecked(true);
    QVERIFY(QTest::qWaitFor([&] { return ready.count() > 0; }, 120000));
    mesh_ = ready.first().first().value<TexturedMeshPtr>();
    std::size_t texels = 0;
    for (float k : mesh_->atlas_k) texels += std::isfinite(k) && k >= iso.lo_k && k <= iso.hi_k;
    QVERIFY(texels > 0);
    QCOMPARE(v_->isothermTexelCount(), texels);
    v_->setIsotherm(Isotherm{});
    QCOMPARE(v_->isothermPointCount(), std::size_t(0));
  }

  // The pick geometry without a window: a ray through a pixel projects back onto it; a slab across an L path.
  void rayAndProjectionAgree() {
    CameraSnapshot c;
    c.eye = Vec3(1, -2, -3);
    c.focal = Vec3(0.5, 0.2, 4);
    c.up = Vec3(0, -1, 0.1);
    c.view_angle_deg = 35;
    c.width = 640, c.height = 480;
    for (const auto& [x, y] : {std::pair<double, double>{0, 0}, {639, 479}, {320.3, 17.9}, {12, 400}}) {
      Vec3 o, d;
      c.rayThrough(x, y, o, d);
      const auto px = c.project(o + 7.0 * d);
      QVERIFY(px && std::abs(px->x() - x) < 1e-6 && std::abs(px->y() - y) < 1e-6);
    }
    QVERIFY(!c.project(c.eye - c.direction()));  // behind the eye
    const std::vector<Vec3> path = {Vec3(0, 0, 0), Vec3(10, 0, 0), Vec3(10, 0, 10)};
    const auto slab = SectionBox::acrossPath(path, 15.0, 1.0);
    QVERIFY(slab);
    QVERIFY((slab->centre - Vec3(10, 0, 5)).norm() < 1e-9);
    QVERIFY(slab->contains(Vec3(13, 4, 5.4)) && !slab->contains(Vec3(10, 0, 5.6)) && !slab->contains(Vec3(10, 0, 4.4)));
    QVERIFY(std::abs(distanceToPath(path, Vec3(5, 2, 0)) - 2.0) < 1e-12);
    QVERIFY(!SectionBox::acrossPath({Vec3::Zero()}, 0.0, 1.0));
  }

  void cleanupTestCase() { w_.reset(); }
};

THERMOMAP_GUI_TEST_MAIN(TestMapInspect)
#include "test_map_inspect.moc"

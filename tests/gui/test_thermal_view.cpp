// ThermalView on a synthetic raw frame: temperatures through the radiometry, palettes over the full
// 16-bit range (no /256), fixed and auto ranges, overlay pixels in the depth colour, spot/box statistics,
// the cursor readout; and the projection of LiDAR points with a rig calibration.
#include <QComboBox>
#include <QSignalSpy>
#include <cmath>

#include "gui_test_main.h"
#include "thermomap/gui/thermal_panel.h"
#include "thermomap/gui/thermal_view.h"

using namespace thermomap;
using namespace thermomap::gui;

namespace {
constexpr int W = 160, H = 128;
// A low-contrast scene like a real outdoor frame: 7000 + x + 2 y spans ~ 415 counts.
ThermalFramePtr makeFrame() {
  auto f = std::make_shared<ThermalFrame>();
  f->width = W;
  f->height = H;
  f->counts.resize(W * H);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) f->counts[y * W + x] = std::uint16_t(7000 + x + 2 * y);
  return f;
}
Radiometry tlinear() {
  Radiometry r;
  r.mode = Radiometry::Mode::TemperatureLinear;
  r.kelvin_per_count = 0.04;
  r.offset_k = 0;
  return r;
}
double expectedC(int x, int y) { return (7000 + x + 2 * y) * 0.04 - kZeroCelsiusK; }
}  // namespace

class TestThermalView : public QObject {
  Q_OBJECT
 private slots:
  void temperatureUnderAPixelMatchesTheFrame() {
    ThermalView v;
    v.setRadiometry(tlinear());
    v.setFrame(makeFrame());
    for (auto [x, y] : {std::pair{0, 0}, {10, 20}, {159, 127}, {80, 64}}) {
      auto t = v.temperatureCAt(x, y);
      QVERIFY(t);
      QVERIFY2(std::abs(*t - expectedC(x, y)) < 1e-3, qPrintable(QString::number(*t)));
    }
    QVERIFY(!v.temperatureCAt(-1, 0));
    QVERIFY(!v.temperatureCAt(W, 0));
  }

  void paletteSpreadsALowContrastFrame() {
    ThermalView v;
    v.setRadiometry(tlinear());
    v.setColormap(Colormap::Iron);
    v.setFrame(makeFrame());
    const QImage& img = v.composedImage();
    QCOMPARE(img.size(), QSize(W, H));
    QSet<QRgb> colours;
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) colours.insert(img.pixel(x, y));
    // counts/256 would give 2 grey levels for this frame; the quantile range uses the whole palette.
    QVERIFY2(colours.size() > 150, qPrintable(QString::number(colours.size())));
    // Auto range is quantiles, inside the data range.
    const double lo = v.scale().lo_k - kZeroCelsiusK, hi = v.scale().hi_k - kZeroCelsiusK;
    QVERIFY(lo > expectedC(0, 0) && hi < expectedC(W - 1, H - 1) && lo < hi);
    // Hot end brighter than the cold end in iron.
    QVERIFY(qGray(img.pixel(W - 1, H - 1)) > qGray(img.pixel(0, 0)) + 100);
    // Grey palette: monotone grey ramp.
    v.setColormap(Colormap::Grey);
    const QImage& g = v.composedImage();
    QCOMPARE(qRed(g.pixel(W / 2, H / 2)), qGreen(g.pixel(W / 2, H / 2)));
    QVERIFY(qGray(g.pixel(W - 1, H - 1)) > qGray(g.pixel(W / 2, H / 2)));
    QVERIFY(qGray(g.pixel(W / 2, H / 2)) > qGray(g.pixel(0, 0)));
  }

  void fixedAndLockedRanges() {
    ThermalView v;
    v.setRadiometry(tlinear());
    v.setColormap(Colormap::Turbo);
    v.setFrame(makeFrame());
    const double autoLo = v.scale().lo_k;
    v.setFixedRangeC(-100, -90);  // everything is above: all pixels take the last palette entry
    v.setRangeMode(RangeMode::Fixed);
    const Rgb8 top = colormapTable(Colormap::Turbo)[255];
    QCOMPARE(v.composedImage().pixel(3, 3), qRgb(top.r, top.g, top.b));
    QCOMPARE(v.scale().lo_k, -100 + kZeroCelsiusK);
    // Locked keeps the range while frames change.
    v.setRangeMode(RangeMode::Auto);
    QCOMPARE(v.scale().lo_k, autoLo);
    v.setRangeMode(RangeMode::Locked);
    auto hotter = std::make_shared<ThermalFrame>(*makeFrame());
    for (auto& c : hotter->counts) c = std::uint16_t(c + 500);
    v.setFrame(hotter);
    QCOMPARE(v.scale().lo_k, autoLo);
    v.setRangeMode(RangeMode::Auto);
    QVERIFY(v.scale().lo_k > autoLo + 10);
  }

  void overlayPixelsTakeTheDepthColour() {
    ThermalView v;
    v.setRadiometry(tlinear());
    v.setOverlayPointSize(1);
    v.setOverlayOpacity(1.0);
    v.setOverlayDepthRange(std::make_pair(1.0f, 11.0f));
    std::vector<OverlayPoint> pts = {{20, 30, 1.0f}, {100, 60, 6.0f}, {140, 100, 11.0f}};
    v.setFrame(makeFrame(), pts);
    const QImage& img = v.composedImage();
    for (const auto& p : pts) QCOMPARE(img.pixel(int(p.u), int(p.v)), v.overlayColor(p.depth_m));
    QVERIFY(v.overlayColor(1.0f) != v.overlayColor(11.0f));
    const Rgb8 nearC = colormapTable(Colormap::Turbo)[0];
    QCOMPARE(v.overlayColor(1.0f), qRgb(nearC.r, nearC.g, nearC.b));
    // Off: the palette colour comes back.
    v.setOverlayVisible(false);
    QVERIFY(v.composedImage().pixel(20, 30) != v.overlayColor(1.0f));
    // Bigger points cover their neighbourhood.
    v.setOverlayVisible(true);
    v.setOverlayPointSize(3);
    QCOMPARE(v.composedImage().pixel(101, 61), v.overlayColor(6.0f));
  }

  void spotAndBoxStatistics() {
    ThermalView v;
    v.setRadiometry(tlinear());
    v.setFrame(makeFrame());
    QSignalSpy changed(&v, &ThermalView::regionsChanged);
    v.setBox(QRect(QPoint(10, 20), QPoint(29, 39)));
    QVERIFY(changed.count() >= 1);
    auto b = v.boxStats();
    QVERIFY(b);
    QCOMPARE(b->pixels, 400);
    QVERIFY(std::abs(b->min_c - expectedC(10, 20)) < 1e-3);
    QVERIFY(std::abs(b->max_c - expectedC(29, 39)) < 1e-3);
    QVERIFY(std::abs(b->mean_c - 0.5 * (expectedC(10, 20) + expectedC(29, 39))) < 1e-3);
    v.setSpot(QPoint(50, 50));
    auto s = v.spotStats();
    QVERIFY(s);
    QCOMPARE(s->pixels, 9);
    QVERIFY(std::abs(s->mean_c - expectedC(50, 50)) < 1e-3);
    v.clearRegions();
    QVERIFY(!v.boxStats() && !v.spotStats());
  }

  void cursorReadoutInDegreesCelsius() {
    ThermalPanel panel;
    panel.resize(800, 600);
    panel.show();
    QVERIFY(QTest::qWaitForWindowExposed(&panel));
    ThermalView* v = panel.view();
    v->setRadiometry(tlinear());
    v->setFrame(makeFrame());
    QSignalSpy readout(v, &ThermalView::cursorReadout);
    const QPointF wp = v->imageToWidget(QPointF(40.5, 30.5));
    QTest::mouseMove(v, wp.toPoint());
    QTRY_VERIFY(readout.count() >= 1);
    const QString text = readout.last().first().toString();
    QVERIFY2(text.contains(QString::number(expectedC(40, 30), 'f', 2)), qPrintable(text));
    QVERIFY2(text.contains("x 40") && text.contains("y 30"), qPrintable(text));
    // A click is a spot meter.
    QTest::mouseClick(v, Qt::LeftButton, Qt::NoModifier, wp.toPoint());
    QVERIFY(v->spotStats());
    // Palette combo drives the view.
    panel.paletteBox()->setCurrentText("turbo");
    QCOMPARE(v->colormap(), Colormap::Turbo);
    const QImage shot = panel.grab().toImage();
    QVERIFY(!shot.isNull());
  }

  void projectionWithTheRigCalibration() {
    RigCalibration calib;
    calib.camera.width = 640;
    calib.camera.height = 512;
    calib.camera.fx = calib.camera.fy = 500;
    calib.camera.cx = 320;
    calib.camera.cy = 256;
    // LiDAR x forward, y left, z up -> camera z forward, x right, y down.
    Eigen::Matrix4d T = Eigen::Matrix4d::Zero();
    T(0, 1) = -1;
    T(1, 2) = -1;
    T(2, 0) = 1;
    T(3, 3) = 1;
    calib.T_cam_lidar = SE3(T);
    LidarScan scan;
    LidarPoint p;
    p.x = 5;  // straight ahead: the principal point at 5 m
    scan.points.push_back(p);
    p.x = 5;
    p.y = -1;  // right of the rig: right in the image
    scan.points.push_back(p);
    p.x = -5;  // behind: not projected
    p.y = 0;
    scan.points.push_back(p);
    const auto ov = SessionSource::project(scan, calib);
    QCOMPARE(int(ov.size()), 2);
    QVERIFY(std::abs(ov[0].u - 320) < 1e-3 && std::abs(ov[0].v - 256) < 1e-3);
    QVERIFY(std::abs(ov[0].depth_m - 5) < 1e-5);
    QVERIFY(std::abs(ov[1].u - 420) < 1e-3);
  }
};

THERMOMAP_GUI_TEST_MAIN(TestThermalView)
#include "test_thermal_view.moc"

// The thermal view's measurement tools and colour model on the real 16-bit frame of a FLIR Duo Pro R
// (../shared/data/thermal/flirpy_duo_pro_r_frame.fff): box, line (profile plot), spot, polygon, ΔT and per-tool
// emissivity against values computed here from the raw counts and the camera's Planck constants (typed in
// from the ExifTool dump beside the file, not taken from the code under test); tools surviving a frame
// change and being placed, moved and deleted with the mouse; auto / locked / manual ranges; the isotherm
// reaching the ColorScale of both the thermal view and the map view.
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QSignalSpy>
#include <QTableWidget>
#include <cmath>

#include "gui_test_main.h"
#include "thermomap/gui/colour_scale_model.h"
#include "thermomap/gui/main_window.h"
#include "thermomap/gui/map_view.h"
#include "thermomap/gui/profile_plot.h"
#include "thermomap/gui/thermal_panel.h"
#include "thermomap/gui/thermal_tool_table.h"
#include "thermomap/gui/thermal_view.h"
#include "thermomap/io/flir_fff.h"

using namespace thermomap;
using namespace thermomap::gui;
using inspect::ImageTool;

namespace {
const char* kFff = THERMOMAP_SHARED_DATA "/thermal/flirpy_duo_pro_r_frame.fff";

// flirpy_duo_pro_r_frame_exif.txt: Planck R1 364058, B 1428, F 1, O -228, R2 1, emissivity 0.94,
// reflected apparent temperature 20.0 C. Raw space: S_obj = (S - (1 - e) S_refl) / e.
double kelvinOf(double s, double e = 0.94, double refl_c = 20.0) {
  const double R1 = 364058, B = 1428, F = 1, O = -228, R2 = 1;
  const double s_refl = R1 / (R2 * (std::exp(B / (refl_c + 273.15)) - F)) - O;
  const double s_obj = (s - (1 - e) * s_refl) / e;
  return B / std::log(R1 / (R2 * (s_obj + O)) + F);
}

struct Real {
  FlirFrame fff = readFlirFff(kFff);
  ThermalFramePtr frame = std::make_shared<ThermalFrame>(fff.raw);
  double c(int x, int y, double e = 0.94, double refl_c = 20.0) const {
    return kelvinOf(fff.raw.at(x, y), e, refl_c) - 273.15;
  }
};

struct Stats {
  int n = 0;
  double lo = 1e300, hi = -1e300, sum = 0;
  void add(double v) {
    ++n;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
    sum += v;
  }
  double mean() const { return sum / n; }
};

// Same-side test against the three edges (not the even-odd rule the code uses).
bool inTriangle(double px, double py, const double (&t)[6]) {
  auto cross = [&](int i, int j) { return (t[2 * j] - t[2 * i]) * (py - t[2 * i + 1]) - (t[2 * j + 1] - t[2 * i + 1]) * (px - t[2 * i]); };
  const double a = cross(0, 1), b = cross(1, 2), c = cross(2, 0);
  return (a > 0 && b > 0 && c > 0) || (a < 0 && b < 0 && c < 0);
}
}  // namespace

class TestThermalTools : public QObject {
  Q_OBJECT
 private slots:
  void theFrameIsTheDocumentedOne() {
    Real r;
    QCOMPARE(r.fff.raw.width, 640);
    QCOMPARE(r.fff.raw.height, 512);
    QVERIFY(r.fff.has_camera_info);
    QCOMPARE(r.fff.camera.planck.R1, 364058.0);
    QCOMPARE(r.fff.camera.planck.O, -228.0);
    // The file stores 0.93994 (the dump rounds it to 0.94): 0.01 K of difference at most here.
    QVERIFY2(std::abs(r.fff.camera.emissivity - 0.94) < 1e-4, qPrintable(QString::number(r.fff.camera.emissivity, 'g', 10)));
    QVERIFY2(std::abs(r.fff.camera.reflected_temp_k - 293.15) < 1e-3, qPrintable(QString::number(r.fff.camera.reflected_temp_k, 'g', 10)));
  }

  void boxAndLineOnTheRealFrame() {
    Real r;
    ThermalPanel panel;
    ThermalView* v = panel.view();
    v->setRadiometry(r.fff.radiometry());
    v->setFrame(r.frame);
    const int box = v->addTool(ImageTool::box(200, 150, 120, 90));
    Stats want;
    for (int y = 150; y < 240; ++y)
      for (int x = 200; x < 320; ++x) want.add(r.c(x, y));
    const auto& s = v->tool(box)->reading.stats;
    QCOMPARE(s.pixels, 120 * 90);
    QVERIFY2(std::abs(s.min_k - 273.15 - want.lo) < 0.01, qPrintable(QString::number(s.min_k - 273.15)));
    QVERIFY2(std::abs(s.max_k - 273.15 - want.hi) < 0.01, qPrintable(QString::number(s.max_k - 273.15)));
    QVERIFY2(std::abs(s.mean_k - 273.15 - want.mean()) < 0.01, qPrintable(QString::number(s.mean_k - 273.15)));
    QVERIFY(want.hi - want.lo > 0.5);  // a real scene, not a flat patch

    // A line from (40, 400) to (600, 100) through the pixel centres: round(length) + 1 samples, each the pixel
    // under the evenly spaced point.
    const int line = v->addTool(ImageTool::line({40.5, 400.5}, {600.5, 100.5}));
    const double len = std::hypot(560.0, 300.0);
    const int n = int(std::lround(len)) + 1;
    const auto& prof = v->tool(line)->reading.profile;
    QCOMPARE(int(prof.temp_k.size()), n);
    for (int i = 0; i < n; i += 7) {
      const double t = double(i) / (n - 1);
      const int x = int(std::floor(40.5 + 560 * t)), y = int(std::floor(400.5 - 300 * t));
      QVERIFY2(std::abs(prof.temp_k[i] - 273.15 - r.c(x, y)) < 0.01, qPrintable(QString::number(i)));
      QVERIFY(std::abs(prof.distance_px[i] - len * t) < 1e-6);
    }
    // The plot shows that profile.
    v->selectTool(line);
    QCOMPARE(panel.profilePlot()->xs().size(), std::size_t(n));
    QVERIFY(std::abs(panel.profilePlot()->ys()[10] - r.c(int(std::floor(40.5 + 560.0 * 10 / (n - 1))),
                                                          int(std::floor(400.5 - 300.0 * 10 / (n - 1))))) < 0.01);
    QVERIFY(panel.profilePlot()->title().contains("Li"));
    // And the table lists both with the same numbers.
    QTableWidget* t = panel.toolTable()->table();
    QCOMPARE(t->rowCount(), 2);
    QCOMPARE(t->item(0, ThermalToolTable::Mean)->text(), QString::number(want.mean(), 'f', 2));
    QCOMPARE(t->item(0, ThermalToolTable::Area)->text(), QString::number(120 * 90));
  }

  void spotAndPolygonOnTheRealFrame() {
    Real r;
    ThermalView v;
    v.setRadiometry(r.fff.radiometry());
    v.setFrame(r.frame);
    const int spot = v.addTool(ImageTool::spot(321.5, 257.5, 3));
    Stats sp;
    for (int y = 256; y <= 258; ++y)
      for (int x = 320; x <= 322; ++x) sp.add(r.c(x, y));
    QCOMPARE(v.tool(spot)->reading.stats.pixels, 9);
    QVERIFY(std::abs(v.tool(spot)->reading.stats.mean_k - 273.15 - sp.mean()) < 0.01);
    const double tri[6] = {100.3, 50.7, 400.1, 120.2, 180.6, 330.4};
    const int poly = v.addTool(ImageTool::polygon({{tri[0], tri[1]}, {tri[2], tri[3]}, {tri[4], tri[5]}}));
    Stats pg;
    for (int y = 0; y < 512; ++y)
      for (int x = 0; x < 640; ++x)
        if (inTriangle(x + 0.5, y + 0.5, tri)) pg.add(r.c(x, y));
    const auto& s = v.tool(poly)->reading.stats;
    QCOMPARE(s.pixels, pg.n);
    // The area in pixels is the triangle's area to within its perimeter's worth of pixels.
    const double area = 0.5 * std::abs((tri[2] - tri[0]) * (tri[5] - tri[1]) - (tri[4] - tri[0]) * (tri[3] - tri[1]));
    QVERIFY2(std::abs(s.pixels - area) < 0.02 * area, qPrintable(QString("%1 vs %2").arg(s.pixels).arg(area)));
    QVERIFY(std::abs(s.mean_k - 273.15 - pg.mean()) < 0.01);
    QVERIFY(std::abs(s.min_k - 273.15 - pg.lo) < 0.01);
    QVERIFY(std::abs(s.max_k - 273.15 - pg.hi) < 0.01);
  }

  void deltaTBetweenTwoTools() {
    Real r;
    ThermalPanel panel;
    ThermalView* v = panel.view();
    v->setRadiometry(r.fff.radiometry());
    v->setFrame(r.frame);
    const int a = v->addTool(ImageTool::box(10, 10, 30, 30));
    const int b = v->addTool(ImageTool::spot(500.5, 400.5, 1));
    Stats sa;
    for (int y = 10; y < 40; ++y)
      for (int x = 10; x < 40; ++x) sa.add(r.c(x, y));
    const double want = sa.mean() - r.c(500, 400);
    auto d = v->deltaTK(a, b);
    QVERIFY(d);
    QVERIFY2(std::abs(*d - want) < 0.01, qPrintable(QString("%1 vs %2").arg(*d).arg(want)));
    // The table's ΔT row: the two newest tools, newest first (b - a).
    QCOMPARE(panel.toolTable()->deltaA()->currentData().toInt(), b);
    QCOMPARE(panel.toolTable()->deltaB()->currentData().toInt(), a);
    QVERIFY2(panel.toolTable()->deltaLabel()->text().contains(QString::number(-want, 'f', 2)),
             qPrintable(panel.toolTable()->deltaLabel()->text()));
  }

  void perToolEmissivityAndReflectedTemperature() {
    Real r;
    ThermalPanel panel;
    ThermalView* v = panel.view();
    v->setRadiometry(r.fff.radiometry());
    v->setFrame(r.frame);
    const int id = v->addTool(ImageTool::spot(300.5, 200.5, 1));
    const double cam = v->tool(id)->reading.stats.mean_k;
    QVERIFY(std::abs(cam - 273.15 - r.c(300, 200)) < 0.01);
    // Through the table, as a user types it: emissivity 0.80, reflected -10 C.
    QTableWidget* t = panel.toolTable()->table();
    t->item(0, ThermalToolTable::Emissivity)->setText("0.80");
    t->item(0, ThermalToolTable::Reflected)->setText("-10");
    const double now = v->tool(id)->reading.stats.mean_k;
    const double want = r.c(300, 200, 0.80, -10.0) + 273.15;
    QVERIFY2(std::abs(now - want) < 0.01, qPrintable(QString("%1 vs %2").arg(now).arg(want)));
    // Direction: a lower emissivity moves the reading away from the reflected temperature (the surface's
    // own emission counts for more); here it is warmer than -10 C, so it reads warmer than before.
    QVERIFY(want - 273.15 > -10.0);
    QVERIFY2(now > cam + 0.5, qPrintable(QString("%1 %2").arg(now).arg(cam)));
    // The other tools keep the camera's parameters.
    const int other = v->addTool(ImageTool::spot(300.5, 200.5, 1));
    QVERIFY(std::abs(v->tool(other)->reading.stats.mean_k - cam) < 1e-6);
    // A rejected value leaves the tool as it was.
    t->item(0, ThermalToolTable::Emissivity)->setText("1.7");
    QVERIFY(std::abs(*v->tool(id)->tool.object.emissivity - 0.80) < 1e-9);
    QCOMPARE(t->item(0, ThermalToolTable::Emissivity)->text(), QString("0.80"));
  }

  void toolsSurviveAFrameChange() {
    Real r;
    ThermalView v;
    v.setRadiometry(r.fff.radiometry());
    v.setFrame(r.frame);
    const int box = v.addTool(ImageTool::box(50, 60, 20, 10));
    const int line = v.addTool(ImageTool::line({5.5, 5.5}, {100.5, 5.5}));
    const double before = v.tool(box)->reading.stats.mean_k;
    // The next frame: the scene 40 counts warmer.
    auto next = std::make_shared<ThermalFrame>(r.fff.raw);
    for (auto& c : next->counts) c = std::uint16_t(c + 40);
    QSignalSpy changed(&v, &ThermalView::regionsChanged);
    v.setFrame(next);
    QVERIFY(changed.count() >= 1);
    QCOMPARE(v.tools().size(), std::size_t(2));
    QCOMPARE(v.tool(box)->tool.points[0].x, 50.0);
    Stats want;
    for (int y = 60; y < 70; ++y)
      for (int x = 50; x < 70; ++x) want.add(kelvinOf(r.fff.raw.at(x, y) + 40));
    QVERIFY(std::abs(v.tool(box)->reading.stats.mean_k - want.mean()) < 0.01);
    QVERIFY(v.tool(box)->reading.stats.mean_k > before + 0.5);
    QVERIFY(std::abs(v.tool(line)->reading.profile.temp_k[0] - kelvinOf(r.fff.raw.at(5, 5) + 40)) < 0.01);
    // No frame: readings are unknown but the tools stay.
    v.clear();
    QCOMPARE(v.tools().size(), std::size_t(2));
    QVERIFY(!v.tool(box)->measured);
  }

  void placeMoveAndDeleteWithTheMouse() {
    Real r;
    ThermalPanel panel;
    panel.resize(900, 800);
    panel.show();
    QVERIFY(QTest::qWaitForWindowExposed(&panel));
    ThermalView* v = panel.view();
    v->setRadiometry(r.fff.radiometry());
    v->setFrame(r.frame);
    auto at = [v](double x, double y) { return v->imageToWidget(QPointF(x, y)).toPoint(); };
    // Line mode: a drag is a line.
    panel.toolModeBox()->setCurrentIndex(panel.toolModeBox()->findData(int(ToolMode::Line)));
    QTest::mousePress(v, Qt::LeftButton, Qt::NoModifier, at(100.5, 100.5));
    QTest::mouseMove(v, at(300.5, 150.5));
    QTest::mouseRelease(v, Qt::LeftButton, Qt::NoModifier, at(300.5, 150.5));
    QCOMPARE(v->tools().size(), std::size_t(1));
    const ViewTool& l = v->tools().back();
    QCOMPARE(l.tool.kind, inspect::ImageToolKind::Line);
    QVERIFY(std::abs(l.tool.points[1].x - 300.5) <= 1.0);
    QVERIFY(!panel.profilePlot()->xs().empty());
    // Box mode; then Select / move drags it by 30 x 20 pixels.
    panel.toolModeBox()->setCurrentIndex(panel.toolModeBox()->findData(int(ToolMode::Box)));
    QTest::mousePress(v, Qt::LeftButton, Qt::NoModifier, at(400.5, 300.5));
    QTest::mouseMove(v, at(460.5, 340.5));
    QTest::mouseRelease(v, Qt::LeftButton, Qt::NoModifier, at(460.5, 340.5));
    QCOMPARE(v->tools().size(), std::size_t(2));
    const int box = v->tools().back().id;
    const auto p0 = v->tool(box)->tool.points[0];
    panel.toolModeBox()->setCurrentIndex(panel.toolModeBox()->findData(int(ToolMode::Move)));
    QTest::mousePress(v, Qt::LeftButton, Qt::NoModifier, at(430.5, 320.5));
    QCOMPARE(v->selectedTool(), box);
    QTest::mouseMove(v, at(460.5, 340.5));
    QTest::mouseRelease(v, Qt::LeftButton, Qt::NoModifier, at(460.5, 340.5));
    const auto p1 = v->tool(box)->tool.points[0];
    QVERIFY2(std::abs(p1.x - p0.x - 30) <= 1 && std::abs(p1.y - p0.y - 20) <= 1,
             qPrintable(QString("%1 %2").arg(p1.x - p0.x).arg(p1.y - p0.y)));
    // The moved box measures its new pixels.
    Stats want;
    for (int y = int(p1.y); y <= int(v->tool(box)->tool.points[1].y); ++y)
      for (int x = int(p1.x); x <= int(v->tool(box)->tool.points[1].x); ++x) want.add(r.c(x, y));
    QVERIFY(std::abs(v->tool(box)->reading.stats.mean_k - 273.15 - want.mean()) < 0.01);
    // Delete removes the selected tool; a right click the one under the cursor.
    QTest::keyClick(v, Qt::Key_Delete);
    QCOMPARE(v->tools().size(), std::size_t(1));
    QTest::mouseClick(v, Qt::RightButton, Qt::NoModifier, at(200.5, 125.5));
    QCOMPARE(v->tools().size(), std::size_t(0));
    QCOMPARE(panel.toolTable()->table()->rowCount(), 0);
    // Polygon mode: three clicks and a double click.
    panel.toolModeBox()->setCurrentIndex(panel.toolModeBox()->findData(int(ToolMode::Polygon)));
    for (auto [x, y] : {std::pair{100.0, 100.0}, {200.0, 100.0}, {150.0, 200.0}}) QTest::mouseClick(v, Qt::LeftButton, Qt::NoModifier, at(x, y));
    QTest::mouseDClick(v, Qt::LeftButton, Qt::NoModifier, at(150.0, 200.0));
    QCOMPARE(v->tools().size(), std::size_t(1));
    QCOMPARE(v->tools().back().tool.points.size(), std::size_t(3));
    QVERIFY(v->tools().back().reading.stats.pixels > 4000);  // ~ 5000 px triangle
  }

  void colourModelAutoLockedManual() {
    Real r;
    ThermalPanel panel;
    ThermalView* v = panel.view();
    ColourScaleModel* m = panel.colourModel();
    v->setRadiometry(r.fff.radiometry());
    panel.rangeBox()->setCurrentIndex(panel.rangeBox()->findData(int(RangeMode::Auto)));
    v->setFrame(r.frame);
    // Auto: the 2 / 98 % percentiles of the frame's temperatures.
    std::vector<double> all;
    for (int y = 0; y < 512; ++y)
      for (int x = 0; x < 640; ++x) all.push_back(r.c(x, y));
    std::sort(all.begin(), all.end());
    const double p2 = all[std::size_t(0.02 * (all.size() - 1))], p98 = all[std::size_t(0.98 * (all.size() - 1))];
    QVERIFY2(std::abs(v->scale().lo_k - 273.15 - p2) < 0.05, qPrintable(QString::number(v->scale().lo_k - 273.15)));
    QVERIFY(std::abs(v->scale().hi_k - 273.15 - p98) < 0.05);
    // 10 %: a narrower range.
    panel.percentileBox()->setValue(10);
    QCOMPARE(m->percentileLo(), 0.10);
    QVERIFY(v->scale().lo_k - 273.15 > p2 && v->scale().hi_k - 273.15 < p98);
    panel.percentileBox()->setValue(2);
    const double auto_lo = v->scale().lo_k, auto_hi = v->scale().hi_k;
    // Locked: a warmer frame keeps the range; Auto would follow it.
    panel.rangeBox()->setCurrentIndex(panel.rangeBox()->findData(int(RangeMode::Locked)));
    auto warm = std::make_shared<ThermalFrame>(r.fff.raw);
    for (auto& c : warm->counts) c = std::uint16_t(c + 60);
    v->setFrame(warm);
    QCOMPARE(v->scale().lo_k, auto_lo);
    QCOMPARE(v->scale().hi_k, auto_hi);
    QCOMPARE(m->lockedRangeK().first, auto_lo);
    panel.rangeBox()->setCurrentIndex(panel.rangeBox()->findData(int(RangeMode::Auto)));
    QVERIFY(v->scale().lo_k > auto_lo + 0.5);
    // Manual: the spin boxes, here the warm frame's 2-98 % range rounded outwards to 0.1 C (so the
    // histogram below spreads over its bins).
    std::vector<double> warm_c;
    for (int y = 0; y < 512; ++y)
      for (int x = 0; x < 640; ++x) warm_c.push_back(kelvinOf(warm->at(x, y)) - 273.15);
    std::vector<double> ws = warm_c;
    std::sort(ws.begin(), ws.end());
    const double lo_c = std::floor(ws[ws.size() / 50] * 10) / 10, hi_c = std::ceil(ws[ws.size() * 49 / 50] * 10) / 10;
    panel.rangeBox()->setCurrentIndex(panel.rangeBox()->findData(int(RangeMode::Fixed)));
    panel.rangeLo()->setValue(lo_c);
    panel.rangeHi()->setValue(hi_c);
    QVERIFY(std::abs(v->scale().lo_k - 273.15 - lo_c) < 1e-9);
    QVERIFY(std::abs(v->scale().hi_k - 273.15 - hi_c) < 1e-9);
    QCOMPARE(m->fixedRangeK()->second, hi_c + 273.15);
    // The histogram beside the bar counts the shown (warm) frame over that range, in 48 bins.
    std::vector<long> want(48, 0);
    for (double c : warm_c)
      if (c >= lo_c && c <= hi_c) ++want[std::size_t(std::min(47, int((c - lo_c) / (hi_c - lo_c) * 48)))];
    QCOMPARE(int(v->histogram().size()), 48);
    long total = 0, want_total = 0, off = 0, used = 0;
    for (int i = 0; i < 48; ++i) {
      total += v->histogram()[std::size_t(i)];
      want_total += want[std::size_t(i)];
      off += std::abs(v->histogram()[std::size_t(i)] - want[std::size_t(i)]);
      used += want[std::size_t(i)] > 0;
    }
    QVERIFY2(used >= 20, qPrintable(QString::number(used)));
    QVERIFY(want_total > 0.9 * 640 * 512);
    QVERIFY2(std::abs(total - want_total) <= want_total / 1000, qPrintable(QString("%1 vs %2").arg(total).arg(want_total)));
    QVERIFY2(off <= want_total / 100, qPrintable(QString::number(off)));  // float vs double at bin edges only
    // The palette combo drives the model and the view.
    panel.paletteBox()->setCurrentText("grey");
    QCOMPARE(m->colormap(), Colormap::Grey);
    QCOMPARE(v->colormap(), Colormap::Grey);
  }

  void toolsPlacedBeforeOpeningAreMeasuredOnThePlayedFrame() {
    // The real playback path: the .fff opened in the window (SessionSource, playback worker, composed image).
    Real r;
    MainWindow w;
    w.resize(1200, 800);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    ThermalView* v = w.thermalView();
    v->clearTools();
    const int box = v->addTool(ImageTool::box(300, 200, 40, 30));
    QVERIFY(!v->tool(box)->measured);
    w.openPath(QString::fromUtf8(kFff));
    QVERIFY(QTest::qWaitFor([&] { return v->frame() && v->tool(box)->measured; }, 20000));
    Stats want;
    for (int y = 200; y < 230; ++y)
      for (int x = 300; x < 340; ++x) want.add(r.c(x, y));
    QVERIFY2(std::abs(v->tool(box)->reading.stats.mean_k - 273.15 - want.mean()) < 0.01,
             qPrintable(QString::number(v->tool(box)->reading.stats.mean_k - 273.15)));
    QCOMPARE(w.thermalPanel()->toolTable()->table()->rowCount(), 1);
  }

  void isothermReachesBothViews() {
    Real r;
    MainWindow w;
    w.resize(1200, 800);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    ThermalPanel* panel = w.thermalPanel();
    ThermalView* v = w.thermalView();
    // The settings an earlier test saved: back to iron (a grey palette is all grey) and Auto.
    panel->paletteBox()->setCurrentText("iron");
    panel->rangeBox()->setCurrentIndex(panel->rangeBox()->findData(int(RangeMode::Auto)));
    v->setRadiometry(r.fff.radiometry());
    v->setFrame(r.frame);
    // Above the frame's median: the colder half goes grey.
    std::vector<double> all;
    for (int y = 0; y < 512; ++y)
      for (int x = 0; x < 640; ++x) all.push_back(r.c(x, y));
    std::vector<double> sorted = all;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double median = sorted[sorted.size() / 2];
    panel->isothermLo()->setValue(std::round(median * 10) / 10);
    panel->isothermBox()->setCurrentIndex(panel->isothermBox()->findData(int(IsothermMode::Above)));
    const double lo_k = std::round(median * 10) / 10 + 273.15;
    QCOMPARE(v->scale().isotherm.mode, IsothermMode::Above);
    QVERIFY(std::abs(v->scale().isotherm.lo_k - lo_k) < 1e-9);
    QCOMPARE(w.mapView()->colorScale().isotherm.mode, IsothermMode::Above);
    QVERIFY(std::abs(w.mapView()->colorScale().isotherm.lo_k - lo_k) < 1e-9);
    // In the image: pixels below the band are grey, the band keeps iron's colours (never grey).
    const QImage& img = v->composedImage();
    int grey_below = 0, below = 0, colour_above = 0, above = 0;
    for (int y = 0; y < 512; y += 4)
      for (int x = 0; x < 640; x += 4) {
        const QRgb c = img.pixel(x, y);
        const bool grey = qRed(c) == qGreen(c) && qGreen(c) == qBlue(c);
        if (all[std::size_t(y) * 640 + x] + 273.15 < lo_k - 0.05) {
          ++below;
          grey_below += grey;
        } else if (all[std::size_t(y) * 640 + x] + 273.15 > lo_k + 0.05) {
          ++above;
          colour_above += !grey;
        }
      }
    QVERIFY(below > 1000 && above > 1000);
    QCOMPARE(grey_below, below);
    QVERIFY2(colour_above > 0.95 * above, qPrintable(QString("%1 / %2").arg(colour_above).arg(above)));
    // Manual range and palette reach the map's scale too; Auto gives it back its own percentiles.
    panel->rangeBox()->setCurrentIndex(panel->rangeBox()->findData(int(RangeMode::Fixed)));
    panel->rangeLo()->setValue(1.0);
    panel->rangeHi()->setValue(9.0);
    QVERIFY(!w.mapView()->colorScaleAutoRange());
    QVERIFY(std::abs(w.mapView()->colorScale().hi_k - (9.0 + 273.15)) < 1e-9);
    panel->paletteBox()->setCurrentText("turbo");
    QCOMPARE(w.mapView()->colorScale().colormap, Colormap::Turbo);
    panel->rangeBox()->setCurrentIndex(panel->rangeBox()->findData(int(RangeMode::Auto)));
    QVERIFY(w.mapView()->colorScaleAutoRange());
    panel->isothermBox()->setCurrentIndex(panel->isothermBox()->findData(int(IsothermMode::Off)));
    QCOMPARE(w.mapView()->colorScale().isotherm.mode, IsothermMode::Off);
  }
};

THERMOMAP_GUI_TEST_MAIN(TestThermalTools)
#include "test_thermal_tools.moc"

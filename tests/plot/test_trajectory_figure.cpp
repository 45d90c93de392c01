// The trajectory figure, read back from its pixels: a known trajectory lands where its coordinates say, the
// top view is framed to the data at equal scale (a straight 69 m run spans the panel, it does not hug an
// edge), the axes carry tick labels in metres that were really drawn, and SVG / PDF are written (the PDF
// rendered back by poppler's pdftoppm).
#include <gtest/gtest.h>

#include <QGuiApplication>
#include <QImage>
#include <QPainter>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

#include "thermomap/io/types.h"
#include "thermomap/plot/trajectory_figure.h"

using namespace thermomap;
namespace fs = std::filesystem;

namespace {

class Figure : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!QGuiApplication::instance()) {
      qputenv("QT_QPA_PLATFORM", "offscreen");
      static int argc = 1;
      static char name[] = "test_plot";
      static char* argv[] = {name, nullptr};
      new QGuiApplication(argc, argv);
    }
  }
};

PoseTrajectory path(int n, const std::function<Vec3(double)>& f, double dt = 0.1) {
  PoseTrajectory t;
  for (int i = 0; i < n; ++i) t.push_back({i * dt, SE3(SO3(), f(double(i) / (n - 1)))});
  return t;
}

bool inked(const QImage& img, QPointF at, int r = 2, int threshold = 235) {
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx) {
      const int x = int(std::lround(at.x())) + dx, y = int(std::lround(at.y())) + dy;
      if (x < 0 || y < 0 || x >= img.width() || y >= img.height()) continue;
      const QRgb c = img.pixel(x, y);
      if (qRed(c) < threshold || qGreen(c) < threshold || qBlue(c) < threshold) return true;
    }
  return false;
}

}  // namespace

TEST_F(Figure, StraightRunIsFramedAndLandsWhereItsCoordinatesSay) {
  // 69 m along x, the estimate drifting sideways up to 0.5 m.
  const auto ref = path(300, [](double s) { return Vec3(69.0 * s, 0, 0); });
  const auto est = path(300, [](double s) { return Vec3(69.0 * s, 0.5 * s * s, 0); });
  EvalOptions eo;
  eo.alignment = TrajectoryAlignment::None;
  const EvalResult r = evaluateTrajectory(ref, est, eo);
  plot::FigureOptions o;
  plot::FigureLayout lay;
  const QImage img = plot::renderTrajectoryFigure(r, o, &lay);
  ASSERT_EQ(img.width(), 1600);
  EXPECT_EQ(lay.axis0, 0);  // x horizontal
  // Framed: start and end span at least 80 % of the panel's width, centred vertically.
  const QPointF a = lay.toPixel(0, 0), b = lay.toPixel(69, 0);
  EXPECT_GT(b.x() - a.x(), 0.8 * lay.top_view.width());
  EXPECT_TRUE(lay.top_view.contains(a) && lay.top_view.contains(b));
  EXPECT_NEAR(a.y(), lay.top_view.center().y(), 0.1 * lay.top_view.height());
  // Where the coordinates say: ink at the estimate's points, white well off the path.
  for (double s : {0.25, 0.5, 0.75}) {
    const Vec3 p(69.0 * s, 0.5 * s * s, 0);
    EXPECT_TRUE(inked(img, lay.toPixel(p.x(), p.y()), 2)) << "estimate at s=" << s;
  }
  EXPECT_FALSE(inked(img, lay.toPixel(50, 0.4 * lay.top_view.height() / lay.scale), 2, 200));
}

TEST_F(Figure, EqualScaleTickLabelsInMetresAreDrawnAndTheFrameIsThere) {
  // A 100 m x 10 m loop: its height in pixels is a tenth of its width.
  const auto ref = path(400, [](double s) {
    const double t = 4 * s;
    return t < 1 ? Vec3(100 * t, 0, 0) : t < 2 ? Vec3(100, 10 * (t - 1), 0) : t < 3 ? Vec3(100 * (3 - t), 10, 0)
                                                                                      : Vec3(0, 10 * (4 - t), 0);
  });
  const EvalResult r = evaluateTrajectory(ref, ref, {});
  plot::FigureLayout lay;
  const QImage img = plot::renderTrajectoryFigure(r, {}, &lay);
  const QPointF p00 = lay.toPixel(0, 0), p10 = lay.toPixel(100, 0), p01 = lay.toPixel(0, 10);
  EXPECT_NEAR((p00.y() - p01.y()) / (p10.x() - p00.x()), 0.1, 1e-9);
  EXPECT_TRUE(inked(img, lay.toPixel(50, 10)));  // the top edge of the loop
  // Tick labels: numbers in metres, each box holding drawn text, outside the plot area.
  ASSERT_GE(lay.tick_labels.size(), 6u);
  int metres = 0;
  for (std::size_t i = 0; i < lay.tick_labels.size(); ++i) {
    const QString& s = lay.tick_labels[i];
    EXPECT_TRUE(s.endsWith(" m")) << s.toStdString();
    metres += s.endsWith(" m");
    bool ok = false;
    s.left(s.size() - 2).toDouble(&ok);
    EXPECT_TRUE(ok) << s.toStdString();
    const QRectF box = lay.tick_label_boxes[i];
    EXPECT_FALSE(lay.top_view.intersects(box.adjusted(2, 2, -2, -2))) << s.toStdString();
    int dark = 0;
    for (int y = int(box.top()); y < int(box.bottom()); ++y)
      for (int x = int(box.left()); x < int(box.right()); ++x)
        dark += qGray(img.pixel(x, y)) < 128;
    EXPECT_GT(dark, 8) << "no text drawn for " << s.toStdString();
  }
  EXPECT_GE(metres, 6);
  // "100 m" is among the horizontal ticks, at x = 100 m (the label centred under its tick).
  bool hundred = false;
  for (std::size_t i = 0; i < lay.tick_labels.size(); ++i)
    if (lay.tick_labels[i] == "100 m") {
      hundred = true;
      EXPECT_NEAR(lay.tick_label_boxes[i].center().x(), p10.x(), 1.0);
    }
  EXPECT_TRUE(hundred);
  // The frame: dark along the top view's edges.
  int edge = 0, n = 0;
  for (double t = 0.05; t < 0.95; t += 0.05, ++n)
    edge += qGray(img.pixel(int(lay.top_view.left() + t * lay.top_view.width()), int(std::lround(lay.top_view.bottom())))) < 100;
  EXPECT_GE(edge, n - 2);
}

TEST_F(Figure, SvgAndPdfAreWrittenAndPdfRendersBack) {
  const auto ref = path(100, [](double s) { return Vec3(20 * std::cos(6.28 * s), 20 * std::sin(6.28 * s), 0); });
  const EvalResult r = evaluateTrajectory(ref, ref, {});
  const fs::path dir = fs::temp_directory_path() / ("thermomap_test_plot_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  plot::writeTrajectoryFigure((dir / "f.svg").string(), r, {});
  plot::writeTrajectoryFigure((dir / "f.pdf").string(), r, {});
  plot::writeTrajectoryFigure((dir / "f.png").string(), r, {});
  std::ifstream svg(dir / "f.svg");
  std::string s((std::istreambuf_iterator<char>(svg)), {});
  EXPECT_NE(s.find("<svg"), std::string::npos);
  EXPECT_NE(s.find("APE [m]"), std::string::npos);  // text stays text in the SVG
  const std::string cmd = "pdftoppm -r 36 -png -singlefile '" + (dir / "f.pdf").string() + "' '" + (dir / "back").string() + "'";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  QImage back(QString::fromStdString((dir / "back.png").string()));
  ASSERT_FALSE(back.isNull());
  EXPECT_NEAR(double(back.width()) / back.height(), 2.0, 0.05);
  int dark = 0;
  for (int y = 0; y < back.height(); ++y)
    for (int x = 0; x < back.width(); ++x) dark += qGray(back.pixel(x, y)) < 128;
  EXPECT_GT(dark, 200);
  EXPECT_THROW(plot::writeTrajectoryFigure((dir / "f.bmpx").string(), r, {}), InputError);
  fs::remove_all(dir);
}

TEST(NiceTicks, OneTwoFiveSteps) {
  EXPECT_EQ(plot::niceTicks(0, 69, 6), (std::vector<double>{0, 10, 20, 30, 40, 50, 60}));
  const auto t = plot::niceTicks(-0.013, 0.047, 5);
  ASSERT_GE(t.size(), 4u);
  EXPECT_NEAR(t[1] - t[0], 0.01, 1e-12);
}

// A loops.csv (as core/loop's LoopCloser::writeLoopsCsv writes it): the loops are found by their keyframe stamps
// and drawn between the two keyframes' positions, through the alignment; a foreign file is refused by line.
TEST_F(Figure, LoopEdgesFromARunsCsvAreDrawnWhereTheKeyframesAre) {
  // A 40 m x 20 m rectangle driven once; the estimate is the reference shifted by (5, -3) m: the SE(3)
  // alignment moves it back, and so must the loop edges.
  const auto ref = path(401, [](double s) {
    const double t = 4 * s;
    return t < 1 ? Vec3(40 * t, 0, 0) : t < 2 ? Vec3(40, 20 * (t - 1), 0) : t < 3 ? Vec3(40 * (3 - t), 20, 0)
                                                                                      : Vec3(0, 20 * (4 - t), 0);
  });
  PoseTrajectory est = ref;
  for (auto& p : est) p.pose = SE3(SO3(), p.pose.translation() + Vec3(5, -3, 0));
  const fs::path dir = fs::temp_directory_path() / ("thermomap_test_plot_loops_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  {
    std::ofstream f(dir / "loops.csv");
    f << "current_kf,candidate_kf,current_stamp_s,candidate_stamp_s,tx,ty,tz,qx,qy,qz,qw,cross_error,"
         "a_cur_to_cand,b_cur_to_cand,a_cand_to_cur,b_cand_to_cur,score,normalised_score,common_words\n";
    // Stamp 15.0 s (pose 150: x = 40, y = 10) to stamp 35.0 s (pose 350: x = 0, y = 10): across the rectangle.
    f << "150,350,15.000000000,35.000000000,0,0,0,0,0,0,1,0.01,1,0,1,0,0.3,0.9,40\n";
    f << "10,20,99.000000000,98.000000000,0,0,0,0,0,0,1,0.01,1,0,1,0,0.3,0.9,40\n";  // not in the trajectory
  }
  const auto edges = plot::loopEdgesFromCsv((dir / "loops.csv").string(), est);
  ASSERT_EQ(edges.size(), 1u);
  EXPECT_NEAR((edges[0].first - Vec3(45, 7, 0)).norm(), 0, 1e-9);
  EXPECT_NEAR((edges[0].second - Vec3(5, 7, 0)).norm(), 0, 1e-9);
  const EvalResult r = evaluateTrajectory(ref, est, {});
  plot::FigureOptions o;
  o.loop_edges = edges;
  plot::FigureLayout lay;
  const QImage img = plot::renderTrajectoryFigure(r, o, &lay);
  // Magenta at the middle of the edge, in the reference's frame (20, 10), and nothing at the unaligned (25, 7).
  auto magenta = [&](QPointF at) {
    for (int dy = -2; dy <= 2; ++dy)
      for (int dx = -2; dx <= 2; ++dx) {
        const QRgb c = img.pixel(int(at.x()) + dx, int(at.y()) + dy);
        if (qRed(c) > 150 && qBlue(c) > 150 && qGreen(c) < 100) return true;
      }
    return false;
  };
  EXPECT_TRUE(magenta(lay.toPixel(20, 10)));
  EXPECT_FALSE(magenta(lay.toPixel(25, 7)));
  const QImage without = plot::renderTrajectoryFigure(r, {});
  EXPECT_FALSE([&] {
    const QPointF at = lay.toPixel(20, 10);
    const QRgb c = without.pixel(int(at.x()), int(at.y()));
    return qRed(c) > 150 && qBlue(c) > 150 && qGreen(c) < 100;
  }());
  {
    std::ofstream f(dir / "bad.csv");
    f << "current_kf,candidate_kf,current_stamp_s,candidate_stamp_s,tx\n1,2,abc,3.0,0\n";
  }
  try {
    plot::loopEdgesFromCsv((dir / "bad.csv").string(), est);
    ADD_FAILURE() << "a bad stamp was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv: line 2"), std::string::npos) << e.what();
  }
  {
    std::ofstream f(dir / "foreign.csv");
    f << "a,b,c\n";
  }
  EXPECT_THROW(plot::loopEdgesFromCsv((dir / "foreign.csv").string(), est), InputError);
  EXPECT_THROW(plot::loopEdgesFromCsv((dir / "missing.csv").string(), est), InputError);
  fs::remove_all(dir);
}

// Without ground truth the path is drawn alone, in one colour: no APE colour bar, and the title says so.
TEST_F(Figure, WithoutGroundTruthThePathIsDrawnAloneAndSaysSo) {
  const auto est = path(200, [](double s) { return Vec3(30 * s, 10 * s * s, 0); });
  const EvalResult r = trajectoryWithoutReference(est);
  EXPECT_NEAR(r.path_length_m, 32.1, 0.2);  // the integral of |(30, 20 s)| over [0, 1]
  EXPECT_TRUE(r.ref_positions.empty());
  plot::FigureLayout lay;
  const QImage img = plot::renderTrajectoryFigure(r, {}, &lay);
  EXPECT_TRUE(inked(img, lay.toPixel(15, 2.5)));
  // The colour bar's place stays white.
  int coloured = 0;
  for (int y = int(lay.colour_bar.top()) + 2; y < int(lay.colour_bar.bottom()) - 2; y += 4)
    coloured += qGray(img.pixel(int(lay.colour_bar.center().x()), y)) < 235;
  EXPECT_EQ(coloured, 0);
  // Tick labels in metres as with a reference.
  ASSERT_GE(lay.tick_labels.size(), 4u);
  for (const auto& s : lay.tick_labels) EXPECT_TRUE(s.endsWith(" m")) << s.toStdString();
  const fs::path dir = fs::temp_directory_path() / ("thermomap_test_plot_noref_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  plot::writeTrajectoryFigure((dir / "f.svg").string(), r, {});
  std::ifstream svg(dir / "f.svg");
  const std::string s((std::istreambuf_iterator<char>(svg)), {});
  EXPECT_NE(s.find("no ground truth"), std::string::npos);
  EXPECT_EQ(s.find("APE [m]<"), std::string::npos);
  fs::remove_all(dir);
}

// The axes module on its own: the histogram's bars stand where their values are and its ticks are in the
// caller's units (kelvin data labelled in degrees C).
TEST_F(Figure, HistogramBarsAndTicksAreWhereTheirValuesSay) {
  QImage img(800, 400, QImage::Format_RGB32);
  img.fill(Qt::white);
  QPainter p(&img);
  const QRectF rect(80, 20, 700, 330);
  std::vector<std::size_t> counts(10, 0);
  counts[7] = 100;  // 290.15 + 7.5 * 1 K = 24.5 C
  counts[2] = 50;
  plot::paintHistogram(p, rect, counts, 283.15, 293.15, [](double) { return QColor(200, 0, 0); },
                       [](double k) { return k - 273.15; }, "temperature", "points");
  p.end();
  auto red = [&](double x, double y) {
    const QRgb c = img.pixel(int(x), int(y));
    return qRed(c) > 150 && qGreen(c) < 60;
  };
  const double bin = rect.width() / 10;
  EXPECT_TRUE(red(rect.left() + 7.5 * bin, rect.bottom() - 0.5 * rect.height() / 1.05));
  EXPECT_TRUE(red(rect.left() + 2.5 * bin, rect.bottom() - 0.2 * rect.height()));
  EXPECT_FALSE(red(rect.left() + 2.5 * bin, rect.bottom() - 0.6 * rect.height()));  // 50 of 100: half as high
  EXPECT_FALSE(red(rect.left() + 5.5 * bin, rect.bottom() - 3));                    // an empty bin
  const auto t = plot::niceTicks(10, 20, 5);
  ASSERT_EQ(t.size(), 6u);
  EXPECT_DOUBLE_EQ(t.front(), 10);
  EXPECT_EQ(plot::tickLabel(-0.0000001, 0.5), "0.0");
}

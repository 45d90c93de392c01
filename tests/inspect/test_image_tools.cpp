// Measurement tools on a raw frame: the pixels each tool covers, min / max / mean / area, a line's profile,
// ΔT, per-tool emissivity and reflected temperature (Planck camera: raw space; temperature-linear camera:
// band radiance), the histogram and the CLI's tool syntax. Expected values are computed here from the
// counts and the formulas, not through the functions under test.
#include <gtest/gtest.h>

#include <cmath>

#include "thermomap/inspect/image_tools.h"

using namespace thermomap;
using namespace thermomap::inspect;

namespace {
constexpr int W = 160, H = 128;
ThermalFrame ramp() {
  ThermalFrame f;
  f.width = W;
  f.height = H;
  f.counts.resize(W * H);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) f.counts[y * W + x] = std::uint16_t(7000 + x + 2 * y);
  return f;
}
Radiometry tlinear() {
  Radiometry r;
  r.mode = Radiometry::Mode::TemperatureLinear;
  r.kelvin_per_count = 0.04;
  r.offset_k = 0;
  return r;
}
double K(int x, int y) { return (7000 + x + 2 * y) * 0.04; }

Radiometry duoProR() {  // the Duo Pro R's constants (shared/data/thermal/flirpy_duo_pro_r_frame_exif.txt)
  Radiometry r;
  r.mode = Radiometry::Mode::Planck;
  r.planck = {364058, 1428, 1, -228, 1};
  r.emissivity = 0.94;
  r.reflected_temp_k = 293.15;
  return r;
}
// T = B / ln(R1 / (R2 (S_obj + O)) + F), S_obj = (S - (1 - e) S_refl) / e, S_refl = R1 / (R2 (exp(B/T_r) - F)) - O.
double planckK(double counts, double e, double refl_k) {
  const double R1 = 364058, B = 1428, F = 1, O = -228, R2 = 1;
  const double s_refl = R1 / (R2 * (std::exp(B / refl_k) - F)) - O;
  const double s_obj = (counts - (1 - e) * s_refl) / e;
  return B / std::log(R1 / (R2 * (s_obj + O)) + F);
}
}  // namespace

TEST(ImageTools, BoxCoversItsPixelsAndGivesMinMaxMean) {
  const ThermalFrame f = ramp();
  const ToolReading r = measureTool(f, tlinear(), ImageTool::box(10, 20, 20, 15));
  EXPECT_EQ(r.stats.pixels, 20 * 15);
  EXPECT_NEAR(r.stats.min_k, K(10, 20), 1e-3);
  EXPECT_NEAR(r.stats.max_k, K(29, 34), 1e-3);
  EXPECT_NEAR(r.stats.mean_k, 0.5 * (K(10, 20) + K(29, 34)), 1e-3);
  EXPECT_DOUBLE_EQ(r.stats.min_at.x, 10.5);
  EXPECT_DOUBLE_EQ(r.stats.max_at.y, 34.5);
  // Clipped at the border: only the pixels inside count.
  EXPECT_EQ(measureTool(f, tlinear(), ImageTool::box(150, 120, 20, 20)).stats.pixels, 10 * 8);
}

TEST(ImageTools, SpotIsASquareAroundItsPixel) {
  const ThermalFrame f = ramp();
  const ToolReading three = measureTool(f, tlinear(), ImageTool::spot(50.5, 40.5));
  EXPECT_EQ(three.stats.pixels, 9);
  EXPECT_NEAR(three.stats.mean_k, K(50, 40), 1e-3);
  EXPECT_NEAR(three.stats.max_k, K(51, 41), 1e-3);
  const ToolReading one = measureTool(f, tlinear(), ImageTool::spot(50.9, 40.1, 1));
  EXPECT_EQ(one.stats.pixels, 1);
  EXPECT_NEAR(one.stats.mean_k, K(50, 40), 1e-3);
}

TEST(ImageTools, PolygonTakesThePixelsWhoseCentreIsInside) {
  const ThermalFrame f = ramp();
  // Right triangle (0,0) (20.2,0) (0,20.2): centre (x+.5, y+.5) inside when x + y + 1 < 20.2, i.e. x + y <= 19.
  const ToolReading r = measureTool(f, tlinear(), ImageTool::polygon({{0, 0}, {20.2, 0}, {0, 20.2}}));
  int n = 0;
  double sum = 0, hi = 0;
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x + y <= 19; ++x) {
      ++n;
      sum += K(x, y);
      hi = std::max(hi, K(x, y));
    }
  EXPECT_EQ(n, 210);
  EXPECT_EQ(r.stats.pixels, n);
  EXPECT_NEAR(r.stats.mean_k, sum / n, 1e-3);
  EXPECT_NEAR(r.stats.max_k, hi, 1e-3);
  EXPECT_NEAR(r.stats.min_k, K(0, 0), 1e-3);
  // A concave polygon (an L): a 10x10 square minus its 5x5 top-right quarter = 75 pixels.
  const ToolReading l =
      measureTool(f, tlinear(), ImageTool::polygon({{30, 30}, {35, 30}, {35, 35}, {40, 35}, {40, 40}, {30, 40}}));
  EXPECT_EQ(l.stats.pixels, 75);
}

TEST(ImageTools, LineProfileOneSamplePerPixel) {
  const ThermalFrame f = ramp();
  const ToolReading r = measureTool(f, tlinear(), ImageTool::line({10.5, 20.5}, {40.5, 20.5}));
  ASSERT_EQ(r.profile.temp_k.size(), 31u);
  for (int i = 0; i <= 30; ++i) {
    EXPECT_NEAR(r.profile.temp_k[i], K(10 + i, 20), 1e-3) << i;
    EXPECT_NEAR(r.profile.distance_px[i], i, 1e-9);
  }
  EXPECT_EQ(r.stats.pixels, 31);
  EXPECT_NEAR(r.stats.max_k, K(40, 20), 1e-3);
  // Diagonal: 45 degrees, length 20 sqrt 2 -> 29 samples, each on the diagonal pixel nearest to it.
  const ToolReading d = measureTool(f, tlinear(), ImageTool::line({0.5, 0.5}, {20.5, 20.5}));
  ASSERT_EQ(d.profile.temp_k.size(), 29u);
  EXPECT_NEAR(d.profile.temp_k.front(), K(0, 0), 1e-3);
  EXPECT_NEAR(d.profile.temp_k.back(), K(20, 20), 1e-3);
  EXPECT_NEAR(d.profile.distance_px.back(), 20 * std::sqrt(2.0), 1e-9);
  // A line leaving the frame: samples outside are NaN and do not count.
  const ToolReading out = measureTool(f, tlinear(), ImageTool::line({150.5, 5.5}, {169.5, 5.5}));
  EXPECT_EQ(out.stats.pixels, 10);
  EXPECT_TRUE(std::isnan(out.profile.temp_k.back()));
}

TEST(ImageTools, DeltaTIsTheDifferenceOfTheMeans) {
  const ThermalFrame f = ramp();
  const ToolReading a = measureTool(f, tlinear(), ImageTool::spot(100.5, 100.5, 1));
  const ToolReading b = measureTool(f, tlinear(), ImageTool::spot(20.5, 10.5, 1));
  EXPECT_NEAR(deltaTK(a, b), K(100, 100) - K(20, 10), 1e-3);
  EXPECT_NEAR(deltaTK(b, a), -(K(100, 100) - K(20, 10)), 1e-3);
}

TEST(ImageTools, EmissivityOfAPlanckCameraIsAppliedInRawSpace) {
  ThermalFrame f;
  f.width = 4;
  f.height = 1;
  f.counts = {2600, 2681, 2700, 2900};
  ImageTool t = ImageTool::box(0, 0, 4, 1);
  const ToolReading camera = measureTool(f, duoProR(), t);  // the camera's e = 0.94, 20 C
  double sum = 0;
  for (auto c : f.counts) sum += planckK(c, 0.94, 293.15);
  EXPECT_NEAR(camera.stats.mean_k, sum / 4, 2e-3);
  t.object.emissivity = 0.80;
  t.object.reflected_temp_k = 263.15;  // a cold sky reflected
  const ToolReading low = measureTool(f, duoProR(), t);
  sum = 0;
  for (auto c : f.counts) sum += planckK(c, 0.80, 263.15);
  EXPECT_NEAR(low.stats.mean_k, sum / 4, 2e-3);
  // Lower emissivity with a colder reflection: the object is warmer than the camera's default reading.
  EXPECT_GT(low.stats.mean_k, camera.stats.mean_k + 1.0);
}

TEST(ImageTools, EmissivityOfATemperatureLinearCameraUsesBandRadiance) {
  const ThermalFrame f = ramp();
  ImageTool t = ImageTool::spot(80.5, 60.5, 1);
  t.object.emissivity = 0.9;
  t.object.reflected_temp_k = 273.15;
  const double app = K(80, 60);
  const double B = 14387.77 / 10.0;
  auto S = [B](double k) { return 1.0 / (std::exp(B / k) - 1.0); };
  const double s_obj = (S(app) - 0.1 * S(273.15)) / 0.9;
  const double expect = B / std::log(1.0 + 1.0 / s_obj);
  const ToolReading r = measureTool(f, tlinear(), t);
  EXPECT_NEAR(r.stats.mean_k, expect, 2e-3);
  EXPECT_GT(r.stats.mean_k, app);  // a warm surface reads cooler than it is at e < 1
  // Reflected temperature alone changes nothing on a black body.
  ImageTool bb = ImageTool::spot(80.5, 60.5, 1);
  bb.object.reflected_temp_k = 200;
  EXPECT_NEAR(measureTool(f, tlinear(), bb).stats.mean_k, app, 1e-3);
}

TEST(ImageTools, HistogramCountsTheValuesInRange) {
  const float v[] = {1.f, 1.5f, 2.f, 2.9f, 3.f, 5.f, NAN};
  const auto h = temperatureHistogram(v, 7, 1.0, 3.0, 2);
  ASSERT_EQ(h.size(), 2u);
  EXPECT_EQ(h[0], 2);  // 1, 1.5
  EXPECT_EQ(h[1], 3);  // 2, 2.9, 3 (the top edge is in the last bin)
}

TEST(ImageTools, ParsesTheCliSyntaxAndNamesBadInput) {
  const ImageTool b = parseImageTool(ImageToolKind::Box, "10,20,30,40", "--box");
  EXPECT_EQ(toolPixels(b, W, H).size(), 1200u);
  const ImageTool s = parseImageTool(ImageToolKind::Spot, "5,6", "--spot");
  EXPECT_DOUBLE_EQ(s.points[0].x, 5.5);
  EXPECT_EQ(parseImageTool(ImageToolKind::Polygon, "0,0,10,0,0,10", "--polygon").points.size(), 3u);
  EXPECT_EQ(parseImageTool(ImageToolKind::Line, "0,0,10,0", "--line").points[1].x, 10.5);
  try {
    parseImageTool(ImageToolKind::Box, "10,20,x,40", "--box");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--box '10,20,x,40'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parseImageTool(ImageToolKind::Box, "10,20,0,40", "--box"), InputError);
  EXPECT_THROW(parseImageTool(ImageToolKind::Polygon, "0,0,1,1", "--polygon"), InputError);
  EXPECT_THROW(parseImageTool(ImageToolKind::Spot, "1,1,2", "--spot"), InputError);  // even size
  ImageTool e = ImageTool::box(0, 0, 2, 2);
  e.object.emissivity = 1.5;
  EXPECT_THROW(measureTool(ramp(), tlinear(), e), InputError);
}

#include "thermomap/inspect/tool_patch.h"

TEST(ToolPatch, TheBoxOnAKeyframeIsThePatchOfWallItSees) {
  // A wall 5 m in front of the camera (points every 5 cm), a second wall 3 m behind it (hidden), and the camera
  // moved to (1, 0, 0) looking along +z. fx = fy = 400, centre (320, 256).
  PinholeRadTan cam;
  cam.fx = cam.fy = 400;
  cam.cx = 320;
  cam.cy = 256;
  std::vector<Eigen::Vector3f> pts;
  for (int iy = -40; iy <= 40; ++iy)
    for (int ix = -60; ix <= 60; ++ix) {
      pts.emplace_back(1.0f + ix * 0.05f, iy * 0.05f, 5.0f);
      pts.emplace_back(1.0f + ix * 0.05f, iy * 0.05f, 8.0f);
    }
  const SE3 T_world_cam = SE3::fromXYZRPY(1, 0, 0, 0, 0, 0);
  // Box of pixels [320, 400) x [256, 296): the front wall's x in [0, 1) m, y in [0, 0.5) m relative to the axis.
  const ImageTool box = ImageTool::box(320, 256, 80, 40);
  const auto patch = pointsSeenByTool(pts, T_world_cam, cam, box);
  int want = 0;
  for (const auto& p : pts) {
    if (p.z() != 5.0f) continue;
    const double u = 400 * (p.x() - 1.0) / 5 + 320 + 0.5, v = 400 * p.y() / 5 + 256 + 0.5;
    want += u >= 320 && u < 400 && v >= 256 && v < 296;
  }
  EXPECT_GT(want, 100);
  EXPECT_EQ(int(patch.size()), want);
  for (const auto& p : patch) {
    EXPECT_FLOAT_EQ(p.xyz.z(), 5.0f);  // never the hidden wall
    EXPECT_NEAR(p.depth_m, 5.0, 1e-4);
    EXPECT_GE(p.at.x, 320);
    EXPECT_LT(p.at.x, 400);
  }
  // Without the front wall the same box sees the back one.
  std::vector<Eigen::Vector3f> back;
  for (const auto& p : pts)
    if (p.z() == 8.0f) back.push_back(p);
  const auto far = pointsSeenByTool(back, T_world_cam, cam, box);
  ASSERT_FALSE(far.empty());
  EXPECT_FLOAT_EQ(far.front().xyz.z(), 8.0f);
}

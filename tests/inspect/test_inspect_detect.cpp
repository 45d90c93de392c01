// Detection on painted walls: a raster with a gradient, texture, noise and optical blur, and patches of known
// area and contrast; the detector must find exactly the patches above threshold and area, with their areas,
// centroids and contrasts.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "thermomap/inspect/anomaly.h"
#include "thermomap/inspect/truth.h"

using namespace thermomap;
using namespace thermomap::inspect;

namespace {

struct Patch {
  double u, v, su, sv, dk;  // centre and size in metres, disc when sv == 0
  double area() const { return sv > 0 ? su * sv : M_PI * 0.25 * su * su; }
  bool inside(double x, double y) const {
    if (sv > 0) return std::abs(x - u) <= su / 2 && std::abs(y - v) <= sv / 2;
    return std::hypot(x - u, y - v) <= su / 2;
  }
};

// A smooth gaussian contrast, as the simulator's random wet patches and warm areas: dk * exp(-r^2 / 2 sigma^2).
struct Blob {
  double u, v, sigma, dk;
};

// A 6 x 3 m wall at 5 cm: 18 C, +0.4 K/m upwards, smooth texture 0.3 K, 0.08 K noise, blurred (sigma 1 cell).
SurfaceGrid paintedWall(const std::vector<Patch>& patches, double nan_fraction = 0.0, unsigned seed = 7,
                        const std::vector<Blob>& blobs = {}) {
  SurfaceGrid g;
  g.cell_m = 0.05;
  g.width = 120;
  g.height = 60;
  g.origin = Vec3(10, 5, 0);
  g.u = Vec3::UnitX();
  g.v = Vec3::UnitZ();
  g.normal = -Vec3::UnitY();
  std::vector<double> t(std::size_t(g.width) * g.height);
  for (int j = 0; j < g.height; ++j)
    for (int i = 0; i < g.width; ++i) {
      const double x = (i + 0.5) * g.cell_m, y = (j + 0.5) * g.cell_m;
      double k = 291.15 + 0.4 * y + 0.3 * std::sin(x * 1.3) * std::cos(y * 0.9);
      for (const auto& p : patches)
        if (p.inside(x, y)) k += p.dk;
      for (const auto& b : blobs)
        k += b.dk * std::exp(-0.5 * (std::pow(x - b.u, 2) + std::pow(y - b.v, 2)) / (b.sigma * b.sigma));
      t[g.index(i, j)] = k;
    }
  // Optical blur: separable Gaussian, sigma one cell.
  const double w[5] = {0.054, 0.242, 0.399, 0.242, 0.054};
  std::vector<double> tmp = t;
  for (int j = 0; j < g.height; ++j)
    for (int i = 0; i < g.width; ++i) {
      double s = 0, ws = 0;
      for (int d = -2; d <= 2; ++d)
        if (i + d >= 0 && i + d < g.width) s += w[d + 2] * t[g.index(i + d, j)], ws += w[d + 2];
      tmp[g.index(i, j)] = s / ws;
    }
  for (int j = 0; j < g.height; ++j)
    for (int i = 0; i < g.width; ++i) {
      double s = 0, ws = 0;
      for (int d = -2; d <= 2; ++d)
        if (j + d >= 0 && j + d < g.height) s += w[d + 2] * tmp[g.index(i, j + d)], ws += w[d + 2];
      t[g.index(i, j)] = s / ws;
    }
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.08);
  std::uniform_real_distribution<double> uni(0, 1);
  g.temp_k.resize(t.size());
  g.views.assign(t.size(), 4);
  for (std::size_t k = 0; k < t.size(); ++k)
    g.temp_k[k] = uni(rng) < nan_fraction ? NAN : float(t[k] + noise(rng));
  return g;
}

const std::vector<Patch> kPatches = {
    {1.0, 1.5, 0.5, 0.4, 3.0},    // 0.20 m2 hot panel
    {1.0, 0.5, 0.3, 0.0, -2.0},   // 0.071 m2 cold disc
    {4.0, 2.2, 2.0, 0.15, 1.5},   // 0.30 m2 thermal-bridge strip
    {3.2, 1.2, 1.2, 1.0, 6.0},    // 1.2 m2 missing insulation
    {5.3, 0.6, 0.6, 0.6, 0.6},    // below the 1 K threshold: not reported
    {5.5, 2.5, 0.1, 0.1, 5.0},    // 0.01 m2: below the minimum area
};

const Patch* matchOf(const Anomaly& a, const SurfaceGrid& g) {
  for (const auto& p : kPatches) {
    const Vec3 c = g.origin + g.u * p.u + g.v * p.v;
    if ((a.centroid - c).norm() < 0.1) return &p;
  }
  return nullptr;
}

}  // namespace

TEST(InspectDetect, PaintedWallPatchesFoundWithTheirAreaAndContrast) {
  const SurfaceGrid g = paintedWall(kPatches);
  InspectParams p;  // 1 K, 0.05 m2
  const auto found = detectOnGrid(g, p);
  ASSERT_EQ(found.size(), 4u) << "the four patches above threshold and area, nothing else";
  std::set<const Patch*> seen;
  for (const auto& a : found) {
    const Patch* m = matchOf(a, g);
    ASSERT_NE(m, nullptr) << "a detection at " << a.centroid.transpose() << " matches no painted patch";
    seen.insert(m);
    EXPECT_EQ(a.hot, m->dk > 0);
    EXPECT_NEAR(a.area_m2, m->area(), 0.15 * m->area()) << "patch of " << m->area() << " m2";
    const Vec3 c = g.origin + g.u * m->u + g.v * m->v;
    EXPECT_LT((a.centroid - c).norm(), 0.03);
    // The peak is the contrast; the mean over the region is lower on small patches (the optics blur the rim).
    EXPECT_NEAR(std::abs(a.delta_peak_k), std::abs(m->dk), 0.25 * std::abs(m->dk) + 0.2);
    EXPECT_GT(a.delta_mean_k / m->dk, 0.6);
    EXPECT_LT(a.delta_mean_k / m->dk, 1.1);
    EXPECT_EQ(a.surface, SurfaceClass::Wall);
    EXPECT_EQ(a.views, 4);
    EXPECT_GT(a.length_m, 0.9 * m->su);
    EXPECT_LT(a.temp_min_k, a.temp_max_k);
    // The background is the wall's own temperature there (gradient and texture), not the patch's.
    const double wall = 291.15 + 0.4 * m->v + 0.3 * std::sin(m->u * 1.3) * std::cos(m->v * 0.9);
    EXPECT_NEAR(a.background_k, wall, 0.3);
  }
  EXPECT_EQ(seen.size(), 4u);
}

TEST(InspectDetect, HolesWithoutTemperatureStillGiveTheArea) {
  const SurfaceGrid g = paintedWall(kPatches, 0.08);
  const auto found = detectOnGrid(g, InspectParams{});
  ASSERT_EQ(found.size(), 4u);
  for (const auto& a : found) {
    const Patch* m = matchOf(a, g);
    ASSERT_NE(m, nullptr);
    EXPECT_NEAR(a.area_m2, m->area(), 0.2 * m->area());
  }
}

TEST(InspectDetect, ThresholdAndAreaParametersSelect) {
  const SurfaceGrid g = paintedWall(kPatches);
  InspectParams p;
  p.delta_k = 0.45;  // now the 0.6 K patch too
  EXPECT_EQ(detectOnGrid(g, p).size(), 5u);
  p.delta_k = 2.5;  // only the 3 K and 6 K patches
  EXPECT_EQ(detectOnGrid(g, p).size(), 2u);
  p = InspectParams{};
  p.min_area_m2 = 0.25;  // the 0.3 and 1.2 m2 ones
  EXPECT_EQ(detectOnGrid(g, p).size(), 2u);
  p = InspectParams{};
  p.max_area_m2 = 1.0;  // the missing-insulation panel is now "a surface of its own"
  EXPECT_EQ(detectOnGrid(g, p).size(), 3u);
}

// The tunnels' case: sharp-edged planted patches among the scene's own smooth blobs. A small patch beside a
// weaker blob must not take the blob's tail; a large patch partly under a stronger blob keeps its far part; a
// patch on top of a wide blob ends at its own edge. The blobs themselves may be reported (they are contrasts),
// but apart from the patches.
TEST(InspectDetect, SharpPatchesAreCutFromNeighbouringSmoothBlobs) {
  const std::vector<Patch> patches = {
      {1.0, 1.5, 0.35, 0.3, -2.5},  // 0.105 m2, a blob beside it
      {3.4, 1.4, 1.5, 1.2, -2.0},   // 1.8 m2, a stronger blob over one corner
      {5.2, 1.0, 0.5, 0.4, 3.0},    // 0.2 m2 on a wide warm blob
  };
  const std::vector<Blob> blobs = {
      {1.45, 1.4, 0.25, -1.3},  // 0.45 m off the small patch's centre: its flank touches the patch
      {2.9, 1.9, 0.3, -1.5},    // over the large patch's upper-left corner
      {5.2, 1.1, 0.7, 1.2},     // wide, under the warm patch
  };
  const SurfaceGrid g = paintedWall(patches, 0.0, 11, blobs);
  const auto found = detectOnGrid(g, InspectParams{});
  for (const auto& p : patches) {
    const Vec3 c = g.origin + g.u * p.u + g.v * p.v;
    const Anomaly* best = nullptr;
    for (const auto& a : found)
      if (a.hot == (p.dk > 0) && (!best || (a.centroid - c).norm() < (best->centroid - c).norm())) best = &a;
    ASSERT_NE(best, nullptr) << "patch at " << p.u << ", " << p.v << " not found";
    EXPECT_LT((best->centroid - c).norm(), 0.06) << "patch of " << p.area() << " m2 at " << p.u << ", " << p.v
                                                 << ": detected " << best->area_m2 << " m2";
    EXPECT_NEAR(best->area_m2, p.area(), 0.25 * p.area()) << "patch at " << p.u << ", " << p.v;
  }
}

// A wet patch crossed by a lining's segment joint (a thin element without the patch's contrast, as in the
// square tunnel's S3) is one anomaly with the patch's centre and nearly its area, not two halves; two patches
// 0.4 m apart stay two.
TEST(InspectDetect, PatchCrossedByAThinJointIsOneAnomaly) {
  const std::vector<Patch> patches = {
      {2.5, 1.5, 1.5, 1.2, -2.0},   // 1.8 m2
      {2.5, 1.5, 0.1, 1.2, +2.0},   // the joint across it reads at the wall's temperature
      {4.6, 1.5, 0.4, 0.4, -2.0},   // another patch, 0.4 m from the first one's edge
  };
  const SurfaceGrid g = paintedWall(patches, 0.0, 5);
  const auto found = detectOnGrid(g, InspectParams{});
  ASSERT_EQ(found.size(), 2u);
  const Vec3 c = g.origin + g.u * 2.5 + g.v * 1.5;
  const Anomaly& big = (found[0].centroid - c).norm() < (found[1].centroid - c).norm() ? found[0] : found[1];
  EXPECT_LT((big.centroid - c).norm(), 0.03);
  EXPECT_NEAR(big.area_m2, 1.8 - 0.12, 0.15 * 1.8);
  const Anomaly& small = &big == &found[0] ? found[1] : found[0];
  EXPECT_NEAR(small.area_m2, 0.16, 0.25 * 0.16);
}

// A cold patch on a ceiling crossed by a warm cable run 0.15 m wide (+2.5 K over the patch's -3 K: the cable in
// front reads +2.5 K against the background): one anomaly whose area counts the cable's segment across it, as
// the square's S5 (two halves without the join); two cold patches 0.2 m apart over plain wall stay two.
TEST(InspectDetect, PatchCrossedByAWarmElementIsOneAnomaly) {
  const Patch wet{2.0, 1.5, 1.0, 0.6, -3.0}, cable{2.0, 1.5, 0.15, 3.0, 2.5}, over{2.0, 1.5, 0.15, 0.6, 3.0};
  const Patch a{4.3, 1.5, 0.4, 0.4, -3.0}, b{4.9, 1.5, 0.4, 0.4, -3.0};
  const SurfaceGrid g = paintedWall({wet, cable, over, a, b}, 0.0, 11);
  const auto found = detectOnGrid(g, InspectParams{});
  const Vec3 c = g.origin + g.u * wet.u + g.v * wet.v;
  int cold = 0;
  const Anomaly* patch = nullptr;
  for (const Anomaly& x : found) {
    if (x.hot) continue;
    ++cold;
    if ((x.centroid - c).norm() < 0.3) {
      EXPECT_EQ(patch, nullptr) << "the patch in two";
      patch = &x;
    }
  }
  ASSERT_NE(patch, nullptr);
  EXPECT_NEAR(patch->area_m2, wet.area(), 0.15 * wet.area());
  EXPECT_LT((patch->centroid - c).norm(), 0.04);
  EXPECT_EQ(cold, 3) << "the patch, and the two small ones apart";
}

// A far facade's patch crossed by rows of cells without a temperature (the band between two LiDAR rings that
// no keyframe gave a temperature, as the campus's F2): one anomaly with the patch's area, the band counted as
// its own; a band wider than 0.5 m leaves two.
TEST(InspectDetect, PatchAcrossABandWithoutTemperaturesIsOneAnomaly) {
  const std::vector<Patch> patches = {{3.0, 1.5, 1.0, 1.2, 3.5}};  // 1.2 m2, rows 18..41
  auto banded = [&](int rows) {
    SurfaceGrid g = paintedWall(patches, 0.0, 9);
    g.closing_radius_m = 0.6;  // a far facade (its closing grew with the range)
    for (int j = 30 - rows / 2; j < 30 - rows / 2 + rows; ++j)
      for (int i = 0; i < g.width; ++i) g.temp_k[g.index(i, j)] = NAN;
    return g;
  };
  const SurfaceGrid g = banded(6);  // 0.3 m
  const auto found = detectOnGrid(g, InspectParams{});
  ASSERT_EQ(found.size(), 1u);
  EXPECT_NEAR(found[0].area_m2, 1.2, 0.15 * 1.2);
  EXPECT_LT((found[0].centroid - (g.origin + g.u * 3.0 + g.v * 1.5)).norm(), 0.05);
  const auto apart = detectOnGrid(banded(14), InspectParams{});  // 0.7 m
  ASSERT_EQ(apart.size(), 2u);
  for (const Anomaly& a : apart) EXPECT_LT(a.area_m2, 0.4);
  // Near the path (closing at fill_gap_m) a gap without temperatures is something in front: not bridged.
  SurfaceGrid near = banded(6);
  near.closing_radius_m = InspectParams{}.fill_gap_m;
  EXPECT_EQ(detectOnGrid(near, InspectParams{}).size(), 2u);
}

TEST(InspectDetect, PlainWallGivesNothing) {
  EXPECT_TRUE(detectOnGrid(paintedWall({}), InspectParams{}).empty());
  SurfaceGrid empty;
  EXPECT_TRUE(detectOnGrid(empty, InspectParams{}).empty());
}

TEST(InspectDetect, SurfaceClassFromTheNormal) {
  EXPECT_EQ(surfaceClassOf(Vec3(0, 0, 1)), SurfaceClass::Floor);
  EXPECT_EQ(surfaceClassOf(Vec3(0.1, 0, -0.99).normalized()), SurfaceClass::Ceiling);
  EXPECT_EQ(surfaceClassOf(Vec3(1, 0, 0.2).normalized()), SurfaceClass::Wall);
  EXPECT_STREQ(surfaceClassName(SurfaceClass::Ceiling), "ceiling");
}

TEST(InspectDetect, OutlineIsTheRegionBoundaryOnItsSurface) {
  // A 4 x 3 cell block with one interior hole is bounded by 2 * (4 + 3) outer edges and 4 hole edges.
  Anomaly a;
  a.cell_m = 0.05;
  a.axis_u = Vec3::UnitX();
  a.axis_v = Vec3::UnitZ();
  a.normal = -Vec3::UnitY();
  const Vec3 o(2.0, 1.0, 0.5);
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 4; ++i)
      if (!(i == 1 && j == 1)) a.cells.push_back(o + Vec3(i * 0.05, 0, j * 0.05));
  const std::vector<Vec3> seg = outlineSegments(a, 0.02);
  ASSERT_EQ(seg.size() % 2, 0u);
  EXPECT_EQ(seg.size() / 2, std::size_t(2 * (4 + 3) + 4));
  double length = 0;
  for (std::size_t k = 0; k < seg.size(); k += 2) {
    length += (seg[k + 1] - seg[k]).norm();
    for (const Vec3* p : {&seg[k], &seg[k + 1]}) {
      EXPECT_NEAR(p->y(), 1.0 - 0.02, 1e-9);  // lifted towards the observer
      EXPECT_GE(p->x(), 2.0 - 0.025 - 1e-9);
      EXPECT_LE(p->x(), 2.0 + 3 * 0.05 + 0.025 + 1e-9);
      EXPECT_GE(p->z(), 0.5 - 0.025 - 1e-9);
      EXPECT_LE(p->z(), 0.5 + 2 * 0.05 + 0.025 + 1e-9);
    }
  }
  EXPECT_NEAR(length, 0.05 * (2 * (4 + 3) + 4), 1e-9);
  EXPECT_TRUE(outlineSegments(Anomaly{}).empty());
}

// The evaluation with one transform per detection (a map aligned locally around each detection): two
// detections each displaced by its own rigid motion are found when each is taken back by its own, missed with
// one transform for both.
TEST(InspectTruth, PerDetectionTransformsEvaluateEachInItsOwnFrame) {
  AnomalyTruth truth;
  truth.path_length_m = 100;
  for (int k = 0; k < 2; ++k) {
    TruthAnomaly t;
    t.id = "P" + std::to_string(k + 1);
    t.center = Vec3(10.0 * k, 2.0, 1.0);
    t.normal = -Vec3::UnitY();
    t.axis_u = Vec3::UnitX();
    t.size_u_m = 0.5;
    t.size_v_m = 0.4;
    t.area_m2 = t.visible_area_m2 = 0.2;
    t.delta_k = t.apparent_delta_k = 3.0;
    t.observed_s = 5;
    t.min_range_m = 3;
    truth.anomalies.push_back(t);
  }
  const SE3 drift[2] = {SE3(SO3::exp(Vec3(0, 0, 0.05)), Vec3(0.6, -0.1, 0)),
                        SE3(SO3::exp(Vec3(0, 0, -0.08)), Vec3(-0.9, 0.3, 0.2))};
  std::vector<Anomaly> dets(2);
  std::vector<SE3> back(2);
  for (int k = 0; k < 2; ++k) {
    dets[k].hot = true;
    dets[k].area_m2 = 0.2;
    dets[k].centroid = drift[k] * (truth.anomalies[k].center + Vec3(0.02, 0, 0));
    back[k] = drift[k].inverse();
  }
  const TruthEvaluation global = evaluateAgainstTruth(dets, truth, SE3());
  EXPECT_EQ(global.found, 0);
  EXPECT_EQ(global.false_alarms, 2);
  const TruthEvaluation local = evaluateAgainstTruth(dets, truth, back);
  EXPECT_EQ(local.found, 2);
  EXPECT_EQ(local.false_alarms, 0);
  EXPECT_NEAR(local.centroid_error_mean_m, 0.02, 1e-9);
  EXPECT_THROW(evaluateAgainstTruth(dets, truth, std::vector<SE3>(1)), std::invalid_argument);
}

TEST(InspectDetect, PatchTouchingAStructuralBandIsSplitFromIt) {
  // A tunnel wall: a steel arch (a cold band 0.3 m wide over the whole 3 m, -1.1 K) with a wet patch beside it
  // (0.3 x 0.35 m, -1.4 K) touching its side. No edge between them (0.3 K, blurred): one region without the
  // band split, 0.9 + 0.1 m2. With it: the patch with its own area and centre, and the band apart.
  const Patch arch{3.0, 1.5, 0.3, 3.0, -1.1}, wet{3.3, 1.0, 0.3, 0.35, -1.4};
  const SurfaceGrid g = paintedWall({arch, wet});
  const auto found = detectOnGrid(g, InspectParams{});
  const Vec3 c = g.origin + g.u * wet.u + g.v * wet.v;
  const Anomaly* patch = nullptr;
  for (const Anomaly& a : found)
    if ((a.centroid - c).norm() < 0.15) patch = &a;
  ASSERT_NE(patch, nullptr) << found.size() << " regions, none on the patch";
  EXPECT_FALSE(patch->hot);
  EXPECT_NEAR(patch->area_m2, wet.area(), 0.25 * wet.area());
  EXPECT_LT((patch->centroid - c).norm(), 0.05);
  bool band = false;
  for (const Anomaly& a : found) band |= a.area_m2 > 0.6 && a.width_m > 2.5;
  EXPECT_TRUE(band) << "the arch is reported too";
}

TEST(InspectDetect, PatchMostlyUnderABandsEdgeIsTakenBackFromIt) {
  // The arch hides the wall right behind it at a tunnel's grazing incidence, so a wet patch (0.3 x 0.35 m,
  // -1.4 K) touching it shows 0.1 m of its width beside the band and the rest in the band's edge columns, where
  // it reads its own contrast, not the arch's -1.1 K (painted here as the band, the patch, and the band taken
  // off where the patch covers it). Beside the band alone it is 14 cells, under the minimum area; the patch is
  // its part beside the band and the band's cells in its rows that read nearer its contrast (fails without).
  const Patch arch{3.0, 1.5, 0.3, 3.0, -1.1}, wet{3.1, 1.0, 0.3, 0.35, -1.4}, under{3.05, 1.0, 0.2, 0.35, 1.1};
  const SurfaceGrid g = paintedWall({arch, wet, under});
  const auto found = detectOnGrid(g, InspectParams{});
  const Vec3 c = g.origin + g.u * wet.u + g.v * wet.v;
  const Anomaly* patch = nullptr;
  for (const Anomaly& a : found)
    if (!a.hot && (a.centroid - c).norm() < 0.15 && a.width_m < 1.0) patch = &a;
  ASSERT_NE(patch, nullptr) << found.size() << " regions, none on the patch";
  EXPECT_NEAR(patch->area_m2, wet.area(), 0.35 * wet.area());
  EXPECT_LT((patch->centroid - c).norm(), 0.08);
}

TEST(InspectDetect, BandAloneOrCrossingAPatchIsNotSplit) {
  // A warm pipe (0.15 x 2.2 m) alone is one region. A rib over the whole wall height crossing a 1.4 x 0.5 m wet
  // patch (parts of the patch on both sides of it) is one anomaly with the rib's segment across it, as the joins
  // take a lining's joint across a patch; the rib beyond the patch's rows is not the patch (without the cut the
  // patch is 0.7 + 0.75 m2 and its centre 0.1 m off; split as a band and a part beside it, half of it).
  const Patch pipe{1.0, 1.5, 0.15, 2.2, 2.5};
  const Patch rib{4.0, 1.5, 0.3, 3.0, -1.0}, wet{4.0, 1.2, 1.4, 0.5, -1.5};
  const SurfaceGrid g = paintedWall({pipe, rib, wet});
  const auto found = detectOnGrid(g, InspectParams{});
  const Vec3 c = g.origin + g.u * wet.u + g.v * wet.v;
  int hot = 0, patches = 0;
  for (const Anomaly& a : found) {
    if (a.hot) {
      ++hot;
      EXPECT_GT(a.area_m2, 0.8 * pipe.area()) << "the pipe whole (the blur widens it)";
      continue;
    }
    const Vec3 q = a.centroid - g.origin;
    if (std::abs(q.dot(g.v) - wet.v) < wet.sv / 2) {
      ++patches;
      EXPECT_NEAR(a.area_m2, wet.area(), 0.2 * wet.area()) << "the patch with the rib's segment across it";
      EXPECT_LT((a.centroid - c).norm(), 0.05);
    } else {
      EXPECT_NEAR(q.dot(g.u), rib.u, 0.1) << "a cold region off the patch's rows is the rib beyond it";
    }
  }
  EXPECT_EQ(hot, 1);
  EXPECT_EQ(patches, 1);
  // A band and a bar across it of the same contrast are one shape (a warm blob reaching along a facade): not cut.
  const auto plus = detectOnGrid(paintedWall({Patch{3.0, 1.5, 0.3, 3.0, -1.5}, Patch{3.0, 1.2, 1.4, 0.5, -1.5}}),
                                 InspectParams{});
  EXPECT_EQ(plus.size(), 1u);
  // A warm window frame seen without its left side (a bracket: a 1.7 m side and two 0.6 m bars at its ends) is
  // one region, not the side and two bars.
  const Patch side{3.0, 1.5, 0.15, 1.7, 2.0}, top{2.625, 2.275, 0.6, 0.15, 2.0}, bottom{2.625, 0.725, 0.6, 0.15, 2.0};
  const auto frame = detectOnGrid(paintedWall({side, top, bottom}), InspectParams{});
  ASSERT_EQ(frame.size(), 1u);
  EXPECT_GT(frame[0].area_m2, side.area() + top.area() + bottom.area());
}

TEST(InspectDetect, MixedPixelsAlongARoofLineAreNotAnAnomaly) {
  // A facade whose top 0.5 m has no temperature (above the roof line: sky, no surface). The two rows under the
  // edge mix the facade with the sky (-10 K, a 2.5 m line 0.1 m deep: the campus's roof lines and building
  // corners). A 2 x 0.2 m thermal bridge touching the same edge, and a 0.4 x 0.3 m damp patch whose cells are
  // sparsely without a temperature (8 %, isolated: no edge), are anomalies.
  const Patch sky{4.25, 2.45, 2.5, 0.1, -10.0}, bridge{1.5, 2.4, 2.0, 0.2, 2.5}, damp{3.0, 1.0, 0.4, 0.3, -1.5};
  SurfaceGrid g = paintedWall({sky, bridge, damp}, 0.08, 13);
  for (int j = 50; j < g.height; ++j)
    for (int i = 0; i < g.width; ++i) g.temp_k[g.index(i, j)] = NAN;
  auto near = [&](const std::vector<Anomaly>& found, const Patch& p) -> const Anomaly* {
    const Vec3 c = g.origin + g.u * p.u + g.v * p.v;
    for (const Anomaly& a : found)
      if ((a.hot == (p.dk > 0)) && (a.centroid - c).norm() < 0.15) return &a;
    return nullptr;
  };
  const InspectParams p;
  const auto found = detectOnGrid(g, p);
  EXPECT_EQ(near(found, sky), nullptr);
  for (const Anomaly& a : found) EXPECT_TRUE(a.hot || a.centroid.z() < 2.2) << "a cold region at the roof line";
  const Anomaly* b = near(found, bridge);
  ASSERT_NE(b, nullptr);
  EXPECT_NEAR(b->area_m2, 0.4, 0.25 * 0.4);
  const Anomaly* d = near(found, damp);
  ASSERT_NE(d, nullptr);
  EXPECT_NEAR(d->area_m2, 0.12, 0.25 * 0.12);
  EXPECT_LT((d->centroid - (g.origin + g.u * damp.u + g.v * damp.v)).norm(), 0.05);
  // Without the rule the line is reported.
  InspectParams off = p;
  off.edge_strip_m = 0;
  EXPECT_NE(near(detectOnGrid(g, off), sky), nullptr);
}

// Detection across the pieces of a curved surface (detectOnGrids) and the surface closing that grows with the
// range (closeSurfaceRaster): a patch straddling the crease between two planar pieces of a curved wall is one
// region with the patch's area and centre; a far facade whose LiDAR rings are 1.2 m apart is closed between
// them, a near gap of the same width (a real opening) is not; a patch on a piece without a background of its
// own (a second floor layer) is still reported, and a patch where only the last ring reaches keeps its cells.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "thermomap/inspect/anomaly.h"
#include "thermomap/inspect/surface_closing.h"

using namespace thermomap;
using namespace thermomap::inspect;

namespace {

constexpr double kCell = 0.05;
constexpr double kTiltDeg = 20.0;  // the pieces of a curved wall are about plane_angle_deg apart

// Distance along the surface: on the lower piece its height, on the upper one 1.5 m + the distance up its slope.
struct CurvedWall {
  SurfaceGrid lower, upper;
  double crease_m = 1.5;
};

// A patch x in [x0, x1], along-surface s in [s0, s1] of contrast dk, on a wall at 11 C with 0.1 K noise.
CurvedWall curvedWall(double upper_height_m, double x0, double x1, double s0, double s1, double dk) {
  CurvedWall w;
  const double a = kTiltDeg * M_PI / 180.0;
  auto make = [&](SurfaceGrid& g, int id, const Vec3& origin, const Vec3& v, const Vec3& n, double height_m,
                  double s_base, unsigned seed) {
    g.id = id;
    g.cell_m = kCell;
    g.width = 120;
    g.height = int(std::lround(height_m / kCell));
    g.origin = origin;
    g.u = Vec3::UnitX();
    g.v = v;
    g.normal = n;
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0.0, 0.1);
    g.temp_k.resize(std::size_t(g.width) * g.height);
    g.views.assign(g.temp_k.size(), 4);
    for (int j = 0; j < g.height; ++j)
      for (int i = 0; i < g.width; ++i) {
        const double x = (i + 0.5) * kCell, s = s_base + (j + 0.5) * kCell;
        const bool in = x >= x0 && x <= x1 && s >= s0 && s <= s1;
        g.temp_k[g.index(i, j)] = float(284.15 + (in ? dk : 0.0) + noise(rng));
      }
  };
  make(w.lower, 1, Vec3::Zero(), Vec3::UnitZ(), Vec3::UnitY(), w.crease_m, 0.0, 3);
  make(w.upper, 2, Vec3(0, 0, w.crease_m), Vec3(0, std::sin(a), std::cos(a)), Vec3(0, std::cos(a), -std::sin(a)),
       upper_height_m, w.crease_m, 4);
  return w;
}

// The world position of along-surface coordinate s at x.
Vec3 onWall(const CurvedWall& w, double x, double s) {
  if (s <= w.crease_m) return Vec3(x, 0, s);
  return w.upper.origin + Vec3::UnitX() * x + w.upper.v * (s - w.crease_m);
}

// The patch's centre: the area-weighted mean of its two halves' centres.
Vec3 patchCentre(const CurvedWall& w, double x0, double x1, double s0, double s1) {
  const double xm = 0.5 * (x0 + x1);
  const double below = std::max(0.0, std::min(s1, w.crease_m) - s0), above = std::max(0.0, s1 - std::max(s0, w.crease_m));
  Vec3 c = Vec3::Zero();
  if (below > 0) c += below * onWall(w, xm, s0 + 0.5 * below);
  if (above > 0) c += above * onWall(w, xm, s1 - 0.5 * above);
  return c / (below + above);
}

}  // namespace

TEST(InspectPieces, PatchAcrossTheCreaseOfACurvedWallIsOneRegion) {
  // 0.8 x 0.5 m, -2 K, half on each piece.
  const CurvedWall w = curvedWall(1.0, 2.6, 3.4, 1.25, 1.75, -2.0);
  const std::vector<SurfaceGrid> grids = {w.lower, w.upper};
  const InspectParams p;
  const auto found = detectOnGrids(grids, p);
  ASSERT_EQ(found.size(), 1u);
  const Anomaly& a = found[0];
  EXPECT_FALSE(a.hot);
  EXPECT_NEAR(a.area_m2, 0.4, 0.15 * 0.4);
  EXPECT_LT((a.centroid - patchCentre(w, 2.6, 3.4, 1.25, 1.75)).norm(), 0.04);
  EXPECT_NEAR(a.delta_mean_k, -2.0, 0.4);
  // Each piece on its own sees only its half.
  for (const SurfaceGrid& g : grids)
    for (const Anomaly& half : detectOnGrid(g, p)) EXPECT_LT(half.area_m2, 0.6 * 0.4);
}

TEST(InspectPieces, PatchMostlyOnANarrowPieceIsReportedOnceByIt) {
  // The upper piece is a 0.5 m strip; a 0.6 x 0.4 m hot patch lies on it, a quarter of it below the crease.
  // Both pieces see the whole patch (each with the other's cells); only the strip reports it.
  const CurvedWall w = curvedWall(0.5, 1.0, 1.6, 1.4, 1.8, 3.0);
  const auto found = detectOnGrids({w.lower, w.upper}, InspectParams{});
  ASSERT_EQ(found.size(), 1u);
  EXPECT_TRUE(found[0].hot);
  EXPECT_EQ(found[0].surface_id, w.upper.id);  // reported by the piece it lies on
  EXPECT_NEAR(found[0].area_m2, 0.24, 0.15 * 0.24);
  EXPECT_LT((found[0].centroid - patchCentre(w, 1.0, 1.6, 1.4, 1.8)).norm(), 0.04);
}

TEST(InspectPieces, PiecesAtACornerStayApart) {
  // A wall and the floor (90 deg) are not one curved surface: the floor's cold cells are no background of the
  // wall and a patch on the wall's edge is not joined to the floor.
  CurvedWall w = curvedWall(1.0, 2.6, 3.4, 1.0, 1.4, -2.0);
  w.upper.v = Vec3::UnitY();
  w.upper.normal = Vec3::UnitZ();
  std::vector<SurfaceGrid> grids = {w.lower, w.upper};
  EXPECT_EQ(withAdjacentPieces(grids, 0, InspectParams{}, 1.5).width, w.lower.width);
  const auto found = detectOnGrids(grids, InspectParams{});
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].surface_id, w.lower.id);
  EXPECT_NEAR(found[0].area_m2, 0.32, 0.15 * 0.32);
}

TEST(InspectPieces, FarFacadeIsClosedBetweenRingsNearGapIsNot) {
  // A 14 x 9 m facade raster with one-cell rings every 1.2 m (a VLP-16's 2 deg at 35 m), x 1.5 to 12.5 m,
  // z 1.5 to 6.3 m (the raster is padded by more than the radius, as buildSurfaceGrids pads it).
  const int w = 280, h = 180, block = 8;
  std::vector<std::uint8_t> rings(std::size_t(w) * h, 0);
  for (int j = 30; j <= 126; j += 24)
    for (int i = 30; i < 250; ++i) rings[std::size_t(j) * w + i] = 1;
  const int bw = (w + block - 1) / block, bh = (h + block - 1) / block;
  auto closed = [&](double radius_m) {
    std::vector<std::uint8_t> occ = rings;
    closeSurfaceRaster(occ, w, h, std::vector<double>(std::size_t(bw) * bh, radius_m / kCell), block);
    return occ;
  };
  auto filledBetween = [&](const std::vector<std::uint8_t>& occ) {
    std::size_t n = 0, all = 0;
    for (int j = 31; j < 126; ++j)
      for (int i = 40; i < 240; ++i) n += occ[std::size_t(j) * w + i], ++all;
    return double(n) / double(all);
  };
  InspectParams p;
  EXPECT_NEAR(ringGapRadiusM(35.0, p), 2.0 * M_PI / 180.0 * 35.0, 1e-9);
  EXPECT_EQ(ringGapRadiusM(5.0, p), p.fill_gap_m);
  EXPECT_NEAR(ringGapRadiusM(500.0, p), 2.0 * M_PI / 180.0 * p.view_range_m, 1e-9);
  const auto far = closed(ringGapRadiusM(35.0, p));
  EXPECT_EQ(filledBetween(far), 1.0);
  // Nothing is added outside the rings' extent (a closing does not grow the surface).
  std::size_t outside = 0;
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) outside += (j < 30 || j > 126 || i < 30 || i >= 250) && far[std::size_t(j) * w + i];
  EXPECT_EQ(outside, 0u);
  // Near the path the same 1.2 m gap is a real opening (a door, a window): not closed.
  EXPECT_LT(filledBetween(closed(ringGapRadiusM(5.0, p))), 0.1);
  p.ring_spacing_deg = 0;
  EXPECT_LT(filledBetween(closed(ringGapRadiusM(35.0, p))), 0.1);
}

namespace {

// A raster of w x h cells in the plane (u, v) without temperatures yet.
SurfaceGrid emptyRaster(int id, int w, int h, const Vec3& u, const Vec3& v) {
  SurfaceGrid g;
  g.id = id;
  g.cell_m = kCell;
  g.width = w;
  g.height = h;
  g.u = u;
  g.v = v;
  g.normal = u.cross(v);
  g.temp_k.assign(std::size_t(w) * h, NAN);
  g.views.assign(g.temp_k.size(), 4);
  return g;
}

// A floor at 11 C (0.1 K noise) over x in [0, 6], y in [0, 3], without cells over x in [x0, x1].
SurfaceGrid floorWithGap(double x0, double x1) {
  SurfaceGrid g = emptyRaster(1, 120, 60, Vec3::UnitX(), Vec3::UnitY());
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.1);
  for (int j = 0; j < g.height; ++j)
    for (int i = 0; i < g.width; ++i) {
      const double x = (i + 0.5) * kCell;
      g.temp_k[g.index(i, j)] = x >= x0 && x <= x1 ? NAN : float(284.15 + noise(rng));
    }
  return g;
}

}  // namespace

TEST(InspectPieces, PatchOnAPieceWithoutABackgroundOfItsOwnIsReportedByItsNeighbour) {
  // A tracked floor laid as two layers: the big floor has no cells under a 0.5 x 0.5 m piece 10 cm above it,
  // tilted 20 deg (so the floor's cells are more than 0.2 m off its plane and it borrows none, while its own
  // cells are within 0.2 m of the floor's); a 0.3 x 0.3 m patch of -3 K lies on it. The small piece has 4
  // blocks, no background of its own; the floor sees the patch with its background but the region is
  // mostly the other piece's. It must still be reported, once.
  const SurfaceGrid floor = floorWithGap(2.1, 3.9);
  const double a = 20.0 * M_PI / 180.0;
  SurfaceGrid layer = emptyRaster(2, 10, 10, Vec3(std::cos(a), 0, std::sin(a)), Vec3::UnitY());
  const Vec3 centre(3.0, 1.5, 0.1);
  layer.origin = centre - (layer.u + layer.v) * 0.25;
  std::mt19937 rng(6);
  std::normal_distribution<double> noise(0.0, 0.1);
  for (int j = 0; j < 10; ++j)
    for (int i = 0; i < 10; ++i) {
      const bool in = std::abs(i - 4.5) <= 3 && std::abs(j - 4.5) <= 3;
      layer.temp_k[layer.index(i, j)] = float(284.15 + (in ? -3.0 : 0.0) + noise(rng));
    }
  const InspectParams p;
  const std::vector<SurfaceGrid> grids = {floor, layer};
  ASSERT_EQ(withAdjacentPieces(grids, 1, p, p.background_radius_m).width, layer.width + 60);
  std::vector<std::uint8_t> judged;
  EXPECT_TRUE(detectOnGrid(withAdjacentPieces(grids, 1, p, p.background_radius_m), p, &judged).empty());
  for (std::uint8_t j : judged) EXPECT_EQ(j, 0) << "the layer has no background of its own";
  const auto found = detectOnGrids(grids, p);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_FALSE(found[0].hot);
  EXPECT_EQ(found[0].surface_id, layer.id);
  EXPECT_NEAR(found[0].area_m2, 0.09, 0.25 * 0.09);
  EXPECT_LT((found[0].centroid - centre).norm(), 0.05);
  EXPECT_NEAR(found[0].delta_mean_k, -3.0, 0.6);
}

TEST(InspectPieces, PatchWhereOnlyTheLastRingReachesKeepsItsCells) {
  // A 0.25 m wall strip (one row of background blocks): dense over x < 3 m, beyond it only one ring of cells
  // (one row of five per block: no block median). A hot patch (+3 K) lies on the ring's first block past the
  // dense part. Left out of the second pass's background with a block around it, the last dense block has no
  // median either, and the patch's block has five block medians within the radius, too few for a plane: it
  // takes the plane of the nearest fitted block, one block away; so does the next block, two away (the horseshoe
  // seed 1's T6, tracked, on a narrow strip piece, needed two). The block beyond those does not.
  SurfaceGrid g = emptyRaster(1, 120, 5, Vec3::UnitX(), Vec3::UnitZ());
  std::mt19937 rng(9);
  std::normal_distribution<double> noise(0.0, 0.1);
  for (int j = 0; j < g.height; ++j)
    for (int i = 0; i < g.width; ++i) {
      if (i >= 60 && j != 2) continue;  // the ring
      const bool in = i >= 60 && i < 65;
      g.temp_k[g.index(i, j)] = float(284.15 + (in ? 3.0 : 0.0) + noise(rng));
    }
  InspectParams p;
  p.min_area_m2 = 0.01;
  p.edge_strip_m = 0;  // a patch one ring (one row) deep is all edge; here the background's reach is tested
  std::vector<std::uint8_t> judged;
  const auto found = detectOnGrid(g, p, &judged);
  for (int i = 0; i < g.width; ++i) EXPECT_EQ(judged[g.index(i, 2)], i < 70) << "cell " << i;
  ASSERT_EQ(found.size(), 1u);
  EXPECT_TRUE(found[0].hot);
  EXPECT_NEAR(found[0].area_m2, 5 * kCell * kCell, 1e-9);
  EXPECT_NEAR(found[0].centroid.x(), 3.125, 0.01);
  EXPECT_NEAR(found[0].delta_mean_k, 3.0, 0.3);
}

TEST(InspectPieces, CellsAtAPiecesBorderAreSampledOnTheSurfaceWhereThePlaneLiesInFrontOfIt) {
  // A floor piece whose plane leans 1.6 deg against its points (the corridor seed 3's corner piece, its voxels at
  // the wall leaning towards it): 4.5 cm in front of the floor at the wall's row 45, behind it at the other end.
  // The floor covers rows 0-45 and columns 0-84 of the raster (the wall beyond), LiDAR rings on every other row,
  // none in rows 30-35 (a band the closing fills) nor beyond column 59.
  const int w = 90, h = 52, top = 45, right = 84;
  const double slope = std::tan(1.6 * M_PI / 180.0) * kCell;  // offset per row
  auto surface = [&](int j) { return float(-slope * (j - 13)); };  // the floor along the normal from the plane
  std::vector<std::uint8_t> occ(std::size_t(w) * h, 0);
  for (int j = 0; j <= top; ++j)
    for (int i = 0; i <= right; ++i) occ[std::size_t(j) * w + i] = 1;
  std::vector<std::pair<std::size_t, float>> pts;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> noise(-0.005f, 0.005f);
  for (int j = 0; j <= top; j += 2)
    for (int i = 0; i < 60; ++i)
      if (j < 30 || j > 35)
        for (int k = 0; k < 3; ++k) pts.emplace_back(std::size_t(j) * w + i, surface(j) + noise(rng));
  const std::vector<float> off = samplingOffsets(w, h, pts, occ, 5, 0.02f);
  ASSERT_EQ(off.size(), std::size_t(w) * h);
  auto at = [&](int i, int j) { return off[std::size_t(j) * w + i]; };
  for (int j = top - 4; j <= top; ++j) EXPECT_NEAR(at(20, j), surface(j), 0.004) << "row " << j;  // onto the floor
  EXPECT_LT(at(20, top), -0.04f);  // the row at the wall: 4.5 cm in front of the floor
  for (int j = 5; j < top - 4; ++j) EXPECT_EQ(at(20, j), 0.f) << "row " << j;  // inside the piece: left alone
  for (int j = 0; j < 5; ++j) EXPECT_EQ(at(20, j), 0.f) << "row " << j;  // the plane behind the floor: left alone
  EXPECT_NEAR(at(66, 43), surface(40), 0.006);  // no point within 3 cells: those within 8 (rows 36-44)
  EXPECT_EQ(at(82, 43), 0.f);                    // none within 20: left alone
}

// Intrinsics: the real thermal chessboard images, a raw 14-bit low-contrast rendering, sample selection,
// and clear errors for bad input.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "synthetic.h"
#include "thermomap/calib/chessboard.h"
#include "thermomap/calib/intrinsics.h"
#include "thermomap/calib/sample_selector.h"
#include "thermomap/calib/session_calibration.h"

namespace thermomap {
namespace {

const std::string kRealBoards = std::string(THERMOMAP_SHARED_DATA) + "/calibration/thermal_chessboard_6x5_100mm";

TEST(IntrinsicsRealTest, AllTwentyFourRealThermalBoardsDetectedAndRmsBelowOnePixel) {
  ASSERT_TRUE(std::filesystem::is_directory(kRealBoards)) << kRealBoards << " is missing";
  const BoardSpec board = parseBoardSize("6x5", 0.1);
  const ImageFolderViews v = collectImageFolderViews(kRealBoards, board);
  ASSERT_EQ(v.files.size(), 24u);
  EXPECT_EQ(v.views.size(), 24u);
  for (const auto& m : v.missed) ADD_FAILURE() << "board not found in " << m;
  EXPECT_EQ(v.width, 640);
  EXPECT_EQ(v.height, 480);

  const IntrinsicsResult r = calibrateIntrinsics(v.views, board, v.width, v.height);
  EXPECT_LE(r.rms_px, 1.0);
  EXPECT_EQ(r.used.size() + r.rejected.size(), v.views.size());
  EXPECT_GE(r.used.size(), 20u);
  // A plausible thermal lens: focal length and principal point near the image centre, with spreads.
  EXPECT_GT(r.camera.fx, 400);
  EXPECT_LT(r.camera.fx, 1000);
  EXPECT_NEAR(r.camera.fx / r.camera.fy, 1.0, 0.02);
  EXPECT_NEAR(r.camera.cx, 320, 40);
  EXPECT_NEAR(r.camera.cy, 240, 40);
  EXPECT_GT(r.std_fx, 0);
  EXPECT_LT(r.std_fx, 10);
  ASSERT_EQ(r.view_rms_px.size(), v.views.size());
  for (double e : r.view_rms_px) EXPECT_GT(e, 0);
}

TEST(IntrinsicsSyntheticTest, RawFourteenBitLowContrastBoardIsFoundAccurately) {
  const BoardSpec b = test::testBoard();
  const PinholeRadTan cam = test::testCamera();
  std::mt19937 rng(1);
  const SE3 Tcb = test::boardPose(b, 3.0, 0.35, -0.3, 0.1, 0.2, 0.1);
  // 60 counts of contrast (2.4 K at 0.04 K/count) on a 7000-count scene, noise 2 counts.
  const ThermalFrame f = test::renderBoardFrame(Tcb, b, cam, 60, 2.0, rng);
  std::mt19937 r0(0);
  const auto truth = test::projectCorners(Tcb, b, cam, 0.0, r0);
  auto cornerRms = [&](const ChessboardDetection& d) {
    double s = 0, s_rev = 0;
    for (std::size_t i = 0; i < truth.size(); ++i) s += (d.corners[i] - truth[i]).squaredNorm();
    // The corner order may be the reverse of the board's (a symmetric pattern); compare either way.
    for (std::size_t i = 0; i < truth.size(); ++i) s_rev += (d.corners[truth.size() - 1 - i] - truth[i]).squaredNorm();
    return std::sqrt(std::min(s, s_rev) / double(truth.size()));
  };
  const ChessboardDetection d = ChessboardDetector(b).detect(f);
  ASSERT_TRUE(d.found);
  EXPECT_LT(cornerRms(d), 0.15);
  // The stretch was re-fitted to the board's counts, not to the whole frame.
  EXPECT_GT(d.stretch_low, 7030);
  EXPECT_LT(d.stretch_high, 7300);
  // The fast stream settings (half-resolution search) refine to the same accuracy.
  const ChessboardDetection ds = ChessboardDetector(b, StreamOptions::streamDetectorDefaults()).detect(f);
  ASSERT_TRUE(ds.found);
  EXPECT_NE(ds.method.find("scaled"), std::string::npos) << ds.method;
  EXPECT_LT(cornerRms(ds), 0.15);
}

TEST(IntrinsicsSyntheticTest, CalibrationRecoversTheCameraFromNoisyCorners) {
  const BoardSpec b = test::testBoard();
  const PinholeRadTan cam = test::testCamera();
  std::mt19937 rng(2);
  std::vector<BoardView> views;
  for (const SE3& T : test::randomBoardPoses(b, 25, rng, 45)) {
    BoardView v;
    v.corners = test::projectCorners(T, b, cam, 0.3, rng);
    bool inside = true;
    for (const auto& c : v.corners) inside = inside && cam.inImage(c, 2);
    if (inside) views.push_back(v);
  }
  ASSERT_GE(views.size(), 12u);
  // One view with a gross error (a mis-ordered detection) must be found and removed.
  views[3].corners[5] += Eigen::Vector2d(25, -18);
  const IntrinsicsResult r = calibrateIntrinsics(views, b, cam.width, cam.height);
  EXPECT_EQ(r.rejected.size(), 1u);
  ASSERT_FALSE(r.rejected.empty());
  EXPECT_EQ(r.rejected[0], 3u);
  // OpenCV's RMS is of the 2D error: 0.3 px per axis is 0.42 px.
  EXPECT_NEAR(r.rms_px, 0.3 * std::sqrt(2.0), 0.06);
  EXPECT_NEAR(r.camera.fx, cam.fx, 3.0);
  EXPECT_NEAR(r.camera.fy, cam.fy, 3.0);
  EXPECT_NEAR(r.camera.cx, cam.cx, 3.0);
  EXPECT_NEAR(r.camera.cy, cam.cy, 3.0);
  EXPECT_NEAR(r.camera.k1, cam.k1, 0.02);
  // The reported spread is of the size of the actual error.
  EXPECT_LT(std::abs(r.camera.fx - cam.fx), 5 * r.std_fx + 0.5);
}

TEST(IntrinsicsTest, TooFewViewsIsAClearError) {
  const BoardSpec b = test::testBoard();
  try {
    calibrateIntrinsics({}, b, 640, 512);
    FAIL();
  } catch (const CalibrationError& e) {
    EXPECT_NE(std::string(e.what()).find("need at least"), std::string::npos);
  }
}

TEST(IntrinsicsTest, BoardSizeParsing) {
  const BoardSpec b = parseBoardSize("9x7", 0.08);
  EXPECT_EQ(b.cols, 9);
  EXPECT_EQ(b.rows, 7);
  EXPECT_THROW(parseBoardSize("9", 0.08), InputError);
  EXPECT_THROW(parseBoardSize("9xa", 0.08), InputError);
  EXPECT_THROW(parseBoardSize("2x7", 0.08), InputError);
  EXPECT_THROW(parseBoardSize("9x7", -1), InputError);
}

TEST(IntrinsicsTest, MissingImageFolderIsAnInputError) {
  EXPECT_THROW(collectImageFolderViews("/nonexistent/folder", test::testBoard()), InputError);
  EXPECT_THROW(loadGrayImage("/nonexistent/image.png"), InputError);
}

TEST(SampleSelectorTest, StillnessDuplicatesAndCoverage) {
  const BoardSpec b = test::testBoard();
  const PinholeRadTan cam = test::testCamera();
  SampleSelector sel(b, cam.width, cam.height);
  std::mt19937 rng(0);
  auto view = [&](const SE3& T, std::uint64_t idx) {
    BoardView v;
    v.corners = test::projectCorners(T, b, cam, 0.05, rng);
    v.frame_index = idx;
    return v;
  };
  std::uint64_t idx = 0;
  // The board moving 2 cm per frame: never accepted (the first frame has nothing to compare with).
  EXPECT_EQ(sel.offer(view(test::boardPose(b, 3.0, 0.2, 0.1, 0, 0.0, 0), idx++)), SampleVerdict::kSettling);
  for (int k = 1; k < 5; ++k)
    EXPECT_EQ(sel.offer(view(test::boardPose(b, 3.0, 0.2, 0.1, 0, 0.02 * k, 0), idx++)), SampleVerdict::kMoving)
        << k;
  // Still: settles, then accepted once; further frames of the same pause are duplicates.
  const SE3 still = test::boardPose(b, 3.0, 0.2, 0.1, 0, 0.1, 0);
  EXPECT_EQ(sel.offer(view(still, idx++)), SampleVerdict::kMoving);
  EXPECT_EQ(sel.offer(view(still, idx++)), SampleVerdict::kSettling);
  EXPECT_EQ(sel.offer(view(still, idx++)), SampleVerdict::kAccepted);
  EXPECT_EQ(sel.offer(view(still, idx++)), SampleVerdict::kDuplicate);
  // A frame gap breaks the chain.
  sel.noBoard(idx++);
  EXPECT_EQ(sel.offer(view(still, idx++)), SampleVerdict::kSettling);
  EXPECT_EQ(sel.samples().size(), 1u);

  // Poses spread over the image, distance and tilt fill the coverage bars.
  const double xs[] = {-0.6, 0.6}, ys[] = {-0.4, 0.4};
  for (double d : {2.5, 5.5})
    for (double x : xs)
      for (double y : ys)
        for (double tilt : {0.0, 0.7}) {
          const SE3 T = test::boardPose(b, d, tilt, 0.0, 0, x * d / 2.5, y * d / 2.5);
          sel.noBoard(idx++);
          for (int k = 0; k < 3; ++k) sel.offer(view(T, idx++));
        }
  const Coverage c = sel.coverage();
  EXPECT_GT(c.views, 8);
  EXPECT_GT(c.progress[0], 0.5);
  EXPECT_GT(c.progress[1], 0.5);
  EXPECT_GT(c.progress[2], 0.3);
  EXPECT_GT(c.progress[3], 0.5);
}

}  // namespace
}  // namespace thermomap

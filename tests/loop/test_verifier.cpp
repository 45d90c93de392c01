// Two-way verification: a revisit under a scene temperature drift that changes the contrast is accepted with
// the affine terms and rejected without them (absolute inlier threshold); a uniform drift is an offset the
// aligner fits even without them; a candidate whose two alignments disagree is rejected by the cross check.
#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>

#include "../tracking/synthetic_room.h"
#include "thermomap/loop/loop_verifier.h"
#include "thermomap/tracking/tracking_frame.h"

using namespace thermomap;
using thermomap::testing::SyntheticRoom;

namespace {

struct View {
  TrackingFrame frame;
  std::shared_ptr<AlignmentReference> ref;
};

View makeView(const SyntheticRoom& room, const PinholeRadTan& cam, const SE3& T_w_c, std::uint64_t seed,
              double depth_scale = 1.0) {
  View v;
  auto f = std::make_shared<ThermalFrame>(room.render(cam, T_w_c, 0, seed, 1.0, seed));
  v.frame = TrackingFrame::build(f, 4);
  v.frame.ensureGradients();
  CameraPoints pts = room.depthPoints(cam, T_w_c, 2);
  for (auto& p : pts) p *= float(depth_scale);
  DepthSamplingParams dp;
  pts = selectDepthPoints(pts, cam, v.frame.pyramid.gx[0], v.frame.pyramid.gy[0], dp);
  v.ref = std::make_shared<AlignmentReference>(v.frame.pyramid, cam, pts);
  return v;
}

}  // namespace

TEST(LoopVerifier, RevisitUnderTemperatureDriftNeedsAffineTerms) {
  const PinholeRadTan cam = thermomap::testing::testCamera();
  const SE3 T_w_cand = SE3::fromXYZRPY(0.1, -0.1, -1.0, 0.0, 0.02, 0.0);
  const SE3 T_cand_cur_true = SE3::fromXYZRPY(0.12, 0.03, -0.15, 0.01, -0.03, 0.02);
  SyntheticRoom first, later;
  later.base = first.base + 50;        // 2 K warmer at 0.04 K/count
  later.amplitude = first.amplitude * 1.25;  // and more contrast (the sun on the walls)
  const View cand = makeView(first, cam, T_w_cand, 1);
  const View cur = makeView(later, cam, T_w_cand * T_cand_cur_true, 2);

  LoopVerifier with_affine;
  const LoopVerification v = with_affine.verify(*cur.ref, cur.frame.pyramid, *cand.ref, cand.frame.pyramid, {SE3()});
  EXPECT_TRUE(v.accepted) << v.reason;
  EXPECT_LT((v.T_cand_cur.inverse() * T_cand_cur_true).translation().norm(), 0.01);
  EXPECT_LT((v.T_cand_cur.inverse() * T_cand_cur_true).so3().log().norm(), 0.002);
  EXPECT_LT(v.cross_error, with_affine.params().max_cross_error);
  // The gain seen from the current keyframe into the older image is about 1/1.25, the other way 1.25.
  EXPECT_NEAR(v.cur_to_cand.affine.a, 1.0 / 1.25, 0.08);
  EXPECT_NEAR(v.cand_to_cur.affine.a, 1.25, 0.1);
  EXPECT_GT(v.information.determinant(), 0.0);

  LoopVerifierParams no_affine_params;
  no_affine_params.align.affine = false;
  LoopVerifier no_affine(no_affine_params);
  const LoopVerification n = no_affine.verify(*cur.ref, cur.frame.pyramid, *cand.ref, cand.frame.pyramid, {SE3()});
  // Without the gain (the aligner's affine = false still fits an offset b, a = 1) the residual keeps the
  // contrast change: with the absolute inlier threshold (0.5 K) too few residuals are inliers and the loop is
  // rejected; the photometric fit is several times worse.
  std::cout << "[verify] affine: rms " << v.cur_to_cand.rms << "/" << v.cand_to_cur.rms << ", error "
            << (v.T_cand_cur.inverse() * T_cand_cur_true).translation().norm() << " m; no affine: rms "
            << n.cur_to_cand.rms << "/" << n.cand_to_cur.rms << ", error "
            << (n.T_cand_cur.inverse() * T_cand_cur_true).translation().norm() << " m, cross " << n.cross_error
            << ", accepted " << n.accepted << "\n";
  EXPECT_LT(v.cur_to_cand.rms, 0.5 * n.cur_to_cand.rms);
  EXPECT_LT(v.cand_to_cur.rms, 0.5 * n.cand_to_cur.rms);
  EXPECT_FALSE(n.accepted);
  EXPECT_STREQ(n.reason, "alignment not converged or too few inliers");
  EXPECT_LT(std::min(n.cur_to_cand.inlier_ratio, n.cand_to_cur.inlier_ratio), no_affine_params.min_inlier_ratio);

  // With the aligner's relative inlier test (3 x its re-estimated t scale) the same misfit passes: the scale
  // grows with the residual, so "inliers" stay high whatever the drift. This is why the threshold is absolute.
  LoopVerifierParams relative = no_affine_params;
  relative.inlier_threshold_k = 0.0;
  LoopVerifier no_affine_relative(relative);
  const LoopVerification r =
      no_affine_relative.verify(*cur.ref, cur.frame.pyramid, *cand.ref, cand.frame.pyramid, {SE3()});
  EXPECT_GT(std::min(r.cur_to_cand.inlier_ratio, r.cand_to_cur.inlier_ratio),
            std::min(n.cur_to_cand.inlier_ratio, n.cand_to_cur.inlier_ratio) + 0.2);
}

TEST(LoopVerifier, UniformDriftIsAnOffsetThatTheOffsetAloneCloses) {
  // Every surface 2 K warmer and nothing else: I_later = I_first + 50 counts. The aligner fits an offset even
  // with affine = false, so this drift does not need the gain a (the simulated "+2 K everywhere" revisit
  // closes both ways); the affine fit finds a ~ 1.
  const PinholeRadTan cam = thermomap::testing::testCamera();
  const SE3 T_w_cand = SE3::fromXYZRPY(0.1, -0.1, -1.0, 0.0, 0.02, 0.0);
  const SE3 T_cand_cur_true = SE3::fromXYZRPY(0.12, 0.03, -0.15, 0.01, -0.03, 0.02);
  SyntheticRoom first, later;
  later.base = first.base + 50;
  const View cand = makeView(first, cam, T_w_cand, 1);
  const View cur = makeView(later, cam, T_w_cand * T_cand_cur_true, 2);
  LoopVerifier with_affine;
  const LoopVerification v = with_affine.verify(*cur.ref, cur.frame.pyramid, *cand.ref, cand.frame.pyramid, {SE3()});
  EXPECT_TRUE(v.accepted) << v.reason;
  EXPECT_NEAR(v.cur_to_cand.affine.a, 1.0, 0.05);
  EXPECT_NEAR(std::abs(v.cur_to_cand.affine.b), 50.0, 10.0);
  LoopVerifierParams offset_only;
  offset_only.align.affine = false;
  LoopVerifier no_affine(offset_only);
  const LoopVerification n = no_affine.verify(*cur.ref, cur.frame.pyramid, *cand.ref, cand.frame.pyramid, {SE3()});
  EXPECT_TRUE(n.accepted) << n.reason;
  EXPECT_LT((n.T_cand_cur.inverse() * T_cand_cur_true).translation().norm(), 0.02);
}

TEST(LoopVerifier, TwoWayCheckRejectsDisagreeingAlignments) {
  // The candidate's depth is wrong by 40% (e.g. points of another place): its alignment into the current
  // image converges to a different motion than the current keyframe's alignment into it.
  const PinholeRadTan cam = thermomap::testing::testCamera();
  const SE3 T_w_cand = SE3::fromXYZRPY(0.0, 0.0, -1.0, 0.0, 0.0, 0.0);
  const SE3 T_cand_cur_true = SE3::fromXYZRPY(0.25, -0.05, 0.2, 0.0, 0.02, 0.0);
  SyntheticRoom room;
  const View cand = makeView(room, cam, T_w_cand, 1, 1.4);
  const View cur = makeView(room, cam, T_w_cand * T_cand_cur_true, 2);
  LoopVerifierParams P;
  P.min_inlier_ratio = 0.0;  // let both alignments pass on their own: only the cross check decides
  P.min_valid_ratio = 0.0;
  LoopVerifier verifier(P);
  const LoopVerification v = verifier.verify(*cur.ref, cur.frame.pyramid, *cand.ref, cand.frame.pyramid, {SE3()});
  EXPECT_FALSE(v.accepted);
  EXPECT_GT(v.cross_error, P.max_cross_error) << v.reason;
  EXPECT_STREQ(v.reason, "two-way check: alignments disagree");
  // The same pair with correct depth passes.
  const View good = makeView(room, cam, T_w_cand, 1);
  const LoopVerification ok = verifier.verify(*cur.ref, cur.frame.pyramid, *good.ref, good.frame.pyramid, {SE3()});
  EXPECT_TRUE(ok.accepted) << ok.reason;
}

// Direct alignment: known relative motion recovered, analytic Jacobians against numeric ones.
#include <gtest/gtest.h>

#include <cstdio>

#include "synthetic_room.h"
#include "thermomap/tracking/direct_aligner.h"
#include "thermomap/tracking/tracking_frame.h"

using namespace thermomap;
using thermomap::testing::SyntheticRoom;

namespace {

struct Pair {
  TrackingFrame ref, tgt;
  CameraPoints points;
};

Pair makePair(const PinholeRadTan& cam, const SE3& T_w_ref, const SE3& T_w_tgt, double noise = 0,
              double offset = 0) {
  SyntheticRoom room;
  Pair p;
  auto fr = std::make_shared<ThermalFrame>(room.render(cam, T_w_ref, 0, 0, noise, 1));
  auto ft = std::make_shared<ThermalFrame>(room.render(cam, T_w_tgt, 33'000'000, 1, noise, 2, offset));
  p.ref = TrackingFrame::build(fr, 4);
  p.ref.ensureGradients();
  p.tgt = TrackingFrame::build(ft, 4);
  DepthSamplingParams dp;
  p.points = selectDepthPoints(room.depthPoints(cam, T_w_ref, 2), cam, p.ref.pyramid.gx[0], p.ref.pyramid.gy[0], dp);
  return p;
}

double rotErrDeg(const SE3& a, const SE3& b) { return (a.inverse() * b).so3().log().norm() * 180.0 / M_PI; }
double transErr(const SE3& a, const SE3& b) { return (a.inverse() * b).translation().norm(); }

}  // namespace

class KnownMotion : public ::testing::TestWithParam<bool> {};

TEST_P(KnownMotion, RecoveredToSubMillimetre) {
  const PinholeRadTan cam = thermomap::testing::testCamera(GetParam());
  const SE3 T_w_ref = SE3::fromXYZRPY(0.1, -0.2, -1.0, 0.01, -0.02, 0.03);
  const SE3 T_ref_tgt = SE3::fromXYZRPY(0.04, -0.015, 0.06, 0.006, -0.012, 0.017);  // ~1 deg, 7 cm
  const SE3 T_w_tgt = T_w_ref * T_ref_tgt;
  Pair p = makePair(cam, T_w_ref, T_w_tgt);
  ASSERT_GT(p.points.size(), 300u);
  AlignmentReference ref(p.ref.pyramid, cam, p.points);
  DirectAligner aligner;
  AlignmentParams ap;
  ap.max_iterations = 30;
  ap.convergence_eps = 1e-7;
  const AlignmentResult r = aligner.align(ref, p.tgt.pyramid, SE3(), Affine{}, ap);
  ASSERT_TRUE(r.ok);
  const SE3 truth = T_ref_tgt.inverse();  // T_target_ref
  EXPECT_LT(transErr(r.T_cam_world, truth), 1e-3);
  EXPECT_LT(rotErrDeg(r.T_cam_world, truth), 0.01);
  EXPECT_GT(r.valid_ratio, 0.8);
  EXPECT_NEAR(r.affine[0].a, 1.0, 0.02);
  // Starting from identity, the error before alignment was far above the tolerance.
  EXPECT_GT(transErr(SE3(), truth), 0.05);
}

INSTANTIATE_TEST_SUITE_P(Pinhole, KnownMotion, ::testing::Values(false));
INSTANTIATE_TEST_SUITE_P(RadTan, KnownMotion, ::testing::Values(true));

TEST(Alignment, OffsetJumpAbsorbedByAffineTerm) {
  const PinholeRadTan cam = thermomap::testing::testCamera();
  const SE3 T_w_ref = SE3::fromXYZRPY(0, 0, -1.0, 0, 0, 0);
  const SE3 T_ref_tgt = SE3::fromXYZRPY(0.02, 0.01, 0.03, 0.003, 0.004, -0.006);
  Pair p = makePair(cam, T_w_ref, T_w_ref * T_ref_tgt, 1.0, 25.0);  // a NUC-like +25 count offset, noise
  AlignmentReference ref(p.ref.pyramid, cam, p.points);
  DirectAligner aligner;
  AlignmentParams ap;
  ap.max_iterations = 30;
  const AlignmentResult r = aligner.align(ref, p.tgt.pyramid, SE3(), Affine{}, ap);
  ASSERT_TRUE(r.ok);
  EXPECT_NEAR(r.affine[0].b + (r.affine[0].a - 1.0) * 7000.0, 25.0, 3.0);
  EXPECT_LT(transErr(r.T_cam_world, T_ref_tgt.inverse()), 3e-3);
  EXPECT_LT(rotErrDeg(r.T_cam_world, T_ref_tgt.inverse()), 0.05);
}

// A keyframe baseline of a metre along the optical axis: the floor and ceiling 2 m away loom by tens of
// percent. DSO's fixed pattern offsets compare differently sized patches there; the warped pattern does not.
// Both start from the coarse levels, whose smoothed images also pull the translation short; the finest
// level's nearly quadratic first pass (finest_gnc_nu) lets it undo that instead of locking it in.
TEST(Alignment, LoomingMotionRecoveredWithoutScaleBias) {
  const PinholeRadTan cam = thermomap::testing::testCamera();
  const SE3 T_w_ref = SE3::fromXYZRPY(0.3, 0.4, -3.0, 0.01, -0.02, 0.01);
  const SE3 T_ref_tgt = SE3::fromXYZRPY(0.05, -0.03, 1.2, 0.004, 0.01, -0.006);
  Pair p = makePair(cam, T_w_ref, T_w_ref * T_ref_tgt, 1.0);
  AlignmentReference ref(p.ref.pyramid, cam, p.points);
  const SE3 truth = T_ref_tgt.inverse();
  auto scaleOf = [&](bool warp, double gnc) {
    DirectAligner aligner;
    AlignmentParams ap;
    ap.warp_pattern = warp;
    ap.finest_gnc_nu = gnc;
    const SE3 init(truth.so3(), truth.translation() * 0.9);  // a prediction 10 % short
    const AlignmentResult r = aligner.align(ref, p.tgt.pyramid, init, Affine{}, ap);
    EXPECT_TRUE(r.ok);
    return r.T_cam_world.translation().dot(truth.translation()) / truth.translation().squaredNorm();
  };
  const double fixed = scaleOf(false, 0), warped = scaleOf(true, 0), both = scaleOf(true, 100);
  std::printf("translation scale: fixed pattern %.5f, warped %.5f, warped + quadratic pass %.5f\n", fixed, warped,
              both);
  EXPECT_NEAR(both, 1.0, 0.003);
  EXPECT_LT(std::abs(both - 1.0), std::abs(fixed - 1.0));
}

TEST(Alignment, WindowOfTwoReferencesAgreesWithTruth) {
  const PinholeRadTan cam = thermomap::testing::testCamera();
  SyntheticRoom room;
  const SE3 T_w_a = SE3::fromXYZRPY(0, 0, -1.5, 0, 0, 0);
  const SE3 T_w_b = SE3::fromXYZRPY(0.15, 0.02, -1.2, 0.0, 0.01, 0.02);
  const SE3 T_w_c = SE3::fromXYZRPY(0.2, 0.0, -1.0, 0.005, 0.015, 0.03);
  std::vector<std::unique_ptr<AlignmentReference>> refs;
  std::vector<TrackingFrame> frames;
  for (const SE3& T : {T_w_a, T_w_b}) {
    auto f = std::make_shared<ThermalFrame>(room.render(cam, T));
    TrackingFrame tf = TrackingFrame::build(f, 4);
    tf.ensureGradients();
    refs.push_back(std::make_unique<AlignmentReference>(
        tf.pyramid, cam, selectDepthPoints(room.depthPoints(cam, T, 2), cam, tf.pyramid.gx[0], tf.pyramid.gy[0], {})));
  }
  auto fc = std::make_shared<ThermalFrame>(room.render(cam, T_w_c));
  TrackingFrame tc = TrackingFrame::build(fc, 4);
  DirectAligner aligner;
  AlignmentParams ap;
  ap.max_iterations = 30;
  const SE3 init = (T_w_c * SE3::fromXYZRPY(0.01, -0.01, 0.02, 0.002, 0, -0.003)).inverse();
  const AlignmentResult r =
      aligner.alignWindow({refs[0].get(), refs[1].get()}, {T_w_a, T_w_b}, tc.pyramid, init, {{}, {}}, ap);
  ASSERT_TRUE(r.ok);
  EXPECT_LT(transErr(r.T_cam_world.inverse(), T_w_c), 1e-3);
  EXPECT_LT(rotErrDeg(r.T_cam_world.inverse(), T_w_c), 0.01);
  EXPECT_GT(r.information.trace(), 0);
}

TEST(Alignment, AnalyticJacobiansMatchNumeric) {
  const PinholeRadTan cam = thermomap::testing::testCamera(true);
  SyntheticRoom room;
  const SE3 T_w = SE3::fromXYZRPY(0, 0, -1.0, 0, 0, 0);
  auto f = std::make_shared<ThermalFrame>(room.render(cam, T_w));
  TrackingFrame tf = TrackingFrame::build(f, 4);
  tf.ensureGradients();
  const CameraPoints pts =
      selectDepthPoints(room.depthPoints(cam, T_w, 4), cam, tf.pyramid.gx[0], tf.pyramid.gy[0], {});
  AlignmentReference ref(tf.pyramid, cam, pts);
  for (int l = 0; l < 2; ++l) {
    const auto& L = ref.level(l);
    const PinholeRadTan cl = cam.atLevel(l);
    const ImageF& img = tf.pyramid.levels[std::size_t(l)];
    ASSERT_GT(L.n, 50);
    std::vector<double> rel;
    const double h = 1e-4;
    for (int i = 0; i < L.n; i += 7) {
      const Vec3 p(L.x[std::size_t(i)], L.y[std::size_t(i)], L.z[std::size_t(i)]);
      for (int j = 0; j < 6; ++j) {
        Vec6 d = Vec6::Zero();
        d(j) = h;
        const auto up = cl.project(SE3::exp(d) * p), um = cl.project(SE3::exp(-d) * p);
        for (int k = 0; k < kPatternSize; ++k) {
          const float ox = float(kPattern[k][0]), oy = float(kPattern[k][1]);
          const double num = (img.bilinear(float(up->x()) + ox, float(up->y()) + oy) -
                              img.bilinear(float(um->x()) + ox, float(um->y()) + oy)) /
                             (2 * h);
          const double ana = L.jac[std::size_t(i) * 48 + std::size_t(j) * 8 + std::size_t(k)];
          if (std::abs(num) > 20.0) rel.push_back(std::abs(ana - num) / std::abs(num));
        }
      }
    }
    ASSERT_GT(rel.size(), 100u);
    std::sort(rel.begin(), rel.end());
    EXPECT_LT(rel[rel.size() / 2], 0.05) << "level " << l;  // central-difference gradients vs bilinear slope
  }
}

// The constant-velocity prior: negligible where the image constrains the pose, dominant when it is strong.
TEST(Alignment, MotionPriorWeighsAgainstTheImage) {
  const PinholeRadTan cam = thermomap::testing::testCamera(false);
  const SE3 T_w_ref = SE3::fromXYZRPY(0.1, -0.2, -1.0, 0.01, -0.02, 0.03);
  const SE3 T_ref_tgt = SE3::fromXYZRPY(0.04, -0.015, 0.06, 0.006, -0.012, 0.017);
  Pair p = makePair(cam, T_w_ref, T_w_ref * T_ref_tgt);
  AlignmentReference ref(p.ref.pyramid, cam, p.points);
  DirectAligner aligner;
  AlignmentParams ap;
  ap.max_iterations = 30;
  ap.convergence_eps = 1e-7;
  const SE3 truth = T_ref_tgt.inverse();
  ap.use_prior = true;
  ap.prior_center = SE3::fromXYZRPY(0.03, 0, 0, 0, 0, 0) * truth;  // 3 cm off the truth
  // Per-frame sigma of the tracker's default-scale prior (5 mm, 0.2 deg): the textured image wins.
  ap.prior_information << Vec3::Constant(1.0 / std::pow(0.2 * M_PI / 180, 2)), Vec3::Constant(1.0 / (0.005 * 0.005));
  const AlignmentResult weak = aligner.align(ref, p.tgt.pyramid, SE3(), Affine{}, ap);
  ASSERT_TRUE(weak.ok);
  EXPECT_LT(transErr(weak.T_cam_world, truth), 2e-3);
  // A very strong prior holds the pose at its centre whatever the image says.
  ap.prior_information = Vec6::Constant(1e12);
  const AlignmentResult strong = aligner.align(ref, p.tgt.pyramid, SE3(), Affine{}, ap);
  ASSERT_TRUE(strong.ok);
  EXPECT_LT(transErr(strong.T_cam_world, ap.prior_center), 1e-4);
  EXPECT_GT(transErr(strong.T_cam_world, truth), 0.025);
}

// The sampler's coherent count (the textureless test's input) is what a coherent-gradient selection picks.
// On a view whose only structure is a per-pixel pattern (a plain wall: constant level plus fixed pattern) the
// ordinary selection still finds points everywhere, the coherent one almost none.
TEST(DepthSampling, CoherentCountMatchesTheCoherentSelection) {
  const PinholeRadTan cam = thermomap::testing::testCamera();
  SyntheticRoom room;
  const SE3 T = SE3::fromXYZRPY(0, 0, -3.0, 0, 0.05, 0);
  const ThermalFrame textured = room.render(cam, T, 0, 0, 0.0, 1);
  ThermalFrame wall = textured;
  for (std::size_t p = 0; p < wall.counts.size(); ++p) {
    std::uint32_t h = std::uint32_t(p) * 2246822519u;  // a per-pixel hash: no spatial structure
    h ^= h >> 15;
    h *= 3266489917u;
    h ^= h >> 13;
    wall.counts[p] = std::uint16_t(8000 + int(h % 7) - 3);
  }
  const CameraPoints depth = room.depthPoints(cam, T, 2);
  for (const ThermalFrame* img : std::initializer_list<const ThermalFrame*>{&textured, &wall}) {
    TrackingFrame tf = TrackingFrame::build(std::make_shared<ThermalFrame>(*img), 4);
    tf.ensureGradients();
    DepthSamplingParams dp;
    dp.max_points = 100000;  // no cap: the counts themselves are compared
    DepthSamplingStats st;
    const CameraPoints plain = selectDepthPoints(depth, cam, tf.pyramid.gx[0], tf.pyramid.gy[0], dp, &st);
    dp.coherent_gradient = true;
    const CameraPoints coherent = selectDepthPoints(depth, cam, tf.pyramid.gx[0], tf.pyramid.gy[0], dp, nullptr);
    EXPECT_EQ(st.coherent, coherent.size());
    EXPECT_EQ(st.selected, plain.size());
    if (img == &textured) {
      EXPECT_GT(st.coherent, 100u);
    } else {
      EXPECT_GT(st.selected, 500u);
      EXPECT_LT(double(st.coherent), 0.1 * double(st.selected)) << st.coherent << " of " << st.selected;
    }
  }
}

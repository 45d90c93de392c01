// Direct alignment on the simulator's campus at night (320x256): pairs of frames a third of a second apart
// (about 2 m of driving), depth from the renderer's truth, aligned starting from the true motion. Measures
// the translation scale the aligner settles on. The coarse levels (smoothed images that mix near and far
// surfaces) pull the translation short, and with DSO's fixed pattern offsets and nu = 5 weights from the
// first fine iteration the finest level keeps most of that; the warped pattern with a nearly quadratic
// first pass at the finest level gets closer to the truth.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "thermomap/sim/session_sim.h"
#include "thermomap/tracking/direct_aligner.h"
#include "thermomap/tracking/tracking_frame.h"

using namespace thermomap;

namespace {

struct SimPair {
  TrackingFrame ref, tgt;
  CameraPoints points;
  SE3 T_tgt_ref;
};

std::vector<SimPair> campusPairs() {
  sim::SimOptions o;
  o.scene = "campus-loop";
  o.profile = "night";
  o.fast = true;
  sim::SimSetup s = sim::loadSimSetup(o);
  // Artefact-free frames isolate the aligner's own bias. With the camera's static patterns (vignetting of
  // 0.3 K, fixed pattern) against the night scene's 0.3-0.6 K texture, every variant comes out a further
  // ~1 % short (they pull towards no motion); docs/tracking.md has the figures.
  s.camera.disableArtefacts();
  sim::ThermalCameraSim cam(s.scene, s.camera, 7);
  const PinholeRadTan K = s.camera.intrinsics;
  auto pose = [&](double t) { return s.T_world_cam(t); };
  std::vector<SimPair> pairs;
  for (double t = 1.0; t < 12.0; t += 1.0) {
    SimPair p;
    const double t2 = t + 10.0 / 30.0;
    auto fr = std::make_shared<ThermalFrame>(cam.render(pose, t));
    auto ft = std::make_shared<ThermalFrame>(cam.render(pose, t2));
    p.ref = TrackingFrame::build(fr, 4);
    p.ref.ensureGradients();
    p.tgt = TrackingFrame::build(ft, 4);
    const sim::ThermalTruth truth = cam.renderTruth(s.T_world_cam(t), t);
    CameraPoints all;
    for (int v = 0; v < K.height; v += 2)
      for (int u = (v / 2) % 2; u < K.width; u += 2) {
        const float z = truth.depth_m[std::size_t(v) * K.width + u];
        if (z > 0) all.push_back((K.unproject(Eigen::Vector2d(u, v)) * double(z)).cast<float>());
      }
    p.points = selectDepthPoints(all, K, p.ref.pyramid.gx[0], p.ref.pyramid.gy[0], DepthSamplingParams{});
    p.T_tgt_ref = s.T_world_cam(t2).inverse() * s.T_world_cam(t);
    pairs.push_back(std::move(p));
  }
  return pairs;
}

double medianScale(const std::vector<SimPair>& pairs, const PinholeRadTan& K, bool warp, double gnc_nu) {
  std::vector<double> ratios;
  for (const SimPair& p : pairs) {
    AlignmentParams ap;
    ap.warp_pattern = warp;
    ap.finest_gnc_nu = gnc_nu;
    DirectAligner aligner;
    const AlignmentReference ref(p.ref.pyramid, K, p.points);
    const AlignmentResult r = aligner.align(ref, p.tgt.pyramid, p.T_tgt_ref, Affine{}, ap);  // from the truth
    EXPECT_TRUE(r.ok);
    const Vec3 t = p.T_tgt_ref.translation();
    ratios.push_back(r.T_cam_world.translation().dot(t) / t.squaredNorm());
  }
  std::sort(ratios.begin(), ratios.end());
  return ratios[ratios.size() / 2];
}

}  // namespace

TEST(AlignmentSim, CampusPairsRecoverTheTranslationScale) {
  const std::vector<SimPair> pairs = campusPairs();
  ASSERT_EQ(pairs.size(), 11u);
  for (const SimPair& p : pairs) ASSERT_GT(p.points.size(), 100u);
  const PinholeRadTan K = sim::loadSimSetup([] {
                            sim::SimOptions o;
                            o.scene = "campus-loop";
                            o.profile = "night";
                            o.fast = true;
                            return o;
                          }())
                              .camera.intrinsics;
  const double fixed = medianScale(pairs, K, false, 0), warped = medianScale(pairs, K, true, 0),
               both = medianScale(pairs, K, true, 100);
  std::printf("median translation scale over %zu pairs: fixed pattern %.4f, warped %.4f, warped + quadratic pass %.4f\n",
              pairs.size(), fixed, warped, both);
  EXPECT_NEAR(both, 1.0, 0.01);
  EXPECT_LT(std::abs(both - 1.0), std::abs(fixed - 1.0));
}

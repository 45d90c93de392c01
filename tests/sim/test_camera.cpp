// Thermal camera simulator: geometry against the LiDAR, and each artefact switched on and off and measured.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "thermomap/sim/session_sim.h"

using namespace thermomap;
using namespace thermomap::sim;

namespace {

SimSetup setupFor(const std::string& scene, bool fast = true) {
  SimOptions o;
  o.scene = scene;
  o.fast = fast;
  return loadSimSetup(o);
}

double mean(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0) / double(v.size()); }
double stddev(const std::vector<double>& v) {
  const double m = mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / double(v.size()));
}
std::vector<double> diff(const std::vector<float>& a, const std::vector<float>& b) {
  std::vector<double> d(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) d[i] = double(a[i]) - double(b[i]);
  return d;
}

// Pose function for a static camera.
std::function<SE3(double)> still(const SE3& T) {
  return [T](double) { return T; };
}

}  // namespace

TEST(SimCamera, LidarPointProjectsOntoItsSurfaceTemperature) {
  SimSetup s = setupFor("building-corridor", /*fast=*/false);
  ThermalCameraConfig cc = s.camera;
  cc.disableArtefacts();
  ThermalCameraSim cam(s.scene, cc, 1);
  LidarConfig lc = s.lidar;
  lc.range_noise = false;
  Vlp16Sim lidar(s.scene, lc, 1);
  const double t = 3.0;
  const SE3 T_wc = s.T_world_cam(t);
  const SE3 T_wl = T_wc * s.T_cam_lidar;  // rig held still at time t
  std::vector<LidarPacket> packets;
  std::vector<SimLidarReturn> truth;
  lidar.fire(0.0, 0.1, [&](double) { return T_wl; }, packets, &truth);
  const std::vector<float> K = cam.renderKelvin(still(T_wc), t);
  const ThermalTruth gt = cam.renderTruth(T_wc, t);
  const auto& intr = cc.intrinsics;
  std::vector<double> err;
  std::size_t depth_ok = 0, tested = 0;
  for (const auto& r : truth) {
    const Vec3 pc = s.T_cam_lidar * r.point_lidar;  // the LiDAR point in the camera
    const auto uv = intr.project(pc, 0.3);
    if (!uv || !intr.inImage(*uv, 2)) continue;
    const int u = int(std::lround(uv->x())), v = int(std::lround(uv->y()));
    const double surface = s.scene.apparentTemperatureK(r.material, r.point_world, t, r.object);
    // Bilinear read of the rendered image at the projected position.
    const int u0 = int(std::floor(uv->x())), v0 = int(std::floor(uv->y()));
    const double a = uv->x() - u0, b = uv->y() - v0;
    auto at = [&](int x, int y) { return double(K[std::size_t(y) * intr.width + x]); };
    const double img = (1 - a) * (1 - b) * at(u0, v0) + a * (1 - b) * at(u0 + 1, v0) + (1 - a) * b * at(u0, v0 + 1) +
                       a * b * at(u0 + 1, v0 + 1);
    err.push_back(std::abs(img - surface));
    ++tested;
    // The depth the camera sees there is the LiDAR point's depth unless the camera/LiDAR parallax hides it.
    if (std::abs(gt.depth_m[std::size_t(v) * intr.width + u] - pc.z()) < 0.02 * pc.z() + 0.02) ++depth_ok;
  }
  ASSERT_GT(tested, 3000u);
  std::sort(err.begin(), err.end());
  EXPECT_LT(err[err.size() / 2], 0.02);       // median
  EXPECT_LT(err[err.size() * 9 / 10], 0.15);  // material edges and occlusion parallax are the rest
  EXPECT_GT(double(depth_ok) / tested, 0.9);
}

TEST(SimCamera, TemporalNoiseHasTheConfiguredNetd) {
  SimSetup s = setupFor("tunnel-square");
  ThermalCameraConfig c = s.camera;
  c.disableArtefacts();
  c.temporal_noise = true;
  c.netd_k = 0.05;
  ThermalCameraSim cam(s.scene, c, 4);
  const SE3 T = s.T_world_cam(1.0);
  const auto a = cam.renderKelvin(still(T), 1.0);
  const auto b = cam.renderKelvin(still(T), 1.0 + 1.0 / 30);
  const double netd = stddev(diff(a, b)) / std::sqrt(2.0);
  EXPECT_NEAR(netd, 0.05, 0.003);
  c.temporal_noise = false;
  ThermalCameraSim quiet(s.scene, c, 4);
  EXPECT_EQ(quiet.renderKelvin(still(T), 1.0), quiet.renderKelvin(still(T), 1.0));
  EXPECT_LT(stddev(diff(quiet.renderKelvin(still(T), 1.0), quiet.renderKelvin(still(T), 1.0 + 1.0 / 30))), 1e-3);
}

TEST(SimCamera, FixedPatternIsConstantOverTimeAndHasColumnStripes) {
  SimSetup s = setupFor("tunnel-square");
  ThermalCameraConfig c = s.camera;
  c.disableArtefacts();
  ThermalCameraSim clean(s.scene, c, 4);
  c.fixed_pattern = true;
  c.fpn_offset_k = 0.08;
  c.column_stripe_k = 0.05;
  c.fpn_gain_sigma = 0.0;
  ThermalCameraSim fpn(s.scene, c, 4);
  const SE3 T = s.T_world_cam(1.0);
  const auto d1 = diff(fpn.renderKelvin(still(T), 1.0), clean.renderKelvin(still(T), 1.0));
  const auto d2 = diff(fpn.renderKelvin(still(T), 2.0), clean.renderKelvin(still(T), 2.0));
  for (std::size_t i = 0; i < d1.size(); i += 97) EXPECT_NEAR(d1[i], d2[i], 1e-4);
  EXPECT_NEAR(stddev(d1), std::hypot(0.08, 0.05), 0.01);
  // Column means carry the stripes.
  const int W = c.intrinsics.width, H = c.intrinsics.height;
  std::vector<double> cols(W, 0);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) cols[u] += d1[std::size_t(v) * W + u] / H;
  EXPECT_NEAR(stddev(cols), 0.05, 0.012);
}

TEST(SimCamera, BlurVignettingAndSupersamplingChangeTheImageAsExpected) {
  SimSetup s = setupFor("building-corridor");
  ThermalCameraConfig c = s.camera;
  c.disableArtefacts();
  const SE3 T = s.T_world_cam(2.0);
  ThermalCameraSim sharp(s.scene, c, 4);
  const auto base = sharp.renderKelvin(still(T), 2.0);
  const int W = c.intrinsics.width, H = c.intrinsics.height;
  // Mean squared horizontal gradient: high-frequency energy (total variation alone is kept by a blur).
  auto hf = [&](const std::vector<float>& img) {
    double g = 0;
    for (int v = 0; v < H; ++v)
      for (int u = 1; u < W; ++u) g += std::pow(img[std::size_t(v) * W + u] - img[std::size_t(v) * W + u - 1], 2);
    return g / (double(W - 1) * H);
  };
  ThermalCameraConfig cb = c;
  cb.blur = true;
  cb.blur_sigma_px = 1.0;
  ThermalCameraSim blurred(s.scene, cb, 4);
  EXPECT_LT(hf(blurred.renderKelvin(still(T), 2.0)), 0.6 * hf(base));

  ThermalCameraConfig cv = c;
  cv.vignetting = true;
  cv.vignetting_k = 0.3;
  ThermalCameraSim vig(s.scene, cv, 4);
  const auto d = diff(vig.renderKelvin(still(T), 2.0), base);
  EXPECT_NEAR(d[0], -0.3 * (std::pow(std::hypot((W - 1) / 2.0, (H - 1) / 2.0) / std::hypot(W / 2.0, H / 2.0), 2)), 1e-3);
  EXPECT_NEAR(d[std::size_t(H / 2) * W + W / 2], 0.0, 1e-3);

  ThermalCameraConfig ca = c;
  ca.samples_per_pixel = 4;
  ThermalCameraSim aa(s.scene, ca, 4);
  const auto img_aa = aa.renderKelvin(still(T), 2.0);
  EXPECT_LT(hf(img_aa), hf(base));  // edges are averaged over the pixel footprint
  EXPECT_GT(stddev(diff(img_aa, base)), 0.005);
}

TEST(SimCamera, LagSmearsOnlyWhenMoving) {
  SimSetup s = setupFor("tunnel-horseshoe");
  ThermalCameraConfig c = s.camera;
  c.disableArtefacts();
  ThermalCameraSim nolag(s.scene, c, 4);
  c.lag = true;
  c.lag_tau_s = 0.01;
  c.samples_per_pixel = 4;
  ThermalCameraSim lag(s.scene, c, 4);
  ThermalCameraConfig c4 = c;
  c4.lag = false;
  ThermalCameraSim aa(s.scene, c4, 4);
  const SE3 T = s.T_world_cam(5.0);
  // Static: lag changes nothing (same spatial samples).
  EXPECT_LT(stddev(diff(lag.renderKelvin(still(T), 5.0), aa.renderKelvin(still(T), 5.0))), 1e-4);
  // Fast pan (2 rad/s): lagged samples look back along the motion.
  auto pan = [&](double t) { return T * SE3(SO3::exp(Vec3(0, 2.0 * (t - 5.0), 0)), Vec3::Zero()); };
  EXPECT_GT(stddev(diff(lag.renderKelvin(pan, 5.0), aa.renderKelvin(pan, 5.0))), 0.02);
  (void)nolag;
}

TEST(SimCamera, NucFreezesFramesThenJumpsTheOffset) {
  SimSetup s = setupFor("tunnel-square");
  ThermalCameraConfig c = s.camera;
  c.disableArtefacts();
  c.nuc = true;
  c.nuc_first_s = 1.0;
  c.nuc_period_s = 100;
  c.nuc_freeze_s = 0.5;
  c.nuc_offset_jump_k = 0.3;
  ThermalCameraSim cam(s.scene, c, 11);
  c.nuc = false;
  ThermalCameraSim ref(s.scene, c, 11);
  auto pose = [&](double t) { return s.T_world_cam(t); };
  ThermalFrame before = cam.render(pose, 0.9, 0);
  EXPECT_FALSE(cam.frozenAt(0.9));
  EXPECT_TRUE(cam.frozenAt(1.2));
  ThermalFrame f1 = cam.render(pose, 1.1, 1);
  ThermalFrame f2 = cam.render(pose, 1.4, 2);
  EXPECT_EQ(f1.counts, before.counts);  // frozen: the last image repeats while the camera moves on
  EXPECT_EQ(f2.counts, before.counts);
  EXPECT_NE(f2.stamp_ns, before.stamp_ns);
  const auto after = cam.renderKelvin(pose, 1.6);
  const auto d = diff(after, ref.renderKelvin(pose, 1.6));
  const double jump = mean(d);
  EXPECT_GT(std::abs(jump), 1e-3);
  EXPECT_LT(stddev(d), 1e-4);  // a global offset
  EXPECT_FALSE(cam.frozenAt(1.6));
}

TEST(SimCamera, CountsAreTemperatureLinearWith14Bits) {
  SimSetup s = setupFor("tunnel-square");
  ThermalCameraConfig c = s.camera;
  c.disableArtefacts();
  ThermalCameraSim cam(s.scene, c, 1);
  const SE3 T = s.T_world_cam(1.0);
  const ThermalFrame f = cam.render(T, 1.0);
  const auto K = cam.renderKelvin(still(T), 1.0);
  ASSERT_EQ(f.width, 320);
  ASSERT_EQ(f.height, 256);
  for (std::size_t i = 0; i < K.size(); i += 31) {
    EXPECT_LT(f.counts[i], 1 << 14);
    EXPECT_NEAR(f.counts[i] * 0.04, K[i], 0.0201);
  }
}

// calibration.yaml: canonical round trip, the matrix form, and errors naming file and key path.
#include <gtest/gtest.h>

#include <cmath>

#include "test_session_util.h"
#include "thermomap/io/calibration.h"
#include "thermomap/io/types.h"

using namespace thermomap;
using testutil::TempDir;

namespace {

RigCalibration sample() {
  RigCalibration c;
  c.camera.width = 640;
  c.camera.height = 512;
  c.camera.fx = 532.123456789012;
  c.camera.fy = 531.5;
  c.camera.cx = 319.75;
  c.camera.cy = 255.25;
  c.camera.k1 = -0.31;
  c.camera.k2 = 0.12;
  c.camera.p1 = 1e-4;
  c.camera.p2 = -2e-4;
  c.camera.k3 = -0.015;
  c.radiometry.mode = Radiometry::Mode::Planck;
  c.radiometry.planck = {364058, 1428, 1, -228, 1};
  c.radiometry.emissivity = 0.94;
  c.radiometry.reflected_temp_k = 293.15;
  c.radiometry.kelvin_per_count = 0.04;
  c.T_cam_lidar = SE3::fromXYZRPY(0.05, -0.12, 0.031, 0.1, -1.45, 1.6);
  c.has_nominal = true;
  c.T_cam_lidar_nominal = SE3::fromXYZRPY(0.0, -0.1, 0.0, 0.0, -M_PI / 2, M_PI / 2);
  c.time_offset_s = -0.0125;
  return c;
}

const char* kGood = R"(format: thermomap-calibration
version: 1
camera:
  model: pinhole-radtan
  width: 640
  height: 512
  fx: 500
  fy: 501
  cx: 320
  cy: 256
  distortion: {k1: -0.1, k2: 0.01, p1: 0, p2: 0, k3: 0}
radiometry:
  mode: temperature_linear
  kelvin_per_count: 0.04
  offset_k: 0
T_cam_lidar:
  translation: [0.1, 0.2, 0.3]
  rotation_xyzw: [0, 0, 0, 1]
time_offset_s: 0.002
)";

std::string errorFor(const TempDir& tmp, const std::string& yaml) {
  const std::string path = tmp / "calibration.yaml";
  testutil::writeText(path, yaml);
  try {
    loadCalibrationYaml(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "<no InputError>";
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const auto p = s.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  if (p != std::string::npos) s.replace(p, from.size(), to);
  return s;
}

}  // namespace

TEST(CalibrationYaml, RoundTrip) {
  TempDir tmp("calib");
  const RigCalibration c = sample();
  saveCalibrationYaml(c, tmp / "calibration.yaml");
  const RigCalibration d = loadCalibrationYaml(tmp / "calibration.yaml");
  EXPECT_EQ(d.camera.width, 640);
  EXPECT_EQ(d.camera.height, 512);
  EXPECT_DOUBLE_EQ(d.camera.fx, c.camera.fx);
  EXPECT_DOUBLE_EQ(d.camera.fy, c.camera.fy);
  EXPECT_DOUBLE_EQ(d.camera.cx, c.camera.cx);
  EXPECT_DOUBLE_EQ(d.camera.cy, c.camera.cy);
  EXPECT_DOUBLE_EQ(d.camera.k1, c.camera.k1);
  EXPECT_DOUBLE_EQ(d.camera.k2, c.camera.k2);
  EXPECT_DOUBLE_EQ(d.camera.p1, c.camera.p1);
  EXPECT_DOUBLE_EQ(d.camera.p2, c.camera.p2);
  EXPECT_DOUBLE_EQ(d.camera.k3, c.camera.k3);
  EXPECT_EQ(d.radiometry.mode, Radiometry::Mode::Planck);
  EXPECT_DOUBLE_EQ(d.radiometry.planck.R1, 364058);
  EXPECT_DOUBLE_EQ(d.radiometry.planck.B, 1428);
  EXPECT_DOUBLE_EQ(d.radiometry.planck.O, -228);
  EXPECT_DOUBLE_EQ(d.radiometry.emissivity, 0.94);
  EXPECT_DOUBLE_EQ(d.radiometry.reflected_temp_k, 293.15);
  EXPECT_LT((d.T_cam_lidar.matrix() - c.T_cam_lidar.matrix()).cwiseAbs().maxCoeff(), 1e-12);
  ASSERT_TRUE(d.has_nominal);
  EXPECT_LT((d.T_cam_lidar_nominal.matrix() - c.T_cam_lidar_nominal.matrix()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_DOUBLE_EQ(d.time_offset_s, -0.0125);

  // Linear mode round trip too.
  RigCalibration lin = c;
  lin.radiometry.mode = Radiometry::Mode::TemperatureLinear;
  lin.radiometry.kelvin_per_count = 0.4;
  lin.radiometry.offset_k = 1.5;
  lin.has_nominal = false;
  saveCalibrationYaml(lin, tmp / "lin.yaml");
  const RigCalibration e = loadCalibrationYaml(tmp / "lin.yaml");
  EXPECT_EQ(e.radiometry.mode, Radiometry::Mode::TemperatureLinear);
  EXPECT_DOUBLE_EQ(e.radiometry.kelvin_per_count, 0.4);
  EXPECT_DOUBLE_EQ(e.radiometry.offset_k, 1.5);
  EXPECT_FALSE(e.has_nominal);
}

TEST(CalibrationYaml, HandWrittenAndMatrixForms) {
  TempDir tmp("calib2");
  testutil::writeText(tmp / "calibration.yaml", kGood);
  const RigCalibration c = loadCalibrationYaml(tmp / "calibration.yaml");
  EXPECT_DOUBLE_EQ(c.camera.fx, 500);
  EXPECT_DOUBLE_EQ(c.camera.k1, -0.1);
  EXPECT_EQ(c.radiometry.mode, Radiometry::Mode::TemperatureLinear);
  EXPECT_DOUBLE_EQ(c.radiometry.kelvin_per_count, 0.04);
  EXPECT_DOUBLE_EQ(c.T_cam_lidar.translation().y(), 0.2);
  EXPECT_DOUBLE_EQ(c.time_offset_s, 0.002);
  EXPECT_FALSE(c.has_nominal);

  // 4x4 row-major matrix: LiDAR x forward -> camera z forward.
  const std::string m = replaced(kGood, "  translation: [0.1, 0.2, 0.3]\n  rotation_xyzw: [0, 0, 0, 1]\n",
                                 "  matrix:\n    - [0, -1, 0, 0.1]\n    - [0, 0, -1, 0.2]\n    - [1, 0, 0, 0.3]\n"
                                 "    - [0, 0, 0, 1]\n");
  testutil::writeText(tmp / "m.yaml", m);
  const RigCalibration d = loadCalibrationYaml(tmp / "m.yaml");
  const Vec3 p = d.T_cam_lidar * Vec3(5, 0, 0);  // 5 m ahead of the LiDAR
  EXPECT_NEAR(p.x(), 0.1, 1e-12);
  EXPECT_NEAR(p.y(), 0.2, 1e-12);
  EXPECT_NEAR(p.z(), 5.3, 1e-12);
  // The same rotation as a quaternion gives the same transform.
  RigCalibration q = d;
  saveCalibrationYaml(q, tmp / "q.yaml");
  EXPECT_LT((loadCalibrationYaml(tmp / "q.yaml").T_cam_lidar.matrix() - d.T_cam_lidar.matrix()).cwiseAbs().maxCoeff(),
            1e-12);
}

TEST(CalibrationYaml, ErrorsNameFileAndKeyPath) {
  TempDir tmp("calibbad");
  struct Case {
    std::string yaml, must1, must2;
  };
  const std::vector<Case> cases = {
      {replaced(kGood, "  fx: 500\n", ""), "camera.fx", "missing"},
      {replaced(kGood, "fx: 500", "fx: abc"), "camera.fx", "expected a number"},
      {replaced(kGood, "fx: 500", "fx: [1, 2]"), "camera.fx", "expected a number"},
      {replaced(kGood, "width: 640", "width: 640.5"), "camera.width", "integer"},
      {replaced(kGood, "mode: temperature_linear", "mode: magic"), "radiometry.mode", "magic"},
      {replaced(kGood, "  kelvin_per_count: 0.04\n", ""), "radiometry.kelvin_per_count", "missing"},
      {replaced(kGood, "rotation_xyzw: [0, 0, 0, 1]", "rotation_xyzw: [0, 0, 0, 2]"), "T_cam_lidar.rotation_xyzw",
       "unit quaternion"},
      {replaced(kGood, "rotation_xyzw: [0, 0, 0, 1]", "rotation_xyzw: [0, 0, 1]"), "T_cam_lidar.rotation_xyzw",
       "expected 4 numbers"},
      {replaced(kGood, "T_cam_lidar:\n  translation: [0.1, 0.2, 0.3]\n  rotation_xyzw: [0, 0, 0, 1]\n", ""),
       "T_cam_lidar", "missing"},
      {replaced(kGood, "  translation: [0.1, 0.2, 0.3]\n  rotation_xyzw: [0, 0, 0, 1]\n",
                "  matrix: [[2, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]\n"),
       "T_cam_lidar.matrix", "not a rotation"},
      {replaced(kGood, "time_offset_s: 0.002", "time_offset_s: soon"), "time_offset_s", "expected a number"},
      {replaced(kGood, "format: thermomap-calibration", "format: kalibr"), "format", "kalibr"},
      {replaced(kGood, "  cy: 256\n", "  cy: 256\n  time_constant_s: 10\n"), "camera.time_constant_s", "[0, 1]"},
      {replaced(kGood, "  cy: 256\n", "  cy: 256\n  time_constant_s: -0.01\n"), "camera.time_constant_s", "[0, 1]"},
      {replaced(kGood, "camera:\n", "camera: [\n"), "line", "YAML"},
  };
  for (const Case& c : cases) {
    const std::string msg = errorFor(tmp, c.yaml);
    EXPECT_NE(msg.find("calibration.yaml"), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.must1), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.must2), std::string::npos) << msg;
  }
  // Exactly the documented shape for the common case.
  const std::string msg = errorFor(tmp, replaced(kGood, "  fx: 500\n", ""));
  EXPECT_NE(msg.find("calibration.yaml: camera.fx: missing"), std::string::npos) << msg;
  // Missing file.
  try {
    loadCalibrationYaml(tmp / "nope.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nope.yaml"), std::string::npos);
  }
}

// The camera's time constant (the image lag the tracker compensates): read, written, and assumed when absent.
TEST(CalibrationYaml, CameraTimeConstantAndTheLagAssumedWithoutIt) {
  TempDir tmp("calibtau");
  const std::string path = tmp / "calibration.yaml";
  testutil::writeText(path, kGood);
  RigCalibration c = loadCalibrationYaml(path);
  EXPECT_LT(c.camera_time_constant_s, 0);  // not given
  EXPECT_DOUBLE_EQ(imageLagS(c), kTypicalBolometerTimeConstantS);  // a thermal camera: a bolometer's lag
  c.radiometric = false;
  EXPECT_DOUBLE_EQ(imageLagS(c), 0.0);  // an 8-bit camera: none
  // Not written when not given, so a file saved again keeps relying on the assumption.
  saveCalibrationYaml(loadCalibrationYaml(path), tmp / "again.yaml");
  EXPECT_LT(loadCalibrationYaml(tmp / "again.yaml").camera_time_constant_s, 0);
  // Given: it is what the tracker uses, 0 included (a camera without lag), and it survives a round trip.
  testutil::writeText(path, replaced(kGood, "  cy: 256\n", "  cy: 256\n  time_constant_s: 0.0085\n"));
  c = loadCalibrationYaml(path);
  EXPECT_DOUBLE_EQ(imageLagS(c), 0.0085);
  saveCalibrationYaml(c, tmp / "again.yaml");
  EXPECT_DOUBLE_EQ(loadCalibrationYaml(tmp / "again.yaml").camera_time_constant_s, 0.0085);
  testutil::writeText(path, replaced(kGood, "  cy: 256\n", "  cy: 256\n  time_constant_s: 0\n"));
  EXPECT_DOUBLE_EQ(imageLagS(loadCalibrationYaml(path)), 0.0);
}

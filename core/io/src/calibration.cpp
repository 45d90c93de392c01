// calibration.yaml: read with key-path errors, written in the canonical form (docs/session-format.md).
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>

#include "calibration_yaml_util.h"
#include "thermomap/io/calibration.h"

namespace thermomap {
namespace {

using namespace yamlutil;

std::vector<double> numberList(const Doc& d, const YAML::Node& n, const std::string& key, std::size_t expected) {
  if (!n.IsSequence()) fail(d, key, "expected a list of " + std::to_string(expected) + " numbers");
  std::vector<double> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const YAML::Node& e = n[i];
    if (e.IsSequence()) {
      for (std::size_t j = 0; j < e.size(); ++j)
        out.push_back(number(d, e[j], key + "[" + std::to_string(i) + "][" + std::to_string(j) + "]"));
    } else {
      out.push_back(number(d, e, key + "[" + std::to_string(i) + "]"));
    }
  }
  if (out.size() != expected)
    fail(d, key, "expected " + std::to_string(expected) + " numbers, found " + std::to_string(out.size()));
  return out;
}

// A pose: canonical {translation: [x y z], rotation_xyzw: [qx qy qz qw]}, or {matrix: 4x4 row-major}.
SE3 readPose(const Doc& d, const YAML::Node& n, const std::string& key) {
  if (!n.IsMap()) fail(d, key, "expected a mapping with translation + rotation_xyzw, or matrix");
  const bool has_matrix = has(n, "matrix");
  const bool has_q = has(n, "rotation_xyzw") || has(n, "translation");
  if (has_matrix && has_q) fail(d, key, "give either matrix or translation + rotation_xyzw, not both");
  if (has_matrix) {
    const std::string mk = key + ".matrix";
    const auto v = numberList(d, n["matrix"], mk, 16);
    Eigen::Matrix4d T;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) T(r, c) = v[std::size_t(r * 4 + c)];
    if (std::abs(T(3, 0)) > 1e-9 || std::abs(T(3, 1)) > 1e-9 || std::abs(T(3, 2)) > 1e-9 ||
        std::abs(T(3, 3) - 1) > 1e-9)
      fail(d, mk, "last row must be [0, 0, 0, 1]");
    const Eigen::Matrix3d R = T.block<3, 3>(0, 0);
    const double orth = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    if (orth > 1e-6 || R.determinant() < 0)
      fail(d, mk, "upper-left 3x3 block is not a rotation (|R^T R - I| = " + std::to_string(orth) +
                      ", det = " + std::to_string(R.determinant()) + ")");
    return SE3(T);
  }
  const auto t = numberList(d, required(d, n, key, "translation"), key + ".translation", 3);
  const auto q = numberList(d, required(d, n, key, "rotation_xyzw"), key + ".rotation_xyzw", 4);
  const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (std::abs(norm - 1.0) > 1e-3)
    fail(d, key + ".rotation_xyzw", "expected a unit quaternion [x, y, z, w], norm is " + std::to_string(norm));
  const Eigen::Quaterniond quat(q[3], q[0], q[1], q[2]);  // Eigen's constructor takes w first
  return SE3(SO3(quat), Vec3(t[0], t[1], t[2]));
}

void emitPose(YAML::Emitter& out, const SE3& T) {
  const Eigen::Quaterniond& q = T.so3().quaternion();
  out << YAML::BeginMap;
  out << YAML::Key << "translation" << YAML::Value << YAML::Flow << YAML::BeginSeq << shortest(T.translation().x())
      << shortest(T.translation().y()) << shortest(T.translation().z()) << YAML::EndSeq;
  out << YAML::Key << "rotation_xyzw" << YAML::Value << YAML::Flow << YAML::BeginSeq << shortest(q.x())
      << shortest(q.y()) << shortest(q.z()) << shortest(q.w()) << YAML::EndSeq;
  out << YAML::EndMap;
}

}  // namespace

RigCalibration loadCalibrationYaml(const std::string& path) {
  const Doc d = load(path, path);
  const YAML::Node& root = d.root;
  RigCalibration c;

  if (has(root, "format")) {
    const std::string f = text(d, root["format"], "format");
    if (f != "thermomap-calibration") fail(d, "format", "expected 'thermomap-calibration', found '" + f + "'");
  }
  if (has(root, "version")) {
    const long long v = integer(d, root["version"], "version");
    if (v != 1) fail(d, "version", "unsupported version " + std::to_string(v) + " (this reader knows 1)");
  }

  // camera
  const YAML::Node cam = required(d, root, "", "camera");
  if (!cam.IsMap()) fail(d, "camera", "expected a mapping");
  if (has(cam, "model")) {
    const std::string m = text(d, cam["model"], "camera.model");
    if (m != "pinhole-radtan" && m != "pinhole")
      fail(d, "camera.model", "unsupported camera model '" + m + "' (expected pinhole-radtan)");
  }
  const long long w = requiredInteger(d, cam, "camera", "width");
  const long long h = requiredInteger(d, cam, "camera", "height");
  if (w <= 0 || w > 65535) fail(d, "camera.width", "expected a positive image width, found " + std::to_string(w));
  if (h <= 0 || h > 65535) fail(d, "camera.height", "expected a positive image height, found " + std::to_string(h));
  c.camera.width = int(w);
  c.camera.height = int(h);
  c.camera.fx = requiredNumber(d, cam, "camera", "fx");
  c.camera.fy = requiredNumber(d, cam, "camera", "fy");
  c.camera.cx = requiredNumber(d, cam, "camera", "cx");
  c.camera.cy = requiredNumber(d, cam, "camera", "cy");
  if (c.camera.fx <= 0) fail(d, "camera.fx", "expected a positive focal length");
  if (c.camera.fy <= 0) fail(d, "camera.fy", "expected a positive focal length");
  if (has(cam, "distortion")) {
    const YAML::Node dist = cam["distortion"];
    if (dist.IsSequence()) {
      const auto k = numberList(d, dist, "camera.distortion", 5);
      c.camera.k1 = k[0], c.camera.k2 = k[1], c.camera.p1 = k[2], c.camera.p2 = k[3], c.camera.k3 = k[4];
    } else if (dist.IsMap()) {
      c.camera.k1 = optionalNumber(d, dist, "camera.distortion", "k1", 0);
      c.camera.k2 = optionalNumber(d, dist, "camera.distortion", "k2", 0);
      c.camera.p1 = optionalNumber(d, dist, "camera.distortion", "p1", 0);
      c.camera.p2 = optionalNumber(d, dist, "camera.distortion", "p2", 0);
      c.camera.k3 = optionalNumber(d, dist, "camera.distortion", "k3", 0);
    } else {
      fail(d, "camera.distortion", "expected {k1, k2, p1, p2, k3} or a list of 5 numbers");
    }
  }

  // radiometry
  const YAML::Node rad = required(d, root, "", "radiometry");
  if (!rad.IsMap()) fail(d, "radiometry", "expected a mapping");
  const std::string mode = requiredText(d, rad, "radiometry", "mode");
  if (mode == "temperature_linear" || mode == "tlinear" || mode == "linear") {
    c.radiometry.mode = Radiometry::Mode::TemperatureLinear;
    c.radiometry.kelvin_per_count = requiredNumber(d, rad, "radiometry", "kelvin_per_count");
    if (c.radiometry.kelvin_per_count <= 0)
      fail(d, "radiometry.kelvin_per_count", "expected a positive number");
    c.radiometry.offset_k = optionalNumber(d, rad, "radiometry", "offset_k", 0.0);
  } else if (mode == "planck") {
    c.radiometry.mode = Radiometry::Mode::Planck;
    const YAML::Node pl = required(d, rad, "radiometry", "planck");
    if (!pl.IsMap()) fail(d, "radiometry.planck", "expected a mapping {R1, B, F, O, R2}");
    c.radiometry.planck.R1 = requiredNumber(d, pl, "radiometry.planck", "R1");
    c.radiometry.planck.B = requiredNumber(d, pl, "radiometry.planck", "B");
    c.radiometry.planck.F = optionalNumber(d, pl, "radiometry.planck", "F", 1.0);
    c.radiometry.planck.O = optionalNumber(d, pl, "radiometry.planck", "O", 0.0);
    c.radiometry.planck.R2 = optionalNumber(d, pl, "radiometry.planck", "R2", 1.0);
    if (c.radiometry.planck.R1 <= 0) fail(d, "radiometry.planck.R1", "expected a positive number");
    if (c.radiometry.planck.B <= 0) fail(d, "radiometry.planck.B", "expected a positive number");
    if (c.radiometry.planck.R2 <= 0) fail(d, "radiometry.planck.R2", "expected a positive number");
    // Keep the linear fields too, so a file converted between modes loses nothing.
    c.radiometry.kelvin_per_count = optionalNumber(d, rad, "radiometry", "kelvin_per_count", c.radiometry.kelvin_per_count);
    c.radiometry.offset_k = optionalNumber(d, rad, "radiometry", "offset_k", 0.0);
  } else {
    fail(d, "radiometry.mode", "expected 'temperature_linear' or 'planck', found '" + mode + "'");
  }
  c.radiometry.emissivity = optionalNumber(d, rad, "radiometry", "emissivity", 1.0);
  if (!(c.radiometry.emissivity > 0 && c.radiometry.emissivity <= 1))
    fail(d, "radiometry.emissivity", "expected a number in (0, 1]");
  c.radiometry.reflected_temp_k = optionalNumber(d, rad, "radiometry", "reflected_temp_k", 293.15);
  if (c.radiometry.reflected_temp_k <= 0) fail(d, "radiometry.reflected_temp_k", "expected kelvin > 0");
  if (has(rad, "radiometric")) {
    try {
      c.radiometric = rad["radiometric"].as<bool>();
    } catch (const YAML::Exception&) {
      fail(d, "radiometry.radiometric", "expected true or false");
    }
  }

  // extrinsics and time
  c.T_cam_lidar = readPose(d, required(d, root, "", "T_cam_lidar"), "T_cam_lidar");
  if (has(root, "T_cam_lidar_nominal")) {
    c.has_nominal = true;
    c.T_cam_lidar_nominal = readPose(d, root["T_cam_lidar_nominal"], "T_cam_lidar_nominal");
  }
  c.time_offset_s = optionalNumber(d, root, "", "time_offset_s", 0.0);
  if (has(cam, "time_constant_s")) {
    c.camera_time_constant_s = requiredNumber(d, cam, "camera", "time_constant_s");
    if (!(c.camera_time_constant_s >= 0 && c.camera_time_constant_s <= 1))
      fail(d, "camera.time_constant_s", "expected seconds in [0, 1] (a microbolometer's is about 0.010)");
  }
  return c;
}

void saveCalibrationYaml(const RigCalibration& c, const std::string& path) {
  YAML::Emitter out;
  out << YAML::Comment("ThermoMap rig calibration (docs/session-format.md)");
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << "thermomap-calibration";
  out << YAML::Key << "version" << YAML::Value << 1;
  out << YAML::Key << "camera" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "model" << YAML::Value << "pinhole-radtan";
  out << YAML::Key << "width" << YAML::Value << c.camera.width;
  out << YAML::Key << "height" << YAML::Value << c.camera.height;
  out << YAML::Key << "fx" << YAML::Value << shortest(c.camera.fx);
  out << YAML::Key << "fy" << YAML::Value << shortest(c.camera.fy);
  out << YAML::Key << "cx" << YAML::Value << shortest(c.camera.cx);
  out << YAML::Key << "cy" << YAML::Value << shortest(c.camera.cy);
  out << YAML::Key << "distortion" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "k1" << YAML::Value << shortest(c.camera.k1) << YAML::Key << "k2" << YAML::Value << shortest(c.camera.k2);
  out << YAML::Key << "p1" << YAML::Value << shortest(c.camera.p1) << YAML::Key << "p2" << YAML::Value << shortest(c.camera.p2);
  out << YAML::Key << "k3" << YAML::Value << shortest(c.camera.k3) << YAML::EndMap;
  if (c.camera_time_constant_s >= 0)
    out << YAML::Key << "time_constant_s" << YAML::Value << shortest(c.camera_time_constant_s);
  out << YAML::EndMap;
  out << YAML::Key << "radiometry" << YAML::Value << YAML::BeginMap;
  const bool planck = c.radiometry.mode == Radiometry::Mode::Planck;
  out << YAML::Key << "mode" << YAML::Value << (planck ? "planck" : "temperature_linear");
  out << YAML::Key << "kelvin_per_count" << YAML::Value << shortest(c.radiometry.kelvin_per_count);
  out << YAML::Key << "offset_k" << YAML::Value << shortest(c.radiometry.offset_k);
  if (planck) {
    const auto& p = c.radiometry.planck;
    out << YAML::Key << "planck" << YAML::Value << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "R1" << YAML::Value << shortest(p.R1) << YAML::Key << "B" << YAML::Value << shortest(p.B);
    out << YAML::Key << "F" << YAML::Value << shortest(p.F) << YAML::Key << "O" << YAML::Value << shortest(p.O);
    out << YAML::Key << "R2" << YAML::Value << shortest(p.R2) << YAML::EndMap;
  }
  out << YAML::Key << "emissivity" << YAML::Value << shortest(c.radiometry.emissivity);
  out << YAML::Key << "reflected_temp_k" << YAML::Value << shortest(c.radiometry.reflected_temp_k);
  if (!c.radiometric) out << YAML::Key << "radiometric" << YAML::Value << false;
  out << YAML::EndMap;
  out << YAML::Key << "T_cam_lidar" << YAML::Value;
  emitPose(out, c.T_cam_lidar);
  if (c.has_nominal) {
    out << YAML::Key << "T_cam_lidar_nominal" << YAML::Value;
    emitPose(out, c.T_cam_lidar_nominal);
  }
  out << YAML::Key << "time_offset_s" << YAML::Value << shortest(c.time_offset_s);
  out << YAML::EndMap;
  if (!out.good()) throw InputError(path + ": cannot encode calibration: " + out.GetLastError());
  std::ofstream f(path, std::ios::trunc);
  if (!f) throw InputError(path + ": cannot create calibration file");
  f << out.c_str() << "\n";
  f.flush();
  if (!f) throw InputError(path + ": writing calibration failed");
}

}  // namespace thermomap

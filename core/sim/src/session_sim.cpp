// Whole synthetic sessions: resolve the scene YAML into a SimSetup, then render, fire and write.
#include "thermomap/sim/session_sim.h"

#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <dirent.h>
#include <iomanip>
#include <sstream>

#include "internal.h"
#include "thermomap/buildinfo/resources.h"
#include "thermomap/io/session.h"
#include "thermomap/sim/kitti_sim.h"

namespace thermomap::sim {

namespace detail {
void plantOnFacades(SimSetup& s, const YAML::Node& root, const Yaml& y);
#ifdef THERMOMAP_HAVE_ROSBAG
void writeBag(const SimSetup& setup, const SimOptions& options, const std::string& path, SimResult& result);
#endif
}  // namespace detail

using detail::Yaml;

namespace {
constexpr double kDeg = M_PI / 180.0;

bool isFile(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}
ThermalCameraConfig parseCamera(const YAML::Node& root, const Yaml& y, bool fast) {
  ThermalCameraConfig c;
  const YAML::Node n = root["camera"];
  const std::string p = "camera";
  if (n) {
    y.requireMap(n, p);
    y.allowKeys(n, p, {"width", "height", "fx", "fy", "cx", "cy", "hfov_deg", "k1", "k2", "p1", "p2", "k3", "rate_hz",
                       "bits", "output", "kelvin_per_count", "offset_k", "planck", "emissivity", "reflected_temp_k",
                       "samples_per_pixel", "temporal_noise", "netd_k", "fixed_pattern", "fpn_offset_k", "fpn_gain_sigma",
                       "column_stripe_k", "blur", "blur_sigma_px", "lag", "lag_tau_s", "vignetting", "vignetting_k",
                       "nuc", "nuc_period_s", "nuc_first_s", "nuc_freeze_s", "nuc_offset_jump_k", "nuc_times_s"});
    auto& K = c.intrinsics;
    const int w = y.integer(n, "width", p, K.width, 16, 8192), h = y.integer(n, "height", p, K.height, 16, 8192);
    if (w != K.width || h != K.height) {
      // Same field of view at another resolution.
      const double s = double(w) / K.width;
      K.fx *= s;
      K.fy *= s;
      K.cx = (K.cx + 0.5) * s - 0.5;
      K.cy = (K.cy + 0.5) * double(h) / K.height - 0.5;
      K.width = w;
      K.height = h;
    }
    if (y.has(n, "hfov_deg")) {
      const double f = (w / 2.0) / std::tan(0.5 * y.numIn(n, "hfov_deg", p, 45, 5, 170) * kDeg);
      K.fx = K.fy = f;
    }
    K.fx = y.numIn(n, "fx", p, K.fx, 1, 1e6);
    K.fy = y.numIn(n, "fy", p, K.fy, 1, 1e6);
    K.cx = y.num(n, "cx", p, K.cx);
    K.cy = y.num(n, "cy", p, K.cy);
    K.k1 = y.numIn(n, "k1", p, K.k1, -2, 2);
    K.k2 = y.numIn(n, "k2", p, K.k2, -2, 2);
    K.p1 = y.numIn(n, "p1", p, K.p1, -0.5, 0.5);
    K.p2 = y.numIn(n, "p2", p, K.p2, -0.5, 0.5);
    K.k3 = y.numIn(n, "k3", p, K.k3, -2, 2);
    c.rate_hz = y.numIn(n, "rate_hz", p, c.rate_hz, 0.1, 1000);
    c.bits = y.integer(n, "bits", p, c.bits, 8, 16);
    const std::string out = y.oneOf(n, "output", p, "tlinear", {"tlinear", "planck"});
    auto& R = c.radiometry;
    if (out == "planck") {
      R.mode = Radiometry::Mode::Planck;
      R.planck = {14000.0, 1400.0, 1.0, -4000.0, 0.0125};
      if (n["planck"]) {
        const YAML::Node q = n["planck"];
        const std::string pp = "camera.planck";
        y.requireMap(q, pp);
        y.allowKeys(q, pp, {"R1", "B", "F", "O", "R2"});
        R.planck.R1 = y.num(q, "R1", pp, R.planck.R1);
        R.planck.B = y.num(q, "B", pp, R.planck.B);
        R.planck.F = y.num(q, "F", pp, R.planck.F);
        R.planck.O = y.num(q, "O", pp, R.planck.O);
        R.planck.R2 = y.num(q, "R2", pp, R.planck.R2);
      }
      R.emissivity = y.numIn(n, "emissivity", p, 1.0, 0.01, 1.0);
      R.reflected_temp_k = y.numIn(n, "reflected_temp_k", p, 293.15, 1, 2000);
    } else {
      R.mode = Radiometry::Mode::TemperatureLinear;
      R.kelvin_per_count = y.numIn(n, "kelvin_per_count", p, 0.04, 1e-4, 10);
      R.offset_k = y.num(n, "offset_k", p, 0.0);
    }
    c.samples_per_pixel = y.integer(n, "samples_per_pixel", p, c.samples_per_pixel, 1, 4);
    if (c.samples_per_pixel != 1 && c.samples_per_pixel != 4) y.fail("camera.samples_per_pixel", "1 or 4", n["samples_per_pixel"]);
    c.temporal_noise = y.boolean(n, "temporal_noise", p, c.temporal_noise);
    c.netd_k = y.numIn(n, "netd_k", p, c.netd_k, 0, 10);
    c.fixed_pattern = y.boolean(n, "fixed_pattern", p, c.fixed_pattern);
    c.fpn_offset_k = y.numIn(n, "fpn_offset_k", p, c.fpn_offset_k, 0, 10);
    c.fpn_gain_sigma = y.numIn(n, "fpn_gain_sigma", p, c.fpn_gain_sigma, 0, 1);
    c.column_stripe_k = y.numIn(n, "column_stripe_k", p, c.column_stripe_k, 0, 10);
    c.blur = y.boolean(n, "blur", p, c.blur);
    c.blur_sigma_px = y.numIn(n, "blur_sigma_px", p, c.blur_sigma_px, 0.05, 20);
    c.lag = y.boolean(n, "lag", p, c.lag);
    c.lag_tau_s = y.numIn(n, "lag_tau_s", p, c.lag_tau_s, 0, 1);
    c.vignetting = y.boolean(n, "vignetting", p, c.vignetting);
    c.vignetting_k = y.numIn(n, "vignetting_k", p, c.vignetting_k, -20, 20);
    c.nuc = y.boolean(n, "nuc", p, c.nuc);
    c.nuc_period_s = y.numIn(n, "nuc_period_s", p, c.nuc_period_s, 0.5, 1e5);
    c.nuc_first_s = y.numIn(n, "nuc_first_s", p, c.nuc_first_s, 0, 1e5);
    c.nuc_freeze_s = y.numIn(n, "nuc_freeze_s", p, c.nuc_freeze_s, 0, 100);
    c.nuc_offset_jump_k = y.numIn(n, "nuc_offset_jump_k", p, c.nuc_offset_jump_k, 0, 100);
    if (n["nuc_times_s"]) {
      const YAML::Node q = n["nuc_times_s"];
      if (!q.IsSequence() || q.size() == 0) y.fail("camera.nuc_times_s", "a list of shutter event times [s, ...]", q);
      for (const double ts : y.numbers(n, "nuc_times_s", p, q.size(), {})) {
        if (ts < 0 || (!c.nuc_times_s.empty() && ts <= c.nuc_times_s.back()))
          y.fail("camera.nuc_times_s", "increasing times >= 0", q);
        c.nuc_times_s.push_back(ts);
      }
    }
  }
  if (fast) {
    auto& K = c.intrinsics;
    const double s = 320.0 / K.width;
    K.fx *= s;
    K.fy *= s;
    K.cx = (K.cx + 0.5) * s - 0.5;
    K.cy = (K.cy + 0.5) * (256.0 / K.height) - 0.5;
    K.width = 320;
    K.height = 256;
    c.samples_per_pixel = 1;
  }
  return c;
}

LidarConfig parseLidar(const YAML::Node& root, const Yaml& y) {
  LidarConfig c;
  const YAML::Node n = root["lidar"];
  const std::string p = "lidar";
  if (!n) return c;
  y.requireMap(n, p);
  y.allowKeys(n, p, {"rate_hz", "start_azimuth_deg", "range_noise", "range_noise_m", "min_range_m", "max_range_m",
                     "grazing_dropout", "grazing_cos_min", "motion_distortion", "position_packets", "position_rate_hz"});
  c.rate_hz = y.numIn(n, "rate_hz", p, c.rate_hz, 5, 20);
  c.start_azimuth_deg = y.numIn(n, "start_azimuth_deg", p, c.start_azimuth_deg, 0, 360);
  c.range_noise = y.boolean(n, "range_noise", p, c.range_noise);
  c.range_noise_m = y.numIn(n, "range_noise_m", p, c.range_noise_m, 0, 5);
  c.min_range_m = y.numIn(n, "min_range_m", p, c.min_range_m, 0, 100);
  c.max_range_m = y.numIn(n, "max_range_m", p, c.max_range_m, 1, 130);
  c.grazing_dropout = y.boolean(n, "grazing_dropout", p, c.grazing_dropout);
  c.grazing_cos_min = y.numIn(n, "grazing_cos_min", p, c.grazing_cos_min, 0, 0.33);
  c.motion_distortion = y.boolean(n, "motion_distortion", p, c.motion_distortion);
  c.position_packets = y.boolean(n, "position_packets", p, c.position_packets);
  c.position_rate_hz = y.numIn(n, "position_rate_hz", p, c.position_rate_hz, 0.01, 1000);
  return c;
}

TrajectoryConfig parseTrajectory(const YAML::Node& root, const Yaml& y, std::uint64_t seed) {
  TrajectoryConfig c;
  c.seed = seed;
  const YAML::Node n = root["trajectory"];
  const std::string p = "trajectory";
  if (!n) y.fail(p, "a map with style and waypoints (or static_pose)", n);
  y.requireMap(n, p);
  y.allowKeys(n, p, {"style", "waypoints", "closed", "speed_mps", "speed_min_mps", "speed_max_mps", "gait_frequency_hz",
                     "gait_bob_m", "gait_sway_m", "corner_radius_m", "jitter_rot_deg", "jitter_frequency_hz", "pitch_deg", "yaw_offset_deg",
                     "static_pose", "pitch_follows_slope"});
  const std::string style = y.oneOf(n, "style", p, "handheld", {"handheld", "vehicle", "static"});
  c.style = style == "handheld" ? TrajectoryConfig::Style::Handheld
            : style == "vehicle" ? TrajectoryConfig::Style::Vehicle
                                 : TrajectoryConfig::Style::Static;
  if (c.style == TrajectoryConfig::Style::Vehicle) {
    c.jitter_rot_deg = 0.25;
    c.jitter_frequency_hz = 1.3;
  }
  if (n["waypoints"]) {
    y.requireSeq(n["waypoints"], "trajectory.waypoints");
    for (std::size_t i = 0; i < n["waypoints"].size(); ++i)
      c.waypoints.push_back(y.vec3(n["waypoints"][i], "trajectory.waypoints[" + std::to_string(i) + "]"));
  }
  if (c.style != TrajectoryConfig::Style::Static && c.waypoints.size() < 2)
    y.fail("trajectory.waypoints", "at least 2 points [x, y, z]", n["waypoints"]);
  c.closed = y.boolean(n, "closed", p, c.closed);
  c.speed_mps = y.numIn(n, "speed_mps", p, c.speed_mps, 0, 100);
  c.speed_min_mps = y.numIn(n, "speed_min_mps", p, c.speed_min_mps, 0, 100);
  c.speed_max_mps = y.numIn(n, "speed_max_mps", p, c.speed_max_mps, c.speed_min_mps, 100);
  c.corner_radius_m = y.numIn(n, "corner_radius_m", p, c.corner_radius_m, 0.05, 1000);
  c.gait_frequency_hz = y.numIn(n, "gait_frequency_hz", p, c.gait_frequency_hz, 0, 10);
  c.gait_bob_m = y.numIn(n, "gait_bob_m", p, c.gait_bob_m, 0, 1);
  c.gait_sway_m = y.numIn(n, "gait_sway_m", p, c.gait_sway_m, 0, 1);
  c.jitter_rot_deg = y.numIn(n, "jitter_rot_deg", p, c.jitter_rot_deg, 0, 30);
  c.jitter_frequency_hz = y.numIn(n, "jitter_frequency_hz", p, c.jitter_frequency_hz, 0, 50);
  c.pitch_deg = y.numIn(n, "pitch_deg", p, c.pitch_deg, -90, 90);
  c.yaw_offset_deg = y.numIn(n, "yaw_offset_deg", p, c.yaw_offset_deg, -180, 180);
  c.pitch_follows_slope = y.numIn(n, "pitch_follows_slope", p, c.pitch_follows_slope, 0, 1);
  c.static_pose = y.pose(n, "static_pose", p, SE3(SO3(), Vec3(0, 0, 1.3)));
  return c;
}

std::string tumText(const std::vector<TumPose>& poses) {
  std::ostringstream s;
  s << "# timestamp tx ty tz qx qy qz qw\n" << std::fixed;
  for (const auto& p : poses)
    s << std::setprecision(9) << p.stamp_s << ' ' << std::setprecision(6) << p.tx << ' ' << p.ty << ' ' << p.tz << ' '
      << std::setprecision(9) << p.qx << ' ' << p.qy << ' ' << p.qz << ' ' << p.qw << '\n';
  return s.str();
}

}  // namespace

// The installed package's resources first, then the source tree's (core/buildinfo/resources.h).
std::string resourceDir() { return thermomap::resourceDir("scenes"); }

std::vector<std::string> builtinSceneNames() {
  std::vector<std::string> names;
  const std::string dir = resourceDir() + "/scenes";
  if (DIR* d = ::opendir(dir.c_str())) {
    while (dirent* e = ::readdir(d)) {
      const std::string n = e->d_name;
      if (n.size() > 5 && n.substr(n.size() - 5) == ".yaml") names.push_back(n.substr(0, n.size() - 5));
    }
    ::closedir(d);
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::string resolveScenePath(const std::string& name) {
  if (isFile(name)) return name;
  const std::string p = resourceDir() + "/scenes/" + name + ".yaml";
  if (isFile(p)) return p;
  std::string list;
  for (const auto& n : builtinSceneNames()) list += (list.empty() ? "" : ", ") + n;
  throw InputError("scene '" + name + "': neither a file nor a built-in scene (built-in: " + list + ")");
}

RigCalibration SimSetup::calibration() const {
  RigCalibration c;
  c.camera = camera.intrinsics;
  c.radiometry = camera.radiometry;
  c.T_cam_lidar = T_cam_lidar;
  c.has_nominal = true;
  c.T_cam_lidar_nominal = T_cam_lidar_nominal;
  c.time_offset_s = 0.0;
  // The camera's time constant as its datasheet would give it (0: the lag is off in this scene).
  c.camera_time_constant_s = camera.lag ? camera.lag_tau_s : 0.0;
  return c;
}

SimSetup loadSimSetup(const SimOptions& o) {
  const std::string path = resolveScenePath(o.scene);
  // Overrides: config files in order, then inline text.
  YAML::Node over;
  for (const auto& f : o.config_files) {
    std::string src;
    if (!isFile(f)) throw InputError(f + ": config file not found");
    YAML::Node n = detail::loadYaml(f, &src);
    if (n && !n.IsNull()) {
      Yaml(src).requireMap(n, "");
      over = detail::merge(over, n);
    }
  }
  if (!o.config_yaml.empty()) {
    std::string src;
    YAML::Node n = detail::loadYaml(o.config_yaml, &src);
    if (n && !n.IsNull()) {
      Yaml(src).requireMap(n, "");
      over = detail::merge(over, n);
    }
  }
  std::string source;
  YAML::Node root = detail::resolveSceneYaml(path, "", o.profile, &source);
  if (over && !over.IsNull()) root = detail::merge(root, over);
  if (o.fast && root["fast"]) root = detail::merge(root, root["fast"]);
  Yaml y(source + (o.config_files.empty() && o.config_yaml.empty() ? "" : " (with overrides)"));
  y.requireMap(root, "");

  SimSetup s;
  s.seed = o.seed;
  s.scene_name = y.str(root, "name", "", o.scene);
  s.duration_s = y.numIn(root, "duration_s", "", 60, 0.01, 1e5);
  if (o.fast) s.duration_s = std::min(s.duration_s, 5.0);
  if (o.duration_s > 0) s.duration_s = o.duration_s;
  if (root["fast"]) y.requireMap(root["fast"], "fast");
  s.clock_origin_ns = std::llround(y.numIn(root, "clock_origin_unix_s", "", 1765536123.25, 0, 4e9) * 1e9);
  s.scene = detail::buildScene(root, y, o.seed);
  s.trajectory = Trajectory(parseTrajectory(root, y, o.seed));
  s.camera = parseCamera(root, y, o.fast);
  s.lidar = parseLidar(root, y);
  s.lidar.clock_origin_ns = s.clock_origin_ns;
  detail::plantOnFacades(s, root, y);
  s.T_cam_lidar = defaultTCamLidar();
  double nom_t = 0.03, nom_r = 1.5;
  if (root["rig"]) {
    const YAML::Node r = root["rig"];
    y.requireMap(r, "rig");
    y.allowKeys(r, "rig", {"T_cam_lidar", "nominal_error"});
    s.T_cam_lidar = y.pose(r, "T_cam_lidar", "rig", s.T_cam_lidar);
    if (r["nominal_error"]) {
      y.requireMap(r["nominal_error"], "rig.nominal_error");
      y.allowKeys(r["nominal_error"], "rig.nominal_error", {"trans_m", "rot_deg"});
      nom_t = y.numIn(r["nominal_error"], "trans_m", "rig.nominal_error", nom_t, 0, 1);
      nom_r = y.numIn(r["nominal_error"], "rot_deg", "rig.nominal_error", nom_r, 0, 45);
    }
  }
  detail::Rng rng(detail::mixSeed(o.seed, 31));
  Vec3 dt(rng.normal(), rng.normal(), rng.normal()), dr(rng.normal(), rng.normal(), rng.normal());
  dt = dt.normalized() * nom_t;
  dr = dr.normalized() * nom_r * kDeg;
  s.T_cam_lidar_nominal = SE3(SO3::exp(dr), dt) * s.T_cam_lidar;
  return s;
}

SimResult simulateSession(const SimOptions& o, const std::string& out) {
  const auto wall0 = std::chrono::steady_clock::now();
  if (o.format == "kitti") return writeKittiSession(o, out);
  if (o.format != "session" && o.format != "bag")
    throw InputError("--format: expected session, bag or kitti, got '" + o.format + "'");
  const SimSetup s = loadSimSetup(o);
  SimResult res;
  res.duration_s = s.duration_s;
  res.output = out;
  if (o.format == "bag") {
#ifdef THERMOMAP_HAVE_ROSBAG
    detail::writeBag(s, o, out, res);
#else
    throw InputError("--format bag: this build has no ROS bag support (librosbag-storage-dev missing)");
#endif
  } else {
    SessionInfo info;
    info.name = s.scene_name + (o.profile == "night" ? "-night" : "");
    info.width = s.camera.intrinsics.width;
    info.height = s.camera.intrinsics.height;
    info.thermal_rate_hz = s.camera.rate_hz;
    info.lidar_rate_hz = s.lidar.rate_hz;
    info.created_by = "thermomap-cli simulate (scene " + s.scene_name + ", seed " + std::to_string(o.seed) + ")";
    SessionWriter writer(out, info, s.calibration());
    ThermalCameraSim cam(s.scene, s.camera, o.seed, o.threads);
    Vlp16Sim lidar(s.scene, s.lidar, o.seed);
    auto cam_pose = [&](double t) { return s.T_world_cam(t); };
    auto lidar_pose = [&](double t) { return s.T_world_lidar(t); };
    const std::size_t nframes = std::size_t(std::floor(s.duration_s * s.camera.rate_hz - 1e-9)) + 1;
    std::vector<TumPose> gt_cam, gt_lidar;
    std::vector<LidarPacket> packets;
    Vec3 last = s.T_world_cam(0).translation();
    for (std::size_t k = 0; k < nframes; ++k) {
      const double t = double(k) / s.camera.rate_hz;
      ThermalFrame f = cam.render(cam_pose, t, k);
      if (cam.frozenAt(t)) ++res.frozen_frames;
      f.stamp_ns = s.clock_origin_ns + std::llround(t * 1e9);
      writer.addFrame(f);
      gt_cam.push_back(tumPose(f.stamp_ns * 1e-9, s.T_world_cam(t)));
      const Vec3 pos = s.T_world_cam(t).translation();
      res.path_length_m += (pos - last).norm();
      last = pos;
      const double t1 = std::min(s.duration_s, double(k + 1) / s.camera.rate_hz);
      packets.clear();
      std::vector<SimLidarReturn> truth;
      lidar.fire(t, k + 1 == nframes ? s.duration_s : t1, lidar_pose, packets, &truth);
      res.lidar_points += truth.size();
      for (const auto& p : packets) {
        writer.addLidarPacket(p.bytes.data(), p.bytes.size(), p.stamp_ns, p.port);
        if (p.port == 2368) ++res.lidar_packets;
      }
      if (o.progress) o.progress(double(k + 1) / nframes);
    }
    // LiDAR ground truth at the start of each rotation (10 Hz).
    for (double t = 0; t < s.duration_s; t += 1.0 / s.lidar.rate_hz)
      gt_lidar.push_back(tumPose((s.clock_origin_ns + std::llround(t * 1e9)) * 1e-9, s.T_world_lidar(t)));
    writer.setGroundTruth(gt_cam, "groundtruth.tum");
    writer.addTextFile("groundtruth_lidar.tum", tumText(gt_lidar));
    std::ostringstream cal;
    const Vec3 rpy = s.T_cam_lidar.so3().toRPY() / kDeg;
    const Vec3 xyz = s.T_cam_lidar.translation();
    cal << std::setprecision(10) << "# True rig extrinsic of this simulated session (T_cam_lidar maps LiDAR points into the camera).\n"
        << "T_cam_lidar:\n  xyz_m: [" << xyz.x() << ", " << xyz.y() << ", " << xyz.z() << "]\n  rpy_deg: [" << rpy.x()
        << ", " << rpy.y() << ", " << rpy.z() << "]\n";
    const Eigen::Matrix4d M = s.T_cam_lidar.matrix();
    cal << "  matrix: [";
    for (int i = 0; i < 16; ++i) cal << M(i / 4, i % 4) << (i < 15 ? ", " : "]\n");
    writer.addTextFile("groundtruth_calibration.yaml", cal.str());
    writer.addTextFile("anomalies_truth.yaml", plantedAnomaliesYaml(s));
    writer.finish();
    res.frames = nframes;
  }
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace thermomap::sim

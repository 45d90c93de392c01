// thermomap-cli calibrate intrinsics|extrinsics: the calibration engine (core/calib) on an image folder or
// a recorded session; writes the session's calibration.yaml format.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "commands.h"
#include "thermomap/calib/guidance.h"
#include "thermomap/calib/session_calibration.h"
#include "thermomap/io/calibration.h"
#include "thermomap/io/session.h"

namespace thermomap::cli {

namespace {

constexpr double kDeg = M_PI / 180.0;

struct IntrinsicsArgs {
  std::string images, session, board = "", out;
  double square_m = 0;
  bool json = false, k3 = false;
  int stride = 0;
};

struct ExtrinsicsArgs {
  std::string session, intrinsics, board = "9x7", board_size = "1.0x0.8", init, out;
  double square_m = 0.08;
  bool json = false, no_joint = false;
  int stride = 0;
};

nlohmann::ordered_json poseJson(const SE3& T) {
  const Vec3 t = T.translation(), rpy = T.so3().toRPY() / kDeg;
  return {{"xyz_m", {t.x(), t.y(), t.z()}}, {"rpy_deg", {rpy.x(), rpy.y(), rpy.z()}}};
}

std::string poseText(const SE3& T) {
  const Vec3 t = T.translation(), rpy = T.so3().toRPY() / kDeg;
  std::ostringstream s;
  s << std::fixed << std::setprecision(4) << "xyz_m [" << t.x() << ", " << t.y() << ", " << t.z() << "]  rpy_deg ["
    << std::setprecision(3) << rpy.x() << ", " << rpy.y() << ", " << rpy.z() << "]";
  return s.str();
}

SE3 parseInit(const std::string& text) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double x = std::strtod(item.c_str(), &end);
    if (item.empty() || *end) throw InputError("--init '" + text + "': '" + item + "' is not a number");
    v.push_back(x);
  }
  if (v.size() != 6)
    throw InputError("--init '" + text + "': expected 6 comma-separated values x,y,z (m),roll,pitch,yaw (deg)");
  return SE3::fromXYZRPY(v[0], v[1], v[2], v[3] * kDeg, v[4] * kDeg, v[5] * kDeg);
}

void parsePlateSize(const std::string& text, BoardSpec& b) {
  const auto x = text.find_first_of("xX");
  char* e1 = nullptr;
  char* e2 = nullptr;
  if (x == std::string::npos) throw InputError("--board-size '" + text + "': expected WIDTHxHEIGHT in metres, e.g. 1.0x0.8");
  const std::string a = text.substr(0, x), c = text.substr(x + 1);
  const double w = std::strtod(a.c_str(), &e1), h = std::strtod(c.c_str(), &e2);
  if (a.empty() || c.empty() || *e1 || *e2 || !(w > 0) || !(h > 0))
    throw InputError("--board-size '" + text + "': expected WIDTHxHEIGHT in metres, e.g. 1.0x0.8");
  if (w < (b.cols + 1) * b.square_m - 1e-9 || h < (b.rows + 1) * b.square_m - 1e-9)
    throw InputError("--board-size '" + text + "': smaller than the pattern's (cols+1) x (rows+1) squares");
  b.board_width_m = w;
  b.board_height_m = h;
}

int runIntrinsics(const IntrinsicsArgs& a) {
  const BoardSpec board = parseBoardSize(a.board, a.square_m);
  std::vector<BoardView> views;
  int width = 0, height = 0;
  std::size_t detected = 0, examined = 0;
  nlohmann::ordered_json extra;
  RigCalibration rig;
  if (!a.images.empty()) {
    const ImageFolderViews f = collectImageFolderViews(a.images, board);
    views = f.views;
    width = f.width;
    height = f.height;
    detected = f.views.size();
    examined = f.files.size();
    extra["missed"] = f.missed;
    extra["detection_stages"] = f.methods;
    rig.camera.width = width;
    rig.camera.height = height;
  } else {
    const SessionReader session(a.session);
    rig = session.calibration();
    StreamOptions so;
    so.stride = a.stride;
    const StreamViews s = collectSessionViews(session, board, so);
    views = s.views;
    width = s.width;
    height = s.height;
    detected = s.frames_with_board;
    examined = s.frames_examined;
    extra["coverage"] = {{"x", s.coverage.progress[0]}, {"y", s.coverage.progress[1]},
                         {"size", s.coverage.progress[2]}, {"skew", s.coverage.progress[3]},
                         {"enough", s.coverage.enough}};
    extra["verdicts"] = s.verdicts;
  }
  // The wizard's guidance on the same views: is the coverage sufficient, and where would the next view help.
  const CoverageAssessment cov = assessCoverage(views, board, width, height);
  const PoseHint hint = nextPoseHint(views, std::nullopt, board, width, height);
  extra["coverage_assessment"] = {{"x", cov.bars.progress[0]}, {"y", cov.bars.progress[1]},
                                  {"size", cov.bars.progress[2]}, {"skew", cov.bars.progress[3]},
                                  {"image_fill", cov.image_fill}, {"sufficient", cov.sufficient},
                                  {"reason", cov.reason}};
  extra["next_pose_hint"] = hint.sentence;
  IntrinsicsOptions io;
  io.estimate_k3 = a.k3;
  const IntrinsicsResult r = calibrateIntrinsics(views, board, width, height, io);
  rig.camera = r.camera;
  saveCalibrationYaml(rig, a.out);

  const auto& c = r.camera;
  if (a.json) {
    nlohmann::ordered_json j;
    j["frames_examined"] = examined;
    j["views_detected"] = detected;
    j["views_offered"] = views.size();
    j["views_used"] = r.used.size();
    j["views_rejected"] = r.rejected.size();
    j["rms_px"] = r.rms_px;
    j["width"] = width;
    j["height"] = height;
    j["fx"] = c.fx;
    j["fy"] = c.fy;
    j["cx"] = c.cx;
    j["cy"] = c.cy;
    j["dist"] = {c.k1, c.k2, c.p1, c.p2, c.k3};
    j["std"] = {{"fx", r.std_fx}, {"fy", r.std_fy}, {"cx", r.std_cx}, {"cy", r.std_cy}, {"dist", r.std_dist}};
    nlohmann::ordered_json per = nlohmann::ordered_json::array();
    for (std::size_t i = 0; i < views.size(); ++i)
      per.push_back({{"view", views[i].source},
                     {"rms_px", r.view_rms_px[i]},
                     {"used", std::find(r.used.begin(), r.used.end(), i) != r.used.end()}});
    j["views"] = per;
    for (auto& [k, v] : extra.items()) j[k] = v;
    j["out"] = a.out;
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << std::fixed << std::setprecision(3) << "board detected in " << detected << " of " << examined
              << " images/frames; " << r.used.size() << " views used, " << r.rejected.size() << " rejected\n"
              << "reprojection RMS " << r.rms_px << " px\n"
              << "fx " << c.fx << " (+-" << r.std_fx << ")  fy " << c.fy << " (+-" << r.std_fy << ")  cx " << c.cx
              << " (+-" << r.std_cx << ")  cy " << c.cy << " (+-" << r.std_cy << ")\n"
              << std::setprecision(5) << "k1 " << c.k1 << "  k2 " << c.k2 << "  p1 " << c.p1 << "  p2 " << c.p2
              << "  k3 " << c.k3 << "\n"
              << "written to " << a.out << "\n";
    if (extra.contains("missed") && !extra["missed"].empty()) std::cout << "no board found in: " << extra["missed"].dump() << "\n";
    std::cout << std::setprecision(0) << "coverage X " << 100 * cov.bars.progress[0] << " %  Y " << 100 * cov.bars.progress[1]
              << " %  size " << 100 * cov.bars.progress[2] << " %  skew " << 100 * cov.bars.progress[3]
              << " %, corners in " << 100 * cov.image_fill << " % of the image: "
              << (cov.sufficient ? "sufficient" : "not sufficient (" + cov.reason + ")") << "\n"
              << "next view: " << hint.sentence << "\n";
  }
  return kOk;
}

int runExtrinsics(const ExtrinsicsArgs& a) {
  BoardSpec board = parseBoardSize(a.board, a.square_m);
  parsePlateSize(a.board_size, board);
  const RigCalibration intr = loadCalibrationYaml(a.intrinsics);
  SessionExtrinsicsOptions opt;
  opt.stream.stride = a.stride;
  opt.extrinsics.run_joint = !a.no_joint;
  if (!a.init.empty()) opt.initial = parseInit(a.init);
  {
    const SessionReader s(a.session);
    if (s.info().width != intr.camera.width || s.info().height != intr.camera.height)
      throw InputError(a.intrinsics + ": camera is " + std::to_string(intr.camera.width) + "x" +
                       std::to_string(intr.camera.height) + " but the session's frames are " +
                       std::to_string(s.info().width) + "x" + std::to_string(s.info().height));
  }
  const SessionExtrinsicsResult r = calibrateSessionExtrinsics(a.session, intr.camera, board, opt);
  const ExtrinsicsReport& rep = r.report;

  const SessionReader session(a.session);
  RigCalibration rig = session.calibration();
  rig.camera = intr.camera;
  rig.T_cam_lidar = rep.T_cam_lidar;
  rig.has_nominal = true;
  rig.T_cam_lidar_nominal = r.initial;
  saveCalibrationYaml(rig, a.out);

  nlohmann::ordered_json j;
  j["views_detected"] = r.stream.frames_with_board;
  j["views_still"] = r.stream.views.size();
  j["views_used"] = rep.views_used;
  j["T_cam_lidar"] = poseJson(rep.T_cam_lidar);
  j["point_to_plane_rms_m"] = rep.point_to_plane_rms_m;
  j["holdout_point_to_plane_rms_m"] = rep.holdout_rms_m;
  j["condition"] = rep.condition;
  j["std_rot_deg"] = {rep.std_rot_deg.x(), rep.std_rot_deg.y(), rep.std_rot_deg.z()};
  j["std_trans_m"] = {rep.std_trans_m.x(), rep.std_trans_m.y(), rep.std_trans_m.z()};
  j["converged"] = rep.converged;
  j["warnings"] = rep.warnings;
  j["initial"] = poseJson(r.initial);
  j["closed_form"] = poseJson(rep.closed_form);
  j["refined"] = poseJson(rep.refined);
  if (rep.joint) j["joint"] = poseJson(*rep.joint);
  if (r.has_truth) {
    j["rot_err_deg"] = rotationErrorDeg(rep.T_cam_lidar, r.truth);
    j["trans_err_m"] = translationError(rep.T_cam_lidar, r.truth);
    j["closed_form_rot_err_deg"] = rotationErrorDeg(rep.closed_form, r.truth);
    j["closed_form_trans_err_m"] = translationError(rep.closed_form, r.truth);
    j["refined_rot_err_deg"] = rotationErrorDeg(rep.refined, r.truth);
    j["refined_trans_err_m"] = translationError(rep.refined, r.truth);
    j["initial_rot_err_deg"] = rotationErrorDeg(r.initial, r.truth);
    j["initial_trans_err_m"] = translationError(r.initial, r.truth);
  }
  nlohmann::ordered_json views = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < r.observations.size(); ++i)
    views.push_back({{"view", r.observations[i].source},
                     {"lidar_points", r.observations[i].lidar_points.size()},
                     {"rings", r.observations[i].rings},
                     {"plane_fit_rms_m", r.observations[i].plane_fit_rms_m}});
  j["views"] = views;
  nlohmann::ordered_json rej = nlohmann::ordered_json::array();
  for (const auto& x : r.rejected) rej.push_back({{"view", x.source}, {"reason", x.reason}});
  j["rejected"] = rej;
  j["out"] = a.out;

  if (a.json) {
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << std::fixed << std::setprecision(4) << "board seen in " << r.stream.frames_with_board << " frames, "
              << r.stream.views.size() << " still views, " << rep.views_used << " with the board in the LiDAR\n"
              << "T_cam_lidar  " << poseText(rep.T_cam_lidar) << "\n"
              << "point-to-plane RMS " << rep.point_to_plane_rms_m << " m (held-out views " << rep.holdout_rms_m
              << " m), normal condition " << std::setprecision(2) << rep.condition << "\n"
              << std::setprecision(4) << "1-sigma rot_deg [" << rep.std_rot_deg.transpose() << "]  trans_m ["
              << rep.std_trans_m.transpose() << "]\n";
    if (r.has_truth)
      std::cout << "vs truth: rot " << j["rot_err_deg"].get<double>() << " deg, trans "
                << j["trans_err_m"].get<double>() << " m (closed form " << j["closed_form_rot_err_deg"].get<double>()
                << " deg, " << j["closed_form_trans_err_m"].get<double>() << " m)\n";
    for (const auto& w : rep.warnings) std::cout << "warning: " << w << "\n";
    for (const auto& x : r.rejected) std::cout << "view " << x.source << " not used: " << x.reason << "\n";
    std::cout << "written to " << a.out << "\n";
  }
  return kOk;
}

const CommandRegistrar kCalibrate(40, [](CLI::App& app) {
  CLI::App* cal = app.add_subcommand("calibrate", "Thermal intrinsics and thermal-camera-to-LiDAR extrinsics");
  cal->require_subcommand(1);

  auto ia = std::make_shared<IntrinsicsArgs>();
  CLI::App* in = cal->add_subcommand("intrinsics", "Pinhole + radial-tangential intrinsics from chessboard views");
  auto* images = in->add_option("--images", ia->images, "Folder of board images (8- or 16-bit)")->check(CLI::ExistingDirectory);
  auto* session = in->add_option("--session", ia->session, "Session folder (its thermal stream)")->check(CLI::ExistingDirectory);
  images->excludes(session);
  session->excludes(images);
  in->add_option("--board", ia->board, "Inner corners COLSxROWS, e.g. 6x5")->required();
  in->add_option("--square", ia->square_m, "Square size in metres")->required();
  in->add_option("--out", ia->out, "Output calibration.yaml")->required();
  in->add_flag("--json", ia->json, "Print one JSON object instead of text");
  in->add_flag("--k3", ia->k3, "Also estimate the third radial coefficient");
  in->add_option("--stride", ia->stride, "Session: examine every N-th frame (0 = about 10 per second)")
      ->check(CLI::NonNegativeNumber);
  in->callback([ia, in] {
    if (ia->images.empty() && ia->session.empty()) {
      std::cerr << "thermomap-cli calibrate intrinsics: one of --images DIR or --session DIR is required\n"
                << in->help();
      g_exit_code = kUsage;
      return;
    }
    guarded("calibrate intrinsics", [ia] { return runIntrinsics(*ia); });
  });

  auto ea = std::make_shared<ExtrinsicsArgs>();
  CLI::App* ex = cal->add_subcommand("extrinsics", "T_cam_lidar from board planes seen by the camera and the LiDAR");
  ex->add_option("--session", ea->session, "Session folder with a board recording")->required()->check(CLI::ExistingDirectory);
  ex->add_option("--intrinsics", ea->intrinsics, "calibration.yaml with the camera intrinsics")
      ->required()
      ->check(CLI::ExistingFile);
  ex->add_option("--board", ea->board, "Inner corners COLSxROWS")->capture_default_str();
  ex->add_option("--square", ea->square_m, "Square size in metres")->capture_default_str();
  ex->add_option("--board-size", ea->board_size, "Board plate WIDTHxHEIGHT in metres (grid centred)")->capture_default_str();
  ex->add_option("--init", ea->init, "Initial T_cam_lidar x,y,z (m),roll,pitch,yaw (deg); default: the session's nominal");
  ex->add_option("--out", ea->out, "Output calibration.yaml")->required();
  ex->add_flag("--json", ea->json, "Print one JSON object instead of text");
  ex->add_flag("--no-joint", ea->no_joint, "Skip the joint refinement of board poses and extrinsic");
  ex->add_option("--stride", ea->stride, "Examine every N-th frame (0 = about 10 per second)")->check(CLI::NonNegativeNumber);
  ex->callback([ea] { guarded("calibrate extrinsics", [ea] { return runExtrinsics(*ea); }); });
});

}  // namespace

}  // namespace thermomap::cli

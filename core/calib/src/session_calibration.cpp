#include "thermomap/calib/session_calibration.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <optional>
#include <string_view>

#include <yaml-cpp/yaml.h>

#include "thermomap/io/pcap_reader.h"
#include "thermomap/io/rosbag_reader.h"
#include "thermomap/io/session.h"

namespace fs = std::filesystem;

namespace thermomap {

std::vector<std::string> listBoardImages(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(dir + ": not a folder (expected a folder of board images)");
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (!e.is_regular_file()) continue;
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    if (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".tif" || ext == ".tiff" || ext == ".bmp" ||
        ext == ".pgm")
      files.push_back(e.path().string());
  }
  if (ec) throw InputError(dir + ": cannot list the folder: " + ec.message());
  if (files.empty()) throw InputError(dir + ": no image files (expected .png, .jpg, .tif, .bmp or .pgm)");
  std::sort(files.begin(), files.end());
  return files;
}

ImageFolderViews collectImageFolderViews(const std::string& dir, const BoardSpec& board,
                                         const ChessboardDetectorOptions& detector_options,
                                         const FolderImageCallback& on_image) {
  ImageFolderViews out;
  out.files = listBoardImages(dir);
  const ChessboardDetector det(board, detector_options);
  for (std::size_t i = 0; i < out.files.size(); ++i) {
    const GrayImage img = loadGrayImage(out.files[i]);
    if (out.width == 0) {
      out.width = img.width;
      out.height = img.height;
    } else if (img.width != out.width || img.height != out.height) {
      throw InputError(out.files[i] + ": image is " + std::to_string(img.width) + "x" + std::to_string(img.height) +
                       ", expected " + std::to_string(out.width) + "x" + std::to_string(out.height) +
                       " like the other images of the folder");
    }
    const ChessboardDetection d = det.detect(img);
    if (on_image && !on_image({i, out.files.size(), &out.files[i], &img, &d})) throw CalibrationCancelled();
    const std::string name = fs::path(out.files[i]).filename().string();
    if (!d.found) {
      out.missed.push_back(name);
      continue;
    }
    ++out.methods[d.method];
    BoardView v;
    v.corners = d.corners;
    v.frame_index = i;
    v.source = name;
    out.views.push_back(std::move(v));
  }
  return out;
}

namespace {

// groundtruth_calibration.yaml of a simulated session: T_cam_lidar.matrix (16 numbers, row-major).
bool readTruthExtrinsic(const std::string& session_dir, SE3& T) {
  const std::string path = session_dir + "/groundtruth_calibration.yaml";
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return false;
  try {
    const YAML::Node root = YAML::LoadFile(path);
    const YAML::Node m = root["T_cam_lidar"]["matrix"];
    if (!m || !m.IsSequence() || m.size() != 16)
      throw InputError(path + ": T_cam_lidar.matrix: expected a list of 16 numbers");
    Eigen::Matrix4d M;
    for (int i = 0; i < 16; ++i) M(i / 4, i % 4) = m[std::size_t(i)].as<double>();
    T = SE3(M);
    return true;
  } catch (const YAML::Exception& e) {
    throw InputError(path + ": " + e.what());
  }
}

std::size_t frameHash(const ThermalFrame& f) {
  return std::hash<std::string_view>{}(std::string_view(reinterpret_cast<const char*>(f.counts.data()),
                                                        f.counts.size() * sizeof(std::uint16_t)));
}

}  // namespace

StreamViews collectStreamViews(const std::function<bool(std::size_t, ThermalFrame&)>& frame_at, std::size_t total,
                               double rate_hz, const BoardSpec& board, const StreamOptions& opt) {
  StreamViews out;
  int stride = opt.stride;
  if (stride <= 0) stride = std::max(1, int(std::lround(rate_hz / 10.0)));
  SampleSelectorOptions sel = opt.selector;
  sel.max_index_gap = std::max<std::uint64_t>(sel.max_index_gap, std::uint64_t(stride) + 1);
  std::optional<SampleSelector> selector;
  const ChessboardDetector det(board, opt.detector);
  std::size_t prev_hash = 0;
  bool have_prev = false;
  std::size_t n = total;
  if (opt.max_frames) n = n ? std::min(n, opt.max_frames) : opt.max_frames;
  ThermalFrame f;
  for (std::size_t i = 0; (n == 0 || i < n) && frame_at(i, f); i += std::size_t(stride)) {
    ++out.frames_examined;
    if (!selector || f.width != out.width || f.height != out.height) {
      out.width = f.width;
      out.height = f.height;
      selector.emplace(board, out.width, out.height, sel);
    }
    const std::size_t h = frameHash(f);
    const bool frozen = have_prev && h == prev_hash;
    prev_hash = h;
    have_prev = true;
    StreamFrameEvent ev;
    ev.frame = &f;
    ev.position = i;
    ev.total = n;
    ev.selector = &*selector;
    if (frozen) {
      ++out.frozen_frames;
      selector->noBoard(f.index);
      ++out.verdicts["frozen frame"];
      ev.frozen = true;
      if (opt.on_frame && opt.on_frame(ev) == StreamAction::kStop) throw CalibrationCancelled();
      continue;
    }
    const ChessboardDetection d = det.detect(f);
    BoardView v;
    v.frame_index = i;
    v.stamp_ns = f.stamp_ns;
    v.source = "frame " + std::to_string(i);
    if (d.found) {
      ++out.frames_with_board;
      v.corners = d.corners;
    }
    const SampleVerdict verdict = selector->offer(v);
    ++out.verdicts[toString(verdict)];
    if (opt.on_frame) {
      ev.detection = &d;
      ev.verdict = verdict;
      const StreamAction act = opt.on_frame(ev);
      if (act == StreamAction::kStop) throw CalibrationCancelled();
      if (act == StreamAction::kTake && verdict != SampleVerdict::kAccepted && selector->take(v))
        ++out.verdicts["taken by hand"];
    }
    if (opt.progress && n) opt.progress(double(i + 1) / double(n));
  }
  if (selector) {
    out.views = selector->samples();
    out.coverage = selector->coverage();
  }
  return out;
}

StreamViews collectSessionViews(const SessionReader& session, const BoardSpec& board, const StreamOptions& opt) {
  const auto& frames = session.frames();
  StreamViews out = collectStreamViews(
      [&](std::size_t i, ThermalFrame& f) {
        if (i >= frames.size()) return false;
        f = session.readFrame(i);
        return true;
      },
      frames.size(), session.info().thermal_rate_hz, board, opt);
  if (out.width == 0) {
    out.width = session.info().width;
    out.height = session.info().height;
  }
  return out;
}

StreamViews collectBagViews(const std::string& bag_path, const BoardSpec& board, const StreamOptions& opt,
                            const std::string& thermal_topic) {
  RosbagOptions ro;
  ro.thermal_topic = thermal_topic;
  ro.read_lidar = false;
  RosbagReader bag(bag_path, ro);
  if (bag.thermalTopic().empty()) throw InputError(bag_path + ": no thermal image topic (sensor_msgs/Image) in the bag");
  // The first two frames give the rate (for the default stride); they are replayed to the pass.
  std::vector<ThermalFrame> head;
  RosbagMessage m;
  auto nextFrame = [&](ThermalFrame& f) {
    while (bag.next(m))
      if (m.kind == RosbagMessage::Kind::Thermal) {
        f = std::move(m.thermal);
        return true;
      }
    return false;
  };
  for (int k = 0; k < 2; ++k) {
    ThermalFrame f;
    if (!nextFrame(f)) break;
    head.push_back(std::move(f));
  }
  double rate = 30;
  if (head.size() == 2 && head[1].stamp_ns > head[0].stamp_ns) rate = 1e9 / double(head[1].stamp_ns - head[0].stamp_ns);
  std::size_t read = 0;  // frames handed out or skipped so far
  return collectStreamViews(
      [&](std::size_t i, ThermalFrame& f) {
        for (;;) {
          ThermalFrame g;
          if (read < head.size()) {
            g = std::move(head[read]);
          } else if (!nextFrame(g)) {
            return false;
          }
          if (read++ == i) {
            f = std::move(g);
            f.index = i;
            return true;
          }
        }
      },
      0, rate, board, opt);
}

SessionExtrinsicsResult calibrateSessionExtrinsics(const std::string& session_dir, const PinholeRadTan& camera,
                                                   const BoardSpec& board, const SessionExtrinsicsOptions& opt) {
  SessionExtrinsicsResult res;
  const SessionReader session(session_dir);
  const RigCalibration& rig = session.calibration();
  res.initial = opt.initial ? *opt.initial : (rig.has_nominal ? rig.T_cam_lidar_nominal : rig.T_cam_lidar);
  // A simulated session records its true extrinsic in groundtruth_calibration.yaml.
  res.has_truth = readTruthExtrinsic(session_dir, res.truth);

  res.stream = collectSessionViews(session, board, opt.stream);
  if (res.stream.frames_with_board == 0)
    throw CalibrationError("extrinsics: no board detected in any of the " + std::to_string(res.stream.frames_examined) +
                           " frames examined of " + session_dir + " (check --board and --square)");
  const auto& views = res.stream.views;
  if (views.empty())
    throw CalibrationError("extrinsics: the board was detected in " + std::to_string(res.stream.frames_with_board) +
                           " frames but never held still long enough; pause for about a second at each pose");

  // LiDAR points of the sweep just before each view: the board was still over that time.
  const double lidar_rate = session.info().lidar_rate_hz > 0 ? session.info().lidar_rate_hz : 10.0;
  const std::int64_t window_ns = std::int64_t(1e9 / lidar_rate);
  const std::int64_t offset_ns = std::int64_t(std::llround(rig.time_offset_s * 1e9));
  std::vector<std::pair<std::int64_t, std::int64_t>> win;
  for (const auto& v : views) win.emplace_back(v.stamp_ns + offset_ns - window_ns, v.stamp_ns + offset_ns);
  std::vector<std::vector<LidarPoint>> pts(views.size());
  {
    PcapLidarReader reader(session.lidarPcapPath());
    LidarScan scan;
    while (reader.nextScan(scan)) {
      for (std::size_t k = 0; k < views.size(); ++k) {
        if (scan.end_stamp_ns < win[k].first || scan.stamp_ns > win[k].second) continue;
        for (const auto& p : scan.points)
          if (p.stamp_ns >= win[k].first && p.stamp_ns <= win[k].second) pts[k].push_back(p);
      }
    }
  }

  for (std::size_t k = 0; k < views.size(); ++k) {
    SE3 T_cb;
    double rms = 0;
    if (!boardPoseFromCorners(views[k].corners, board, camera, T_cb, &rms)) {
      res.rejected.push_back({views[k].source, "board pose (PnP) failed"});
      continue;
    }
    if (pts[k].empty()) {
      res.rejected.push_back({views[k].source, "no LiDAR sweep at this time"});
      continue;
    }
    std::string why;
    auto o = extractBoardPlane(pts[k], T_cb, board, camera, res.initial, opt.extrinsics.lidar, &why);
    if (!o) {
      res.rejected.push_back({views[k].source, why});
      continue;
    }
    o->view = k;
    o->source = views[k].source;
    o->corners = views[k].corners;
    res.observations.push_back(std::move(*o));
  }
  if (int(res.observations.size()) < std::max(3, opt.extrinsics.min_views)) {
    std::string msg = "extrinsics: only " + std::to_string(res.observations.size()) + " of " +
                      std::to_string(views.size()) + " still board views have the board in the LiDAR data (need " +
                      std::to_string(std::max(3, opt.extrinsics.min_views)) + ")";
    for (std::size_t i = 0; i < res.rejected.size() && i < 5; ++i)
      msg += "; " + res.rejected[i].source + ": " + res.rejected[i].reason;
    throw CalibrationError(msg);
  }
  res.report = calibrateExtrinsics(res.observations, camera, board, opt.extrinsics);
  return res;
}

}  // namespace thermomap

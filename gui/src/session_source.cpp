#include "thermomap/gui/session_source.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <Eigen/Geometry>

#include <deque>

#include <fstream>

#include "thermomap/engine/sensor_source.h"
#include "thermomap/io/flir_file.h"
#include "thermomap/io/frame_folder.h"
#include "thermomap/io/kitti.h"
#include "thermomap/io/pcap_reader.h"
#include "thermomap/io/session.h"

namespace thermomap::gui {
namespace fs = std::filesystem;

const char* toString(SessionKind kind) {
  switch (kind) {
    case SessionKind::Folder: return "session";
    case SessionKind::Pcap: return "pcap";
    case SessionKind::RosBag: return "rosbag";
    case SessionKind::FlirFile: return "FLIR file";
    case SessionKind::Kitti: return "kitti";
  }
  return "?";
}

namespace {
std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}
}  // namespace

std::vector<std::pair<std::string, std::string>> SessionSummary::rows() const {
  std::vector<std::pair<std::string, std::string>> r;
  r.emplace_back("Kind", toString(kind));
  r.emplace_back("Path", path);
  if (!name.empty()) r.emplace_back("Name", name);
  r.emplace_back("Thermal camera", thermal_model.empty() ? "none" : thermal_model);
  if (width > 0) r.emplace_back("Image size", std::to_string(width) + " x " + std::to_string(height));
  r.emplace_back("Thermal frames", std::to_string(thermal_frames));
  if (!frames_dir.empty()) r.emplace_back("Frames folder", frames_dir);
  if (!frame_times.empty()) r.emplace_back("Frame times", frame_times);
  r.emplace_back("LiDAR", lidar_model.empty() ? "none" : lidar_model);
  if (!return_mode.empty()) r.emplace_back("Return mode", return_mode);
  r.emplace_back("Scans", std::to_string(scans));
  r.emplace_back("Points", std::to_string(points));
  if (data_packets || position_packets) {
    r.emplace_back("Data packets", std::to_string(data_packets));
    r.emplace_back("Position packets", std::to_string(position_packets));
    r.emplace_back("Malformed packets", std::to_string(malformed_packets));
    r.emplace_back("GPS fixes", std::to_string(gps_fixes));
  }
  if (rpm > 0) r.emplace_back("Rotation", fmt("%.0f rpm", rpm));
  r.emplace_back("Duration", fmt("%.2f s", duration_s));
  r.emplace_back("Calibration", has_calibration ? (calibration_path.empty() ? "yes" : calibration_path) : "none");
  r.emplace_back("Ground truth", has_ground_truth ? "yes" : "no");
  for (const auto& w : warnings) r.emplace_back("Warning", w);
  return r;
}

struct SessionSource::Impl {
  std::unique_ptr<SessionReader> session;
  std::string pcap_path;
  std::unique_ptr<FrameFolder> frames;  // a bare pcap's folder of frames
  // Sequential scan access: pcap readers only go forward, so a seek backwards reopens the file.
  std::unique_ptr<PcapLidarReader> reader;
  std::size_t next_scan = 0;  // index the reader returns next
  LidarScanPtr last_scan;
  std::size_t last_scan_index = SIZE_MAX;
  // A ROS1 bag: read forward through the engine's SensorSource (a seek backwards reopens the bag).
  std::string bag_path;
  std::unique_ptr<SensorSource> bag;
  std::size_t bag_next_frame = 0;
  std::deque<LidarScanPtr> bag_scans;  // the latest sweeps read, to pick the one of a frame
  // A FLIR file: its records' places (read again per step, so a long .seq is not held in memory), or the one
  // frame of a radiometric JPEG (its FFF record is in pieces).
  std::string flir_path;
  std::vector<std::pair<std::size_t, std::size_t>> flir_records;  // offset, size
  ThermalFramePtr flir_single;
};

SessionSource::~SessionSource() = default;

namespace {
// One pass over a pcap: the scan spans and the counters for the summary.
void indexPcap(const std::string& path, SessionSummary& s,
               std::vector<std::pair<std::int64_t, std::int64_t>>& spans) {
  PcapLidarReader reader(path);
  LidarScan scan;
  while (reader.nextScan(scan)) spans.emplace_back(scan.stamp_ns, scan.end_stamp_ns);
  const PcapStats& st = reader.stats();
  s.lidar_model = toString(reader.model());
  s.return_mode = toString(reader.returnMode());
  s.scans = spans.size();
  s.points = st.points;
  s.data_packets = st.data_packets;
  s.position_packets = st.position_packets;
  s.malformed_packets = st.malformed_packets;
  s.gps_fixes = st.gps_fixes;
  if (st.last_stamp_ns > st.first_stamp_ns) s.duration_s = double(st.last_stamp_ns - st.first_stamp_ns) * 1e-9;
  const ModelEvidence ev = reader.modelEvidence();
  s.rpm = ev.rpm;
  if (ev.contradiction) s.warnings.push_back(ev.message);
  for (const auto& w : reader.warnings()) {
    if (s.warnings.size() >= 8) break;
    s.warnings.push_back(w);
  }
  if (st.data_packets == 0)
    throw InputError(path + ": no Velodyne data packets on UDP port " + std::to_string(kVelodyneDataPort));
}
}  // namespace

std::shared_ptr<SessionSource> SessionSource::open(const std::string& path, const std::string& frames_dir) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path + ": no such file or folder");
  std::shared_ptr<SessionSource> src(new SessionSource);
  src->impl_ = std::make_unique<Impl>();
  SessionSummary& s = src->summary_;
  s.path = path;
  const std::string ext = fs::path(path).extension().string();

  const bool kitti = KittiReader::looksLikeKitti(path);  // read through the engine's source, like a bag
  if (fs::is_directory(path, ec) && !kitti) {
    s.kind = SessionKind::Folder;
    auto reader = std::make_unique<SessionReader>(path);
    const SessionInfo& info = reader->info();
    s.name = info.name.empty() ? fs::path(path).filename().string() : info.name;
    s.thermal_model = info.thermal_model;
    s.lidar_model = info.lidar_model;
    s.width = info.width;
    s.height = info.height;
    s.thermal_frames = reader->frames().size();
    s.has_ground_truth = reader->hasGroundTruth();
    if (s.has_ground_truth) {
      try {
        src->ground_truth_ = reader->groundTruth();
      } catch (const InputError& e) {
        s.warnings.push_back(e.what());
      }
    }
    s.has_calibration = true;
    src->calibration_ = reader->calibration();
    for (const auto& f : reader->frames()) src->step_stamps_ns_.push_back(f.stamp_ns);
    src->impl_->pcap_path = reader->lidarPcapPath();
    if (fs::exists(src->impl_->pcap_path, ec)) {
      const std::string model = s.lidar_model;
      indexPcap(src->impl_->pcap_path, s, src->scan_spans_ns_);
      if (s.lidar_model == "unknown") s.lidar_model = model;
    } else {
      s.warnings.push_back(src->impl_->pcap_path + ": missing, LiDAR stream not shown");
    }
    if (s.thermal_frames >= 2)
      s.duration_s = std::max(s.duration_s, double(src->step_stamps_ns_.back() - src->step_stamps_ns_.front()) * 1e-9);
    src->impl_->session = std::move(reader);
  } else if (!fs::is_directory(path, ec) && sniffFlirFile(path) != FlirFileKind::None) {
    // A FLIR recording: thermal only, temperatures from the file's own constants (docs/flir-files.md).
    FlirRecording rec = readFlirFile(path);
    s.kind = SessionKind::FlirFile;
    s.name = fs::path(path).filename().string();
    const FlirFrame& f0 = rec.frames.front();
    s.thermal_model = std::string("FLIR ") + flirFileKindName(rec.kind) +
                      (f0.camera.camera_model.empty() ? "" : " (" + f0.camera.camera_model + ")");
    s.width = f0.raw.width;
    s.height = f0.raw.height;
    s.thermal_frames = rec.frames.size();
    if (f0.has_camera_info) {
      src->file_radiometry_ = f0.radiometry();
    } else {
      s.warnings.push_back(path + ": no camera-info record: temperatures cannot be shown (counts only)");
    }
    s.frame_times = rec.has_times ? "the camera's Date/Time Original" : "none in the file: shown at 30 Hz";
    for (std::size_t i = 0; i < rec.frames.size(); ++i) {
      const FlirFrame& f = rec.frames[i];
      if (f.raw.width != s.width || f.raw.height != s.height)
        throw InputError(path + ": frame " + std::to_string(i) + " (offset " + std::to_string(f.record_offset) +
                         ") is " + std::to_string(f.raw.width) + "x" + std::to_string(f.raw.height) +
                         ", the first is " + std::to_string(s.width) + "x" + std::to_string(s.height));
      std::int64_t t = rec.has_times ? f.raw.stamp_ns : std::int64_t(i) * 1000000000LL / 30;
      if (!src->step_stamps_ns_.empty() && t <= src->step_stamps_ns_.back()) t = src->step_stamps_ns_.back() + 1;
      src->step_stamps_ns_.push_back(t);
      src->impl_->flir_records.emplace_back(f.record_offset, f.record_size);
    }
    if (s.thermal_frames >= 2)
      s.duration_s = double(src->step_stamps_ns_.back() - src->step_stamps_ns_.front()) * 1e-9;
    if (rec.kind == FlirFileKind::RadiometricJpeg) {
      auto one = std::make_shared<ThermalFrame>(std::move(rec.frames.front().raw));
      one->stamp_ns = src->step_stamps_ns_.front();
      src->impl_->flir_single = std::move(one);
    }
    src->impl_->flir_path = path;
    src->run_blocker_ = path + ": a FLIR recording alone has no LiDAR to track with; make a session of it and the "
                        "capture recorded with it: thermomap-cli convert " + s.name +
                        " --lidar CAPTURE.pcap --calibration RIG.yaml --out SESSION (docs/flir-files.md)";
  } else if (ext == ".pcap" || ext == ".pcapng" || ext == ".cap") {
    s.kind = SessionKind::Pcap;
    s.name = fs::path(path).filename().string();
    src->impl_->pcap_path = path;
    indexPcap(path, s, src->scan_spans_ns_);
    // A folder of 16-bit frames beside it (or the one given) and a rig calibration: docs/session-format.md.
    const PcapFramesLayout lay = locatePcapFrames(path, frames_dir);
    for (const auto& n : lay.notes) s.warnings.push_back(n);
    if (lay.frames_dir.empty()) {
      src->frames_missing_ = path + ": no folder of 16-bit frames found (looked for " +
                             joinAlternatives(lay.frames_dirs_tried) +
                             "); opened LiDAR only. Choose the frames folder to open the pcap with its thermal frames";
      s.warnings.push_back(src->frames_missing_);
      for (const auto& span : src->scan_spans_ns_) src->step_stamps_ns_.push_back(span.first);
    } else {
      auto frames = std::make_unique<FrameFolder>(lay.frames_dir);  // InputError: file, row/field, expected
      s.frames_dir = lay.frames_dir;
      s.frame_times = frames->timeSource();
      s.thermal_model = "16-bit frames";
      s.width = frames->width();
      s.height = frames->height();
      s.thermal_frames = frames->frames().size();
      for (const auto& f : frames->frames()) src->step_stamps_ns_.push_back(f.stamp_ns);
      const std::int64_t f0 = src->step_stamps_ns_.front(), f1 = src->step_stamps_ns_.back();
      if (s.thermal_frames >= 2) s.duration_s = std::max(s.duration_s, double(f1 - f0) * 1e-9);
      if (!src->scan_spans_ns_.empty() &&
          (f1 < src->scan_spans_ns_.front().first - 1'000'000'000LL || f0 > src->scan_spans_ns_.back().second + 1'000'000'000LL))
        s.warnings.push_back(lay.frames_dir + ": frame times " + fmt("%.3f", double(f0) * 1e-9) + " .. " +
                             fmt("%.3f s", double(f1) * 1e-9) + " (" + frames->timeSource() +
                             ") do not overlap the LiDAR times " +
                             fmt("%.3f", double(src->scan_spans_ns_.front().first) * 1e-9) + " .. " +
                             fmt("%.3f s", double(src->scan_spans_ns_.back().second) * 1e-9) + " of " + path +
                             ": expected both on one clock (UNIX time)");
      if (lay.calibration.empty()) {
        src->run_blocker_ = path + ": no rig calibration (looked for " + joinAlternatives(lay.calibrations_tried) +
                            "); opened for viewing without the LiDAR overlay. Running needs one: put calibration.yaml "
                            "(docs/session-format.md) in one of those places";
        s.warnings.push_back(src->run_blocker_);
      } else {
        RigCalibration calib = loadCalibrationYaml(lay.calibration);
        if (calib.camera.width != s.width || calib.camera.height != s.height)
          throw InputError(lay.calibration + ": camera " + std::to_string(calib.camera.width) + "x" +
                           std::to_string(calib.camera.height) + "; expected the frames' size " + std::to_string(s.width) +
                           "x" + std::to_string(s.height) + " (" + lay.frames_dir + ")");
        src->calibration_ = calib;
        s.has_calibration = true;
        s.calibration_path = lay.calibration;
      }
      src->impl_->frames = std::move(frames);
    }
  } else if (ext == ".bag" || kitti) {
    if (!kitti && !SensorSource::rosbagSupported()) throw InputError(path + ": this build has no ROS1 bag support");
    s.kind = kitti ? SessionKind::Kitti : SessionKind::RosBag;
    s.name = fs::path(path).filename().string();
    // The engine's bag source: the calibration beside the bag (InputError naming the files it looked for).
    std::unique_ptr<SensorSource> bag = SensorSource::open(path);
    src->calibration_ = bag->calibration();
    s.has_calibration = true;
    src->ground_truth_ = bag->groundTruth();
    s.has_ground_truth = !src->ground_truth_.empty();
    // One pass to index frames and sweeps.
    SensorItem item;
    std::int64_t first = -1, last = 0;
    while (bag->next(item)) {
      if (item.frame) {
        src->step_stamps_ns_.push_back(item.frame->stamp_ns);
        if (s.width == 0) {
          s.width = item.frame->width;
          s.height = item.frame->height;
        }
        if (first < 0) first = item.frame->stamp_ns;
        last = std::max(last, item.frame->stamp_ns);
      } else if (item.scan) {
        src->scan_spans_ns_.emplace_back(item.scan->stamp_ns, item.scan->end_stamp_ns);
        s.points += item.scan->points.size();
      }
    }
    s.thermal_frames = src->step_stamps_ns_.size();
    s.scans = src->scan_spans_ns_.size();
    s.thermal_model = !s.thermal_frames ? "" : kitti ? "8-bit camera (non-radiometric)" : "sensor_msgs/Image";
    s.lidar_model = !s.scans ? "" : kitti ? "KITTI velodyne .bin (no per-point time)" : "bag LiDAR stream";
    for (const auto& n : bag->notes()) s.warnings.push_back(n);
    if (s.thermal_frames >= 2) s.duration_s = double(last - first) * 1e-9;
    if (s.thermal_frames == 0)
      throw InputError(path + ": no thermal frames (expected a sensor_msgs/Image topic, mono16 or 16UC1)");
    src->impl_->bag_path = path;
  } else {
    throw InputError(path + ": not a session folder, .pcap, .bag or FLIR file (.seq, .csq, .fff, radiometric .jpg)");
  }
  return src;
}

std::string SessionSource::sessionDir() const {
  return summary_.kind == SessionKind::Folder ? summary_.path : std::string();
}

std::string SessionSource::runPath() const {
  if (summary_.kind == SessionKind::Pcap && (!impl_->frames || !calibration_)) return std::string();
  if (summary_.kind == SessionKind::FlirFile) return std::string();
  return summary_.path;
}

std::optional<SE3> SessionSource::groundTruthAt(std::int64_t stamp_ns) const {
  if (ground_truth_.empty()) return std::nullopt;
  const double t = double(stamp_ns) * 1e-9;
  auto it = std::lower_bound(ground_truth_.begin(), ground_truth_.end(), t,
                             [](const TumPose& p, double v) { return p.stamp_s < v; });
  if (it == ground_truth_.end()) --it;
  if (it != ground_truth_.begin() && std::abs((it - 1)->stamp_s - t) < std::abs(it->stamp_s - t)) --it;
  if (std::abs(it->stamp_s - t) > 0.2) return std::nullopt;
  const Eigen::Quaterniond q(it->qw, it->qx, it->qy, it->qz);
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.block<3, 3>(0, 0) = q.normalized().toRotationMatrix();
  T.block<3, 1>(0, 3) = Eigen::Vector3d(it->tx, it->ty, it->tz);
  return SE3(T);
}

std::optional<std::size_t> SessionSource::scanNear(std::int64_t t) const {
  if (scan_spans_ns_.empty()) return std::nullopt;
  // First scan whose end is at or after t; compare with its predecessor by distance to the span.
  auto it = std::lower_bound(scan_spans_ns_.begin(), scan_spans_ns_.end(), t,
                             [](const auto& span, std::int64_t v) { return span.second < v; });
  auto dist = [t](const std::pair<std::int64_t, std::int64_t>& sp) -> std::int64_t {
    if (t < sp.first) return sp.first - t;
    if (t > sp.second) return t - sp.second;
    return 0;
  };
  std::size_t best;
  if (it == scan_spans_ns_.end()) {
    best = scan_spans_ns_.size() - 1;
  } else {
    best = std::size_t(it - scan_spans_ns_.begin());
    if (best > 0 && dist(scan_spans_ns_[best - 1]) < dist(*it)) best -= 1;
  }
  // A scan more than half a second away is not "the scan of this frame".
  if (dist(scan_spans_ns_[best]) > 500'000'000) return std::nullopt;
  return best;
}

LidarScanPtr SessionSource::scanAt(std::size_t k) {
  Impl& d = *impl_;
  if (d.last_scan && d.last_scan_index == k) return d.last_scan;
  if (!d.reader || k < d.next_scan) {
    d.reader = std::make_unique<PcapLidarReader>(d.pcap_path);
    d.next_scan = 0;
  }
  auto scan = std::make_shared<LidarScan>();
  while (d.next_scan <= k) {
    if (!d.reader->nextScan(*scan)) {
      d.reader.reset();
      throw InputError(d.pcap_path + ": scan " + std::to_string(k) + " not found (file changed?)");
    }
    ++d.next_scan;
  }
  d.last_scan = std::move(scan);
  d.last_scan_index = k;
  return d.last_scan;
}

PlaybackStepPtr SessionSource::loadStep(std::size_t i) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (i >= step_stamps_ns_.size())
    throw InputError(summary_.path + ": step " + std::to_string(i) + " out of range (" +
                     std::to_string(step_stamps_ns_.size()) + " steps)");
  auto step = std::make_shared<PlaybackStep>();
  step->index = i;
  step->stamp_ns = step_stamps_ns_[i];
  if (impl_->session) {
    step->frame = std::make_shared<const ThermalFrame>(impl_->session->readFrame(i));
    const double offset_s = calibration_ ? calibration_->time_offset_s : 0.0;
    if (auto k = scanNear(step->stamp_ns + std::int64_t(std::llround(offset_s * 1e9)))) step->scan = scanAt(*k);
  } else if (impl_->frames) {
    step->frame = std::make_shared<const ThermalFrame>(impl_->frames->readFrame(i));
    const double offset_s = calibration_ ? calibration_->time_offset_s : 0.0;
    if (auto k = scanNear(step->stamp_ns + std::int64_t(std::llround(offset_s * 1e9)))) step->scan = scanAt(*k);
  } else if (!impl_->flir_path.empty()) {
    if (impl_->flir_single) {
      step->frame = impl_->flir_single;
    } else {
      const auto [off, size] = impl_->flir_records.at(i);
      std::ifstream in(impl_->flir_path, std::ios::binary);
      std::vector<std::uint8_t> buf(size);
      in.seekg(std::streamoff(off));
      in.read(reinterpret_cast<char*>(buf.data()), std::streamsize(size));
      if (!in || std::size_t(in.gcount()) != size)
        throw InputError(impl_->flir_path + ": frame " + std::to_string(i) + " at offset " + std::to_string(off) +
                         " cannot be read again (file changed?)");
      FlirFrame f = parseFlirFff(buf.data(), buf.size(), impl_->flir_path, off);
      f.raw.index = i;
      f.raw.stamp_ns = step->stamp_ns;
      step->frame = std::make_shared<const ThermalFrame>(std::move(f.raw));
    }
  } else if (!impl_->bag_path.empty()) {
    Impl& d = *impl_;
    if (!d.bag || i < d.bag_next_frame) {
      d.bag = SensorSource::open(d.bag_path);
      d.bag_next_frame = 0;
      d.bag_scans.clear();
    }
    SensorItem item;
    while (d.bag->next(item)) {
      if (item.scan) {
        d.bag_scans.push_back(std::move(item.scan));
        while (d.bag_scans.size() > 4) d.bag_scans.pop_front();
        continue;
      }
      if (!item.frame) continue;
      if (d.bag_next_frame++ == i) {
        step->frame = std::move(item.frame);
        break;
      }
    }
    if (!step->frame) {
      d.bag.reset();
      throw InputError(d.bag_path + ": frame " + std::to_string(i) + " not found (file changed?)");
    }
    // The sweep read last before this frame that is nearest in time (within 0.2 s).
    const std::int64_t t = step->stamp_ns + std::int64_t(std::llround(calibration_->time_offset_s * 1e9));
    std::int64_t best = 200'000'000;
    for (const auto& sc : d.bag_scans) {
      const std::int64_t dist = std::llabs((sc->stamp_ns + sc->end_stamp_ns) / 2 - t);
      if (dist < best) best = dist, step->scan = sc;
    }
  } else if (!scan_spans_ns_.empty()) {
    step->scan = scanAt(i);
  }
  if (step->frame && step->scan && calibration_) step->overlay = project(*step->scan, *calibration_);
  return step;
}

std::vector<OverlayPoint> SessionSource::project(const LidarScan& scan, const RigCalibration& calib) {
  std::vector<OverlayPoint> out;
  out.reserve(scan.points.size() / 4);
  const Eigen::Matrix3d R = calib.T_cam_lidar.rotation();
  const Eigen::Vector3d t = calib.T_cam_lidar.translation();
  const double w = calib.camera.width, h = calib.camera.height;
  for (const LidarPoint& p : scan.points) {
    const Eigen::Vector3d pc = R * Eigen::Vector3d(p.x, p.y, p.z) + t;
    if (pc.z() < 0.1) continue;
    // Far outside the field of view, rad-tan distortion folds points back into the image: reject by the
    // undistorted projection first.
    const double ux = calib.camera.fx * pc.x() / pc.z() + calib.camera.cx;
    const double uy = calib.camera.fy * pc.y() / pc.z() + calib.camera.cy;
    if (ux < -0.5 * w || ux > 1.5 * w || uy < -0.5 * h || uy > 1.5 * h) continue;
    auto uv = calib.camera.project(pc);
    if (!uv || !calib.camera.inImage(*uv)) continue;
    out.push_back({float(uv->x()), float(uv->y()), float(pc.z())});
  }
  return out;
}

}  // namespace thermomap::gui

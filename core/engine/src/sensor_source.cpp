#include "thermomap/engine/sensor_source.h"

#include <cmath>
#include <filesystem>

#include "thermomap/io/frame_folder.h"
#include "thermomap/io/kitti.h"
#include "thermomap/io/pcap_reader.h"
#ifdef THERMOMAP_ENGINE_HAVE_ROSBAG
#include "thermomap/io/rosbag_reader.h"
#endif

namespace fs = std::filesystem;

namespace thermomap {

namespace {

class SessionSource : public SensorSource {
 public:
  explicit SessionSource(const std::string& dir) : reader_(dir) {
    offset_ns_ = std::int64_t(std::llround(reader_.calibration().time_offset_s * 1e9));
    if (fs::exists(reader_.lidarPcapPath())) pcap_ = std::make_unique<PcapLidarReader>(reader_.lidarPcapPath());
    advanceScan();
  }
  bool next(SensorItem& item) override {
    item = SensorItem{};
    const bool have_frame = frame_i_ < reader_.frames().size();
    if (!have_frame && !next_scan_) return false;
    const std::int64_t frame_t = have_frame ? reader_.frames()[frame_i_].stamp_ns : INT64_MAX;
    const std::int64_t scan_t = next_scan_ ? next_scan_->end_stamp_ns - offset_ns_ : INT64_MAX;
    if (next_scan_ && scan_t <= frame_t) {
      item.scan = std::move(next_scan_);
      advanceScan();
    } else {
      item.frame = std::make_shared<ThermalFrame>(reader_.readFrame(frame_i_++));
    }
    return true;
  }
  const RigCalibration& calibration() const override { return reader_.calibration(); }
  std::vector<TumPose> groundTruth() const override {
    return reader_.hasGroundTruth() ? reader_.groundTruth() : std::vector<TumPose>{};
  }
  std::size_t frameCount() const override { return reader_.frames().size(); }
  std::string description() const override { return "session " + reader_.dir(); }

 private:
  void advanceScan() {
    next_scan_.reset();
    if (!pcap_) return;
    auto s = std::make_shared<LidarScan>();
    if (pcap_->nextScan(*s)) next_scan_ = s;
    else pcap_.reset();
  }
  SessionReader reader_;
  std::unique_ptr<PcapLidarReader> pcap_;
  std::shared_ptr<LidarScan> next_scan_;
  std::size_t frame_i_ = 0;
  std::int64_t offset_ns_ = 0;
};

// A KITTI folder: frame i's sweep, then its image (a sweep is handed over at its stamp, before the frame of the
// same time, as a session's sweep that ends at the frame).
class KittiSource : public SensorSource {
 public:
  explicit KittiSource(const std::string& dir) : reader_(dir) {}
  bool next(SensorItem& item) override {
    item = SensorItem{};
    const auto& fr = reader_.frames();
    const bool have_frame = frame_i_ < fr.size(), have_scan = scan_i_ < fr.size();
    if (!have_frame && !have_scan) return false;
    const std::int64_t frame_t = have_frame ? fr[frame_i_].stamp_ns : INT64_MAX;
    const std::int64_t scan_t = have_scan ? fr[scan_i_].scan_stamp_ns : INT64_MAX;
    if (have_scan && scan_t <= frame_t) item.scan = std::make_shared<LidarScan>(reader_.readScan(scan_i_++));
    else item.frame = std::make_shared<ThermalFrame>(reader_.readFrame(frame_i_++));
    return true;
  }
  const RigCalibration& calibration() const override { return reader_.calibration(); }
  std::vector<TumPose> groundTruth() const override { return reader_.groundTruth(); }
  std::size_t frameCount() const override { return reader_.frames().size(); }
  std::string description() const override {
    return std::string(reader_.layout() == KittiLayout::Raw ? "KITTI raw " : "KITTI odometry ") + reader_.dir() + " (" +
           reader_.camera() + ")";
  }
  std::vector<std::string> notes() const override { return reader_.notes(); }
  // A 64-beam sweep without per-point time (nothing to deskew) constrains the pose far better than the 8-bit
  // image at 10 Hz and ~0.7 m per frame: the joint alignment on, led by the LiDAR (the photometric term's weight
  // 0; it measured 0.34-0.58 % ATE with the image's share, 0.01-0.21 % without; docs/tracking.md, "KITTI folders").
  std::vector<std::pair<std::string, std::string>> parameterDefaults() const override {
    return {{"tracking.joint", "true"}, {"tracking.joint_photometric_weight", "0"}, {"tracking.joint_max_points", "2000"},
            // the session-6 local map (voxel planes of 5 keyframe sweeps): the nearest-neighbour map of session 8
            // was not measured on KITTI folders
            {"tracking.joint_nearest_map", "false"}, {"tracking.joint_map_keyframes", "5"}};
  }

 private:
  KittiReader reader_;
  std::size_t frame_i_ = 0, scan_i_ = 0;
};

#ifdef THERMOMAP_ENGINE_HAVE_ROSBAG
class BagSource : public SensorSource {
 public:
  BagSource(const std::string& path, const std::string& calib_path) : reader_(path), path_(path) {
    calib_ = loadCalibrationYaml(calib_path);
    // The simulator writes <bag>.groundtruth.tum; also accepted: <stem>.groundtruth.tum, groundtruth.tum.
    const fs::path gt0 = fs::path(path + ".groundtruth.tum");
    const fs::path gt = fs::path(path).parent_path() / (fs::path(path).stem().string() + ".groundtruth.tum");
    const fs::path gt2 = fs::path(path).parent_path() / "groundtruth.tum";
    if (fs::exists(gt0)) gt_ = readTum(gt0.string());
    else if (fs::exists(gt)) gt_ = readTum(gt.string());
    else if (fs::exists(gt2)) gt_ = readTum(gt2.string());
  }
  bool next(SensorItem& item) override {
    item = SensorItem{};
    RosbagMessage m;
    if (!reader_.next(m)) return false;
    if (m.kind == RosbagMessage::Kind::Thermal) item.frame = std::make_shared<ThermalFrame>(std::move(m.thermal));
    else item.scan = std::make_shared<LidarScan>(std::move(m.lidar));
    return true;
  }
  const RigCalibration& calibration() const override { return calib_; }
  std::vector<TumPose> groundTruth() const override { return gt_; }
  std::size_t frameCount() const override {
    for (const auto& t : reader_.topics())
      if (t.topic == reader_.thermalTopic()) return std::size_t(t.messages);
    return 0;
  }
  std::string description() const override { return "bag " + path_; }

 private:
  RosbagReader reader_;
  std::string path_;
  RigCalibration calib_;
  std::vector<TumPose> gt_;
};
#endif

}  // namespace

bool SensorSource::rosbagSupported() {
#ifdef THERMOMAP_ENGINE_HAVE_ROSBAG
  return true;
#else
  return false;
#endif
}

std::unique_ptr<SensorSource> SensorSource::open(const std::string& path, const std::string& calibration_yaml) {
  if (fs::is_directory(path)) {
    if (KittiReader::looksLikeKitti(path)) return std::make_unique<KittiSource>(path);
    return std::make_unique<SessionSource>(path);
  }
  if (!fs::exists(path)) throw InputError(path + ": no such session folder, KITTI folder or bag file");
  if (fs::path(path).extension() == ".bag") {
#ifdef THERMOMAP_ENGINE_HAVE_ROSBAG
    std::string calib = calibration_yaml;
    if (calib.empty()) {
      const fs::path a0 = fs::path(path + ".calibration.yaml");  // what the simulator writes
      const fs::path a = fs::path(path).parent_path() / (fs::path(path).stem().string() + ".calibration.yaml");
      const fs::path b = fs::path(path).parent_path() / "calibration.yaml";
      if (fs::exists(a0)) calib = a0.string();
      else if (fs::exists(a)) calib = a.string();
      else if (fs::exists(b)) calib = b.string();
      else
        throw InputError(path + ": a bag carries no rig calibration; expected " + a0.string() + ", " + a.string() + " or " + b.string() +
                         " (or pass --calib FILE)");
    }
    return std::make_unique<BagSource>(path, calib);
#else
    (void)calibration_yaml;
    throw InputError(path + ": this build has no ROS1 bag support");
#endif
  }
  throw InputError(path + ": expected a session folder, a KITTI folder or a .bag file");
}

namespace {

// A bare pcap with its folder of frames (core/io PcapFramesReader) as one time-ordered stream.
class PcapFramesSource : public SensorSource {
 public:
  PcapFramesSource(const std::string& pcap, const std::string& frames, const std::string& calib)
      : calib_(loadCalibrationYaml(calib)), reader_(pcap, frames, calib_.time_offset_s), pcap_(pcap) {
    const FrameFolder& f = reader_.frames();
    if (calib_.camera.width != f.width() || calib_.camera.height != f.height())
      throw InputError(calib + ": camera " + std::to_string(calib_.camera.width) + "x" +
                       std::to_string(calib_.camera.height) + "; expected the frames' size " + std::to_string(f.width()) +
                       "x" + std::to_string(f.height()) + " (" + frames + ")");
  }
  bool next(SensorItem& item) override {
    item = SensorItem{};
    return reader_.next(item.frame, item.scan);
  }
  const RigCalibration& calibration() const override { return calib_; }
  std::size_t frameCount() const override { return reader_.frames().frames().size(); }
  std::string description() const override { return "pcap " + pcap_ + " with frames " + reader_.frames().dir(); }

 private:
  RigCalibration calib_;
  PcapFramesReader reader_;
  std::string pcap_;
};

}  // namespace

std::unique_ptr<SensorSource> SensorSource::openPcapFrames(const std::string& pcap, const std::string& frames_dir,
                                                           const std::string& calib) {
  if (!std::filesystem::is_regular_file(pcap)) throw InputError(pcap + ": no such pcap file");
  const PcapFramesLayout lay = locatePcapFrames(pcap, frames_dir, calib);
  if (lay.frames_dir.empty())
    throw InputError(pcap + ": no folder of 16-bit frames (looked for " + joinAlternatives(lay.frames_dirs_tried) +
                     "); name the frames folder (CLI: --frames DIR)");
  if (lay.calibration.empty())
    throw InputError(pcap + ": no rig calibration (looked for " + joinAlternatives(lay.calibrations_tried) +
                     "); name the calibration (CLI: --calib FILE)");
  return std::make_unique<PcapFramesSource>(pcap, lay.frames_dir, lay.calibration);
}

}  // namespace thermomap

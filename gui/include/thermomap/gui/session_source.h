#pragma once
// What the GUI opens: a session folder, a .pcap (with a folder of 16-bit frames, or LiDAR only), a ROS1
// .bag or a FLIR recording (.seq, .csq, .fff, radiometric JPEG: thermal only, with its own radiometry), seen
// as one sequence of
// playback steps (a thermal frame and the LiDAR scan closest to it in time). No Qt widgets here; the
// loading runs on worker threads, one request at a time (the mutex makes concurrent calls safe anyway).
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "thermomap/io/calibration.h"
#include "thermomap/io/session.h"
#include "thermomap/io/types.h"

namespace thermomap::gui {

enum class SessionKind { Folder, Pcap, RosBag, FlirFile, Kitti };
const char* toString(SessionKind kind);

// What the summary panel shows before anything runs.
struct SessionSummary {
  SessionKind kind = SessionKind::Folder;
  std::string path;
  std::string name;
  std::string thermal_model;     // empty when the source has no thermal stream
  std::string lidar_model;       // "VLP-16", ...
  std::string return_mode;
  int width = 0, height = 0;     // thermal image size
  std::uint64_t thermal_frames = 0;
  std::uint64_t scans = 0;       // rotations closed by an azimuth wrap
  std::uint64_t points = 0;      // non-zero LiDAR returns
  std::uint64_t data_packets = 0, position_packets = 0, malformed_packets = 0, gps_fixes = 0;
  double duration_s = 0;
  double rpm = 0;
  bool has_calibration = false;
  bool has_ground_truth = false;
  std::string frames_dir;        // a .pcap's folder of frames (empty: LiDAR only)
  std::string frame_times;       // where the frame times came from (a timestamp file, or the file names)
  std::string calibration_path;  // a .pcap's rig calibration YAML (empty: none found)
  std::vector<std::string> warnings;
  // Ordered (field, value) rows for display; the panel and the log print these.
  std::vector<std::pair<std::string, std::string>> rows() const;
};

struct ThermalImage;  // thermal_image.h

// A LiDAR point projected into the thermal image.
struct OverlayPoint {
  float u = 0, v = 0;   // pixel
  float depth_m = 0;    // z in the camera frame
};

// One step of playback: what the thermal view and the raw map view show. Immutable once built.
struct PlaybackStep {
  std::size_t index = 0;         // step index in [0, SessionSource::stepCount())
  std::int64_t stamp_ns = 0;
  ThermalFramePtr frame;         // null for LiDAR-only sources
  LidarScanPtr scan;             // null when the source has no LiDAR or no scan near this time
  std::vector<OverlayPoint> overlay;  // scan points that project into the frame (needs a calibration)
  std::shared_ptr<const ThermalImage> image;  // composed by the playback worker (null: compose on show)
};
using PlaybackStepPtr = std::shared_ptr<const PlaybackStep>;

class SessionSource {
 public:
  // Reads headers and indexes the streams (the whole pcap is read once to count and time its scans).
  // Throws InputError naming the file and the reason.
  // For a .pcap, `frames_dir` names its folder of 16-bit frames; empty: found beside it (locatePcapFrames()).
  static std::shared_ptr<SessionSource> open(const std::string& path, const std::string& frames_dir = "");
  ~SessionSource();

  const SessionSummary& summary() const { return summary_; }
  const std::string& path() const { return summary_.path; }
  SessionKind kind() const { return summary_.kind; }
  // Thermal frames when the source has them, else LiDAR scans.
  std::size_t stepCount() const { return step_stamps_ns_.size(); }
  std::int64_t stepStamp(std::size_t i) const { return step_stamps_ns_.at(i); }
  const std::vector<std::int64_t>& stepStamps() const { return step_stamps_ns_; }
  bool hasCalibration() const { return calibration_.has_value(); }
  const std::optional<RigCalibration>& calibration() const { return calibration_; }
  // Counts to temperature: the rig calibration's, or a FLIR file's own (which has no rig calibration).
  std::optional<Radiometry> radiometry() const {
    if (calibration_) return calibration_->radiometry;
    return file_radiometry_;
  }
  // Session folder path for the engine (empty for pcap / bag sources).
  std::string sessionDir() const;
  // What the engine runs on (SensorSource::open): the folder or the bag; the pcap when it has frames (with
  // framesDir() and calibrationPath()); empty for a LiDAR-only pcap.
  std::string runPath() const;
  // A .pcap's folder of frames and its rig calibration YAML (empty when none).
  const std::string& framesDir() const { return summary_.frames_dir; }
  const std::string& calibrationPath() const { return summary_.calibration_path; }
  // A .pcap with no frames folder found: the message that says where one was looked for.
  const std::string& framesMissing() const { return frames_missing_; }
  // Why Run is refused (e.g. frames without a calibration); empty when it can run.
  const std::string& runBlocker() const { return run_blocker_; }
  // Ground-truth camera poses (groundtruth.tum, stamps in seconds), empty when absent.
  const std::vector<TumPose>& groundTruth() const { return ground_truth_; }
  // The ground-truth pose nearest in time to stamp_ns (within 0.2 s), as T_world_cam.
  std::optional<SE3> groundTruthAt(std::int64_t stamp_ns) const;

  // Loads step i (thread-safe; expensive: reads and decodes files). Throws InputError.
  PlaybackStepPtr loadStep(std::size_t i);

  // Projects a scan into the image with the rig calibration (T_cam_lidar, pinhole + rad-tan).
  static std::vector<OverlayPoint> project(const LidarScan& scan, const RigCalibration& calib);

 private:
  SessionSource() = default;
  LidarScanPtr scanAt(std::size_t scan_index);
  std::optional<std::size_t> scanNear(std::int64_t lidar_stamp_ns) const;

  struct Impl;
  std::unique_ptr<Impl> impl_;
  SessionSummary summary_;
  std::optional<RigCalibration> calibration_;
  std::optional<Radiometry> file_radiometry_;
  std::vector<TumPose> ground_truth_;
  std::vector<std::int64_t> step_stamps_ns_;
  std::string frames_missing_, run_blocker_;
  // Start/end stamps of every closed scan, in file order.
  std::vector<std::pair<std::int64_t, std::int64_t>> scan_spans_ns_;
  std::mutex mutex_;
};

}  // namespace thermomap::gui

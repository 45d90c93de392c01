#pragma once
// The one adapter between the engine's callbacks (worker threads) and the GUI thread. Workers post
// immutable snapshots; the bridge keeps only the newest of each kind and delivers it with a queued
// signal, so a GUI that falls behind skips stale frames instead of queueing them (droppedFrames()), and a
// worker never waits for the GUI (no BlockingQueuedConnection, no shared mutable state beyond one slot).
// Frames go through the bridge's own composing thread first: it colours the newest frame with the thermal
// view's settings (palette LUT, range, LiDAR overlay) into a ready QImage, one frame in flight to the GUI
// at a time and at most one every minFrameInterval, so the GUI thread only paints.
#include <QObject>
#include <QString>
#include <atomic>
#include <condition_variable>
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "thermomap/geometry/se3.h"
#include "thermomap/gui/display_cloud.h"
#include "thermomap/gui/session_source.h"
#include "thermomap/gui/thermal_image.h"
#include "thermomap/io/types.h"
#include "thermomap/mapping/map_types.h"

namespace thermomap {
class MapBuilder;
}

namespace thermomap::gui {

struct RunStats {
  std::size_t frames = 0, keyframes = 0, lost = 0, scans = 0, total_frames = 0, loops = 0;
  std::size_t lidar_only = 0;  // frames carried by the LiDAR (the image had no usable texture)
  double fps = 0;              // frames tracked per wall second (recent)
  double ms_per_frame = 0;     // tracking time of the last frame
  double mean_ms_per_frame = 0;
  double residual_sigma = 0;   // robust residual scale of the last frame (counts)
  double inlier_ratio = 0;
  double speed_mps = 0;        // camera speed from the last two poses
  double stream_time_s = 0;    // since the first frame
  std::string status;          // tracking state of the last frame
  double progress = 0;         // 0..1 of the session's frames
};

// What the thermal view and the trajectory show after each tracked frame.
struct FrameSnapshot {
  ThermalFramePtr frame;
  std::vector<OverlayPoint> overlay;            // the LiDAR sweep used for this frame, projected
  std::vector<Eigen::Vector2f> tracked_pixels;  // tracked keyframe points in this frame
  SE3 T_world_cam;
  std::vector<Eigen::Vector3d> trajectory;      // camera positions so far
  RunStats stats;
  ThermalImagePtr image;                        // composed by the bridge (null until then)
};
using FrameSnapshotPtr = std::shared_ptr<const FrameSnapshot>;

// The map so far (rebuilt by the mapping worker every few keyframes).
struct MapSnapshot {
  std::shared_ptr<const ThermoCloud> cloud;
  DisplayCloudPtr display;     // what the map view draws of it (prepared by the mapping worker)
  std::vector<SE3> keyframes;  // T_world_cam (loop-corrected when loops were closed)
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> loop_edges;  // keyframe positions joined by loops
};
using MapSnapshotPtr = std::shared_ptr<const MapSnapshot>;

struct RunOutcome {
  bool cancelled = false;
  bool failed = false;
  std::string message;
  RunStats stats;
  std::shared_ptr<const ThermoCloud> cloud;        // final map (kept on cancel: nothing is lost)
  std::vector<TimedPose> trajectory;               // every tracked frame
  std::vector<SE3> keyframes;
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> loop_edges;
  DisplayCloudPtr display, display_lod;            // the final map, prepared for the map view
  std::shared_ptr<const MapBuilder> map_builder;   // for meshing at export time
  std::string map_store;                           // an opened map.tmdb: meshing rebuilds the fused map from it
  double wall_s = 0;
};
using RunOutcomePtr = std::shared_ptr<const RunOutcome>;

class EngineBridge : public QObject {
  Q_OBJECT
 public:
  explicit EngineBridge(QObject* parent = nullptr);
  ~EngineBridge() override;

  // --- GUI thread: how frames are composed (the thermal view's settings), and the delivery rate.
  void setThermalSettings(const ThermalDisplaySettings& s);
  void setMinFrameInterval(std::chrono::milliseconds interval) { min_interval_ms_ = int(interval.count()); }

  // --- any thread
  void postFrame(FrameSnapshotPtr s);
  void postMap(MapSnapshotPtr s);
  void postProgress(double fraction);
  void postLog(int level, const std::string& text);  // QtMsgType values
  void postFinished(RunOutcomePtr outcome);

  std::uint64_t postedFrames() const { return posted_frames_; }
  std::uint64_t deliveredFrames() const { return delivered_frames_; }
  std::uint64_t droppedFrames() const { return posted_frames_ - delivered_frames_ - pendingFrame(); }

 signals:
  void frameSnapshot(thermomap::gui::FrameSnapshotPtr snapshot);
  void mapSnapshot(thermomap::gui::MapSnapshotPtr snapshot);
  void progress(double fraction);
  void logMessage(int level, const QString& text);
  void finished(thermomap::gui::RunOutcomePtr outcome);

 private:
  void composeLoop();
  void releaseFrameSlot();  // GUI thread: lets the composer send the next frame (try-lock, retried)
  void deliverFrame(FrameSnapshotPtr s);
  void deliverMap();
  std::uint64_t pendingFrame() const;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  FrameSnapshotPtr frame_;        // newest posted, not yet composed
  bool in_flight_ = false;        // a composed frame is on its way to the GUI
  bool stop_ = false;
  ThermalDisplaySettings settings_;
  std::atomic<int> min_interval_ms_{66};  // 15 frames per second at most
  std::chrono::steady_clock::time_point last_delivery_{};
  std::thread composer_;
  MapSnapshotPtr map_;
  bool map_queued_ = false;
  std::atomic<std::uint64_t> posted_frames_{0}, delivered_frames_{0};
};

}  // namespace thermomap::gui

Q_DECLARE_METATYPE(thermomap::gui::FrameSnapshotPtr)
Q_DECLARE_METATYPE(thermomap::gui::MapSnapshotPtr)
Q_DECLARE_METATYPE(thermomap::gui::RunOutcomePtr)

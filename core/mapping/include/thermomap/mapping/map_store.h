#pragma once
// The map store: one SQLite file (RESULT_DIR/map.tmdb) holding everything a run produced, so the GUI and
// `export` open a map without re-running anything: the session reference, the rig calibration, the run's
// parameters (key/value), keyframes (pose, raw frame as a 16-bit PNG, depth points), loop edges, map
// points (anchored to their keyframe) and the per-frame trajectory.
//
// Each write is one transaction (WAL journal): a killed writer leaves a store that opens and holds every
// keyframe whose write had returned. Reading while a run writes is allowed (WAL readers do not block).
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "thermomap/geometry/se3.h"
#include "thermomap/io/calibration.h"
#include "thermomap/io/types.h"
#include "thermomap/mapping/map_types.h"

namespace thermomap {

// What the tracker hands to mapping for each keyframe.
struct KeyframeData {
  std::int64_t id = 0;        // unique, increasing
  std::int64_t stamp_ns = 0;  // time of the thermal frame
  SE3 T_world_cam;            // keyframe pose (camera frame)
  ThermalFrame frame;         // raw counts of the keyframe's thermal frame
  // Depth points (the LiDAR sweep, deskewed) in this keyframe's camera frame. Give the whole sweep (e.g.
  // tracking's lidarToCamera() output), not only the ~1k points tracking samples: the map is made of these.
  std::vector<Eigen::Vector3f> points_cam;
};

struct LoopEdge {
  std::int64_t from_id = 0, to_id = 0;
  SE3 T_from_to;            // relative pose measured by loop verification
  double weight = 1.0;      // information scale (1 = nominal)
};

// Map points of one keyframe, in that keyframe's camera frame (so a pose correction moves them).
struct AnchoredPoints {
  std::int64_t keyframe_id = 0;
  std::vector<Eigen::Vector3f> xyz_cam;
  std::vector<float> temp_k;
  std::vector<std::uint16_t> views;
};

class MapStore {
 public:
  // Creates (or truncates) a store at path; parent folders are created. Throws InputError.
  static MapStore create(const std::string& path);
  // Opens an existing store; throws InputError naming the file when it is missing, not a ThermoMap store,
  // or of a newer schema.
  static MapStore open(const std::string& path, bool writable = false);
  // path = dir + "/map.tmdb"
  static std::string pathIn(const std::string& result_dir);

  MapStore(MapStore&&) noexcept;
  MapStore& operator=(MapStore&&) noexcept;
  ~MapStore();

  const std::string& path() const;
  int schemaVersion() const;

  void setSession(const std::string& session_ref);  // e.g. the session folder or bag path
  std::string session() const;
  void setCalibration(const RigCalibration& calib);
  std::optional<RigCalibration> calibration() const;
  void setParameter(const std::string& key, const std::string& value);
  void setParameters(const std::map<std::string, std::string>& kv);  // one transaction
  std::map<std::string, std::string> parameters() const;
  std::optional<std::string> parameter(const std::string& key) const;

  // One transaction each. Writing an existing id replaces it.
  void writeKeyframe(const KeyframeData& kf);
  void updateKeyframePoses(const std::vector<std::pair<std::int64_t, SE3>>& poses);
  void writeLoopEdge(const LoopEdge& edge);
  void writeMapPoints(const AnchoredPoints& points);
  void writeTrajectory(const std::vector<TimedPose>& poses);  // replaces the stored trajectory

  std::size_t keyframeCount() const;
  std::vector<std::int64_t> keyframeIds() const;  // ascending
  // Throws InputError naming the store and the id when absent or corrupt.
  KeyframeData readKeyframe(std::int64_t id, bool with_frame = true) const;
  // The keyframes of ids in that order, their frames decoded on `threads` workers (0 = one per hardware
  // thread); the same data as readKeyframe one by one.
  std::vector<KeyframeData> readKeyframes(const std::vector<std::int64_t>& ids, bool with_frame = true,
                                          int threads = 0) const;
  std::vector<TimedPose> keyframePoses() const;  // ascending id
  std::vector<LoopEdge> loopEdges() const;
  std::vector<AnchoredPoints> mapPoints() const;
  std::vector<TimedPose> trajectory() const;

 private:
  struct Impl;
  explicit MapStore(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace thermomap

namespace thermomap {

// One call for a finished run (e.g. from `thermomap-cli run`): creates RESULT_DIR/map.tmdb with the session
// reference, calibration, parameters, keyframes, loop edges, the per-frame trajectory and (unless
// with_map_points is false) the fused map points, anchored per keyframe (MapBuilder defaults). A run that wants
// its store to survive a crash writes keyframes as they come through MapStore::writeKeyframe instead.
void writeMapStore(const std::string& result_dir, const std::string& session_ref, const RigCalibration& calib,
                   const std::vector<KeyframeData>& keyframes, const std::vector<TimedPose>& trajectory,
                   const std::map<std::string, std::string>& parameters = {},
                   const std::vector<LoopEdge>& loop_edges = {}, bool with_map_points = true);

}  // namespace thermomap

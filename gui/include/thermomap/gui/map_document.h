#pragma once
// A saved map (RESULT_DIR/map.tmdb, the SQLite store `thermomap-cli run` writes) opened without re-running:
// keyframe poses, the trajectory, the loop edges and the map points (anchored to their keyframes, placed in
// the world with the stored keyframe poses), prepared for display on a worker thread.
#include <QObject>
#include <QString>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "thermomap/gui/display_cloud.h"
#include "thermomap/gui/engine_bridge.h"

namespace thermomap::gui {

struct LoadedMap {
  std::string path;
  std::string session;  // what the run was made from
  std::vector<std::pair<std::string, std::string>> rows;  // summary for the session panel
  std::vector<Eigen::Vector3d> trajectory;
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> loop_edges;
  RunOutcomePtr outcome;  // cloud, trajectory, keyframes: what Export writes
  DisplayCloudPtr display, display_lod;
};
using LoadedMapPtr = std::shared_ptr<const LoadedMap>;

// Any thread; throws InputError naming the file (missing, not a ThermoMap store, newer schema, corrupt).
LoadedMapPtr loadMap(const std::string& path);

class MapDocument : public QObject {
  Q_OBJECT
 public:
  explicit MapDocument(QObject* parent = nullptr);
  void open(const QString& path);  // loads on a worker; opened() or failed() on the GUI thread
  const LoadedMapPtr& map() const { return map_; }

 signals:
  void opening(const QString& path);
  void opened(thermomap::gui::LoadedMapPtr map);
  void failed(const QString& path, const QString& message);

 private:
  LoadedMapPtr map_;
  quint64 generation_ = 0;
};

}  // namespace thermomap::gui

Q_DECLARE_METATYPE(thermomap::gui::LoadedMapPtr)

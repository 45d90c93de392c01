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

namespace thermomap {
struct TexturedMesh;
}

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
using TexturedMeshPtr = std::shared_ptr<const TexturedMesh>;
// Any thread: the store's TSDF mesh with its thermal texture atlas, as `thermomap-cli export --mesh X.obj`
// makes it (registry defaults; keyframes, sweeps and frames from the store). Throws InputError.
TexturedMeshPtr buildTexturedMesh(const std::string& store_path);

class MapDocument : public QObject {
  Q_OBJECT
 public:
  explicit MapDocument(QObject* parent = nullptr);
  void open(const QString& path);  // loads on a worker; opened() or failed() on the GUI thread
  const LoadedMapPtr& map() const { return map_; }
  // The open map's textured mesh on a worker; meshReady() or failed() on the GUI thread.
  void buildMesh();

 signals:
  void opening(const QString& path);
  void opened(thermomap::gui::LoadedMapPtr map);
  void failed(const QString& path, const QString& message);
  void meshReady(thermomap::gui::TexturedMeshPtr mesh);

 private:
  LoadedMapPtr map_;
  quint64 generation_ = 0;
};

}  // namespace thermomap::gui

Q_DECLARE_METATYPE(thermomap::gui::LoadedMapPtr)
Q_DECLARE_METATYPE(thermomap::gui::TexturedMeshPtr)

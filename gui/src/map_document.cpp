#include "thermomap/gui/map_document.h"

#include <QFutureWatcher>
#include <QtConcurrent/QtConcurrentRun>
#include <cmath>
#include <exception>
#include <map>

#include "thermomap/engine/mesh_params.h"
#include "thermomap/mapping/map_builder.h"
#include "thermomap/mapping/map_store.h"
#include "thermomap/mapping/mesher.h"
#include "thermomap/mapping/texture_atlas.h"

namespace thermomap::gui {

LoadedMapPtr loadMap(const std::string& path) {
  const MapStore store = MapStore::open(path);
  auto m = std::make_shared<LoadedMap>();
  auto outcome = std::make_shared<RunOutcome>();
  m->path = path;
  m->session = store.session();

  std::map<std::int64_t, SE3> pose;  // keyframe id -> T_world_cam
  const std::vector<std::int64_t> ids = store.keyframeIds();
  const std::vector<TimedPose> kf_poses = store.keyframePoses();  // ascending id, like keyframeIds()
  if (ids.size() != kf_poses.size())
    throw InputError(path + ": " + std::to_string(ids.size()) + " keyframe ids but " +
                     std::to_string(kf_poses.size()) + " keyframe poses");
  for (std::size_t i = 0; i < ids.size(); ++i) {
    pose[ids[i]] = kf_poses[i].T_world_cam;
    outcome->keyframes.push_back(kf_poses[i].T_world_cam);
  }

  // Map points in their keyframe's camera frame -> world.
  auto cloud = std::make_shared<ThermoCloud>();
  std::size_t orphans = 0, with_temperature = 0;
  for (const AnchoredPoints& a : store.mapPoints()) {
    auto it = pose.find(a.keyframe_id);
    if (it == pose.end()) {
      orphans += a.xyz_cam.size();
      continue;
    }
    const Eigen::Matrix3f R = it->second.rotation().cast<float>();
    const Eigen::Vector3f t = it->second.translation().cast<float>();
    cloud->reserve(cloud->size() + a.xyz_cam.size());
    for (std::size_t i = 0; i < a.xyz_cam.size(); ++i) {
      const float temp = i < a.temp_k.size() ? a.temp_k[i] : std::nanf("");
      const std::uint16_t views = i < a.views.size() ? a.views[i] : 0;
      cloud->push_back(R * a.xyz_cam[i] + t, temp, views);
      with_temperature += std::isfinite(temp);
    }
  }

  for (const TimedPose& p : store.trajectory()) m->trajectory.push_back(p.T_world_cam.translation());
  outcome->trajectory = store.trajectory();
  if (m->trajectory.empty())  // a run interrupted before its end has keyframes only
    for (const TimedPose& p : kf_poses) m->trajectory.push_back(p.T_world_cam.translation());

  const std::vector<LoopEdge> loops = store.loopEdges();
  for (const LoopEdge& e : loops) {
    auto a = pose.find(e.from_id), b = pose.find(e.to_id);
    if (a != pose.end() && b != pose.end()) m->loop_edges.emplace_back(a->second.translation(), b->second.translation());
  }
  outcome->loop_edges = m->loop_edges;

  if (!cloud->empty()) {
    m->display = makeDisplayCloud(*cloud, pointBudgets().still);
    m->display_lod = m->display->size() > pointBudgets().interactive ? subsample(*m->display, pointBudgets().interactive)
                                                                   : m->display;
  }
  outcome->stats.frames = outcome->trajectory.size();
  outcome->stats.keyframes = ids.size();
  outcome->stats.loops = loops.size();
  outcome->message = "map " + path;
  outcome->map_store = path;  // the export dialog meshes from the store (keyframes, depth, frames)
  outcome->cloud = cloud;
  outcome->display = m->display;
  outcome->display_lod = m->display_lod;

  auto& r = m->rows;
  r.emplace_back("Kind", "map");
  r.emplace_back("Path", path);
  r.emplace_back("Session", m->session.empty() ? "unknown" : m->session);
  r.emplace_back("Schema", std::to_string(store.schemaVersion()));
  r.emplace_back("Keyframes", std::to_string(ids.size()));
  r.emplace_back("Trajectory poses", std::to_string(outcome->trajectory.size()));
  r.emplace_back("Loop edges", std::to_string(loops.size()));
  r.emplace_back("Map points", std::to_string(cloud->size()));
  r.emplace_back("With temperature", std::to_string(with_temperature));
  r.emplace_back("Calibration", store.calibration() ? "yes" : "none");
  if (orphans) r.emplace_back("Warning", std::to_string(orphans) + " map points of unknown keyframes skipped");
  m->outcome = outcome;
  return m;
}

TexturedMeshPtr buildTexturedMesh(const std::string& store_path) {
  const MapStore store = MapStore::open(store_path);
  ParameterRegistry reg;
  declareMeshParameters(reg);
  MeshParams mp = meshParamsFrom(reg);
  mp.method = MeshMethod::Tsdf;
  MapParams params;
  if (auto v = store.parameter("mapping.voxel_m")) params.voxel_m = std::stod(*v);
  const MapBuilder builder = mapBuilderFromStore(store, params);
  if (builder.keyframeCount() == 0) throw InputError(store_path + ": the map store holds no keyframes");
  const ThermoMesh mesh = buildMesh(builder, mp);
  return std::make_shared<TexturedMesh>(buildTextureAtlas(mesh, builder, atlasParamsFrom(reg)));
}

namespace {
struct LoadResult {
  LoadedMapPtr map;
  QString error;
};
}  // namespace

MapDocument::MapDocument(QObject* parent) : QObject(parent) {
  qRegisterMetaType<thermomap::gui::LoadedMapPtr>("thermomap::gui::LoadedMapPtr");
  qRegisterMetaType<thermomap::gui::TexturedMeshPtr>("thermomap::gui::TexturedMeshPtr");
}

void MapDocument::buildMesh() {
  if (!map_) return;
  const quint64 id = generation_;
  const QString path = QString::fromStdString(map_->path);
  struct Result {
    TexturedMeshPtr mesh;
    QString error;
  };
  auto* watcher = new QFutureWatcher<Result>(this);
  connect(watcher, &QFutureWatcher<Result>::finished, this, [this, watcher, id, path] {
    watcher->deleteLater();
    const Result r = watcher->result();
    if (id != generation_) return;  // another map was opened meanwhile
    if (!r.mesh) emit failed(path, r.error);
    else emit meshReady(r.mesh);
  });
  watcher->setFuture(QtConcurrent::run([p = map_->path]() -> Result {
    try {
      return {buildTexturedMesh(p), {}};
    } catch (const std::exception& e) {
      return {nullptr, QString::fromStdString(e.what())};
    }
  }));
}

void MapDocument::open(const QString& path) {
  const quint64 id = ++generation_;
  emit opening(path);
  auto* watcher = new QFutureWatcher<LoadResult>(this);
  connect(watcher, &QFutureWatcher<LoadResult>::finished, this, [this, watcher, id, path] {
    watcher->deleteLater();
    const LoadResult r = watcher->result();
    if (id != generation_) return;
    if (!r.map) {
      emit failed(path, r.error);
      return;
    }
    map_ = r.map;
    emit opened(map_);
  });
  const std::string p = path.toStdString();
  watcher->setFuture(QtConcurrent::run([p]() -> LoadResult {
    try {
      return {loadMap(p), {}};
    } catch (const std::exception& e) {
      return {nullptr, QString::fromStdString(e.what())};
    }
  }));
}

}  // namespace thermomap::gui

// thermomap-cli export RESULT_DIR [--cloud FILE] [--mesh FILE] [--trajectory FILE] [--colormap NAME]
//                                 [--range LO HI] [--auto-range] [--voxel M]
// Reads RESULT_DIR/map.tmdb (written by `run`), builds the thermographic map from its keyframes and writes
// the requested files; the format follows each file's extension.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "commands.h"
#include "thermomap/mapping/colormap.h"
#include "thermomap/mapping/map_builder.h"
#include "thermomap/mapping/map_store.h"
#include "thermomap/mapping/mesher.h"
#include "thermomap/mapping/writers.h"

namespace thermomap::cli {
namespace {

struct ExportArgs {
  std::string result_dir, cloud, mesh, trajectory;
  std::string colormap = "balance";
  std::vector<double> range_c;  // LO HI in degrees Celsius
  bool auto_range = false;
  double voxel_m = -1;
  std::string mesh_method = "greedy";
  int threads = 0;
  int min_views = 0;  // 0 = MapParams default
  double emissivity = 1.0;       // object parameters applied to the apparent temperatures
  double reflected_c = 20.0;
  bool quiet = false;
};

// A one-line progress bar on stderr when it is a terminal; silent otherwise.
class ProgressBar {
 public:
  explicit ProgressBar(bool enabled) : enabled_(enabled && ::isatty(2)) {}
  ~ProgressBar() { finish(); }
  ProgressFn stage(const std::string& name) {
    finish();
    name_ = name;
    last_ = -1;
    started_ = std::chrono::steady_clock::now();
    open_ = true;
    return [this](double f) { draw(f); };
  }
  void finish() {
    if (enabled_ && last_ >= 0) std::fprintf(stderr, "\n");
    last_ = -1;
    if (open_) {
      timings_ += (timings_.empty() ? "" : ", ") + name_ + " " + seconds(started_);
      open_ = false;
    }
  }
  // "reading keyframes 2.1 s, temperatures 9.8 s, ..." for the stages finished so far.
  const std::string& timings() const { return timings_; }
  static std::string seconds(std::chrono::steady_clock::time_point t0) {
    char b[32];
    std::snprintf(b, sizeof b, "%.1f s", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    return b;
  }

 private:
  void draw(double f) {
    if (!enabled_) return;
    const int pct = int(std::clamp(f, 0.0, 1.0) * 100.0 + 0.5);
    if (pct == last_) return;
    last_ = pct;
    const int width = 30, fill = pct * width / 100;
    std::fprintf(stderr, "\r%-22s [%.*s%*s] %3d%%", name_.c_str(), fill, "##############################",
                 width - fill, "", pct);
    std::fflush(stderr);
  }
  bool enabled_;
  std::string name_;
  int last_ = -1;
  bool open_ = false;
  std::chrono::steady_clock::time_point started_;
  std::string timings_;
};

int runExport(const ExportArgs& a) {
  if (a.cloud.empty() && a.mesh.empty() && a.trajectory.empty()) {
    std::cerr << "thermomap-cli export: nothing to do; give --cloud, --mesh and/or --trajectory\n";
    return kUsage;
  }
  const auto cm = colormapFromName(a.colormap);
  if (!cm) {
    std::cerr << "thermomap-cli export: unknown colormap '" << a.colormap << "' (balance, iron, grey, turbo)\n";
    return kUsage;
  }
  // Check the extensions before the long work.
  auto checkExt = [](const std::string& path, std::initializer_list<const char*> ok, const char* what) {
    if (path.empty()) return true;
    const std::string ext = fileExtension(path);
    for (const char* e : ok)
      if (ext == e) return true;
    std::cerr << "thermomap-cli export: " << path << ": unknown " << what << " format '." << ext << "'\n";
    return false;
  };
  if (!checkExt(a.cloud, {"ply", "pcd", "las", "csv"}, "cloud") || !checkExt(a.mesh, {"ply", "obj", "glb"}, "mesh") ||
      !checkExt(a.trajectory, {"tum", "txt", "kitti"}, "trajectory"))
    return kUsage;
  MeshParams mesh_params;
  if (const auto m = meshMethodFromName(a.mesh_method)) {
    mesh_params.method = *m;
  } else {
    std::cerr << "thermomap-cli export: unknown mesh method '" << a.mesh_method << "' (greedy, poisson)\n";
    return kUsage;
  }

  const auto t0 = std::chrono::steady_clock::now();
  const MapStore store = MapStore::open(MapStore::pathIn(a.result_dir));
  ProgressBar bar(!a.quiet);

  if (!a.trajectory.empty()) {
    std::vector<TimedPose> poses = store.trajectory();
    if (poses.empty()) poses = store.keyframePoses();
    exportTrajectory(a.trajectory, poses);
    if (!a.quiet) std::cout << "trajectory: " << poses.size() << " poses -> " << a.trajectory << "\n";
  }
  if (a.cloud.empty() && a.mesh.empty()) return kOk;

  MapParams params;
  if (a.voxel_m > 0) params.voxel_m = a.voxel_m;
  else if (auto v = store.parameter("mapping.voxel_m")) params.voxel_m = std::stod(*v);
  params.threads = a.threads;
  if (a.min_views > 0) params.min_views = a.min_views;
  params.object.emissivity = a.emissivity;
  params.object.reflected_temp_k = a.reflected_c + kZeroCelsiusK;
  mesh_params.threads = a.threads;
  const MapBuilder builder = mapBuilderFromStore(store, params, bar.stage("reading keyframes"));
  if (builder.keyframeCount() == 0) throw InputError(store.path() + ": the map store holds no keyframes");

  ColorScale scale = ColorScale::fixed(*cm, kZeroCelsiusK + 0.0, kZeroCelsiusK + 30.0);
  if (a.range_c.size() == 2) scale = ColorScale::fixed(*cm, kZeroCelsiusK + a.range_c[0], kZeroCelsiusK + a.range_c[1]);

  // The fused map is computed once; the cloud and the mesh share it.
  if (!a.cloud.empty() || mesh_params.method == MeshMethod::GreedyProjection) {
    builder.fused(bar.stage("temperatures"));
    bar.finish();
  }
  if (!a.cloud.empty()) {
    const ThermoCloud cloud = builder.build();
    if (a.auto_range) scale = ColorScale::fromQuantiles(*cm, cloud.temp_k.data(), cloud.size(), 0.02, 0.98);
    writeCloud(a.cloud, cloud, scale, bar.stage("writing cloud"));
    bar.finish();
    std::size_t seen = 0;
    for (float t : cloud.temp_k) seen += std::isfinite(t);
    if (!a.quiet)
      std::cout << "cloud: " << cloud.size() << " points (" << seen << " with a temperature) -> " << a.cloud << "\n";
  }
  if (!a.mesh.empty()) {
    MeshReport rep;
    const ThermoMesh mesh = buildMesh(builder, mesh_params, bar.stage("meshing"), &rep);
    bar.finish();
    if (a.auto_range && a.cloud.empty())
      scale = ColorScale::fromQuantiles(*cm, mesh.temp_k.data(), mesh.temp_k.size(), 0.02, 0.98);
    bar.stage("writing mesh");
    writeMesh(a.mesh, mesh, scale);
    bar.finish();
    if (!a.quiet) {
      std::cout << "mesh (" << meshMethodName(rep.method) << "): " << mesh.vertexCount() << " vertices, "
                << mesh.triangleCount() << " triangles from " << rep.input_points << " of " << rep.map_points
                << " map points";
      if (rep.method == MeshMethod::GreedyProjection) std::cout << ", " << rep.unconnected_points << " left unconnected";
      std::cout << ", " << rep.trimmed_triangles + rep.unsupported_triangles << " triangles trimmed -> " << a.mesh
                << "\n";
    }
  }
  if (!a.quiet) {
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cout << "colour range " << scale.lo_k - kZeroCelsiusK << " to " << scale.hi_k - kZeroCelsiusK << " C ("
              << colormapName(scale.colormap) << "), " << s << " s (" << bar.timings() << ")\n";
  }
  return kOk;
}

const CommandRegistrar kRegisterExport(70, [](CLI::App& app) {
  auto args = std::make_shared<ExportArgs>();
  auto* cmd = app.add_subcommand("export", "Export the map of a run (RESULT_DIR/map.tmdb): cloud, mesh, trajectory");
  cmd->add_option("RESULT_DIR", args->result_dir, "Result folder written by `thermomap-cli run`")->required();
  cmd->add_option("--cloud", args->cloud, "Point cloud file: .ply, .pcd, .las or .csv");
  cmd->add_option("--mesh", args->mesh, "Mesh file: .ply, .obj (+ .mtl) or .glb");
  cmd->add_option("--trajectory", args->trajectory, "Trajectory file: .tum (or .txt) or .kitti");
  cmd->add_option("--colormap", args->colormap, "balance, iron, grey or turbo")->capture_default_str();
  cmd->add_option("--range", args->range_c, "Colour range LO HI in degrees Celsius (default 0 30)")->expected(2);
  cmd->add_flag("--auto-range", args->auto_range, "Colour range from the 2% and 98% quantiles of the map");
  cmd->add_option("--voxel", args->voxel_m, "Voxel filter size in metres (default 0.05)");
  cmd->add_option("--mesh-method", args->mesh_method, "greedy (greedy projection) or poisson")->capture_default_str();
  cmd->add_option("--min-views", args->min_views,
                  "Views a point needs for a temperature (default 2; 1 also colours points one view sees)");
  cmd->add_option("--emissivity", args->emissivity,
                  "Object emissivity applied to the camera's apparent temperatures (1 = none)")
      ->check(CLI::Range(0.05, 1.0))
      ->capture_default_str();
  cmd->add_option("--reflected-temp", args->reflected_c,
                  "Reflected apparent temperature in degrees Celsius, used with --emissivity")
      ->capture_default_str();
  cmd->add_option("--threads", args->threads, "Worker threads (0 = one per hardware thread)")->capture_default_str();
  cmd->add_flag("-q,--quiet", args->quiet, "No progress and no summary");
  cmd->callback([args] { guarded("export", [&] { return runExport(*args); }); });
});

}  // namespace
}  // namespace thermomap::cli

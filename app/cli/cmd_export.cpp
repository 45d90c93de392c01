// thermomap-cli export RESULT_DIR [--cloud FILE] [--mesh FILE] [--trajectory FILE] [--colormap NAME]
//                                 [--range LO HI] [--auto-range] [--voxel M] [--mesh-method M] [--no-texture]
//                                 [--mesh.NAME V | --set mesh.NAME=V] [--json]
// A .obj/.glb mesh is textured with the thermal atlas (FILE_atlas.png / embedded) and FILE_temperature.tif
// (float kelvin) is written beside it; a .ply mesh has vertex colours and a per-vertex temperature.
// Reads RESULT_DIR/map.tmdb (written by `run`), builds the thermographic map from its keyframes and writes
// the requested files; the format follows each file's extension.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "thermomap/engine/mesh_params.h"
#include "thermomap/mapping/colormap.h"
#include "thermomap/mapping/map_builder.h"
#include "thermomap/mapping/map_store.h"
#include "thermomap/mapping/mesher.h"
#include "thermomap/mapping/texture_atlas.h"
#include "thermomap/mapping/textured_writers.h"
#include "thermomap/mapping/writers.h"

namespace thermomap::cli {
namespace {

struct ExportArgs {
  std::string result_dir, cloud, mesh, trajectory;
  std::string colormap = "balance";
  std::vector<double> range_c;  // LO HI in degrees Celsius
  bool auto_range = false;
  double voxel_m = -1;
  std::string mesh_method;       // empty: the registry's mesh.method
  std::vector<std::string> sets;  // registry name=value
  bool no_texture = false;
  bool json = false;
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

int runExport(const ExportArgs& a, ParameterRegistry& reg) {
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
  // And the folders they go to: a missing or read-only folder is said now, not after minutes of meshing.
  auto checkDir = [](const std::string& path) {
    if (path.empty()) return true;
    std::error_code ec;
    const std::filesystem::path dir = std::filesystem::absolute(path, ec).parent_path();
    if (!std::filesystem::is_directory(dir, ec)) {
      std::cerr << "thermomap-cli export: " << path << ": the folder " << dir.string()
                << " does not exist (expected an existing folder for the output; create it first)\n";
      return false;
    }
    if (::access(dir.c_str(), W_OK) != 0) {
      std::cerr << "thermomap-cli export: " << path << ": the folder " << dir.string() << " cannot be written ("
                << std::strerror(errno) << ")\n";
      return false;
    }
    return true;
  };
  if (!checkDir(a.cloud) || !checkDir(a.mesh) || !checkDir(a.trajectory)) return kBadInput;
  if (!a.mesh_method.empty() && !meshMethodFromName(a.mesh_method)) {
    std::cerr << "thermomap-cli export: unknown mesh method '" << a.mesh_method << "' (tsdf, greedy, poisson)\n";
    return kUsage;
  }
  for (const auto& s : a.sets) reg.setAssignment(s, "--set");
  if (!a.mesh_method.empty()) reg.set("mesh.method", a.mesh_method, "--mesh-method");
  MeshParams mesh_params = meshParamsFrom(reg);
  AtlasParams atlas_params = atlasParamsFrom(reg);
  atlas_params.threads = a.threads;
  const bool textured = !a.mesh.empty() && !a.no_texture && fileExtension(a.mesh) != "ply";
  nlohmann::json report;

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
  mesh_params.tsdf.threads = a.threads;
  const MapBuilder builder = mapBuilderFromStore(store, params, bar.stage("reading keyframes"));
  if (builder.keyframeCount() == 0) throw InputError(store.path() + ": the map store holds no keyframes");

  ColorScale scale = ColorScale::fixed(*cm, kZeroCelsiusK + 0.0, kZeroCelsiusK + 30.0);
  if (a.range_c.size() == 2) scale = ColorScale::fixed(*cm, kZeroCelsiusK + a.range_c[0], kZeroCelsiusK + a.range_c[1]);
  // An 8-bit non-radiometric camera (KITTI): the values are intensities 0..255, coloured over their own range.
  const auto store_calib = store.calibration();
  const bool radiometric = !store_calib || store_calib->radiometric;
  if (!radiometric) {
    scale = ColorScale::fixed(*cm, 0.0, 255.0);
    report["temperature_features"] = "off: 8-bit non-radiometric camera (coloured by intensity; the kelvin outputs hold intensities)";
    if (!a.quiet && !a.json)
      std::cout << "temperature: off (8-bit non-radiometric camera): coloured by intensity 0..255, --range ignored\n";
  }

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
    ThermoMesh mesh = buildMesh(builder, mesh_params, bar.stage("meshing"), &rep);
    bar.finish();
    TexturedMesh tex;
    AtlasReport arep;
    if (textured) {
      tex = buildTextureAtlas(mesh, builder, atlas_params, bar.stage("texture atlas"), &arep);
      bar.finish();
    }
    if (a.auto_range && a.cloud.empty()) {
      if (textured) scale = ColorScale::fromQuantiles(*cm, tex.atlas_k.data(), tex.atlas_k.size(), 0.02, 0.98);
      else scale = ColorScale::fromQuantiles(*cm, mesh.temp_k.data(), mesh.temp_k.size(), 0.02, 0.98);
    }
    bar.stage("writing mesh");
    if (textured) writeTexturedMesh(a.mesh, tex, scale);
    else writeMesh(a.mesh, mesh, scale);
    bar.finish();
    report["mesh"] = {{"method", meshMethodName(rep.method)}, {"file", a.mesh}, {"vertices", mesh.vertexCount()},
                      {"triangles", mesh.triangleCount()}, {"reconstruction_s", rep.reconstruction_s},
                      {"total_s", rep.total_s}};
    if (rep.method == MeshMethod::Tsdf)
      report["mesh"]["tsdf"] = {{"keyframes", rep.tsdf.keyframes}, {"points", rep.tsdf.points},
                                {"blocks", rep.tsdf.blocks}, {"observed_voxels", rep.tsdf.observed_voxels},
                                {"carved_voxel_updates", rep.tsdf.carved_voxel_updates},
                                {"triangles_marching_cubes", rep.tsdf.triangles_marching},
                                {"triangles_small_pieces", rep.tsdf.triangles_small_pieces},
                                {"volume_bytes", rep.tsdf.volume_bytes}, {"integrate_s", rep.tsdf.integrate_s},
                                {"extract_s", rep.tsdf.extract_s}, {"decimated", rep.tsdf.decimated},
                                {"decimate_s", rep.tsdf.decimate_s}, {"geometry_s", rep.tsdf.geometry_s},
                                {"sweeps_s", rep.tsdf.sweeps_s}, {"carve_s", rep.tsdf.carve_s},
                                {"fill_s", rep.tsdf.fill_s}, {"fill_runs", rep.tsdf.fill_runs},
                                {"fill_runs_crossed", rep.tsdf.fill_runs_crossed},
                                {"filled_voxels", rep.tsdf.filled_voxels}};
    if (textured)
      report["atlas"] = {{"width", tex.width}, {"height", tex.height}, {"texel_m", arep.texel_m},
                         {"faces", arep.faces}, {"textured_faces", arep.textured_faces}, {"charts", arep.charts},
                         {"views_used", arep.views_used}, {"textured_area_m2", arep.textured_area_m2},
                         {"total_area_m2", arep.total_area_m2},
                         {"textured_fraction", arep.total_area_m2 > 0 ? arep.textured_area_m2 / arep.total_area_m2 : 0.0},
                         {"fill", arep.fill},
                         {"seam_rms_before_k", arep.seam_rms_before_k}, {"seam_rms_after_k", arep.seam_rms_after_k},
                         {"visibility_s", arep.visibility_s}, {"layout_s", arep.layout_s}, {"sample_s", arep.sample_s},
                         {"temperature_atlas", temperatureAtlasPath(a.mesh)}};
    if (!a.quiet && !a.json) {
      std::cout << "mesh (" << meshMethodName(rep.method) << "): " << mesh.vertexCount() << " vertices, "
                << mesh.triangleCount() << " triangles";
      if (rep.method == MeshMethod::Tsdf)
        std::cout << " from " << rep.tsdf.points << " sweep points of " << rep.tsdf.keyframes << " keyframes ("
                  << rep.tsdf.triangles_marching << " triangles before decimation)";
      else
        std::cout << " from " << rep.input_points << " of " << rep.map_points << " map points";
      if (rep.method == MeshMethod::GreedyProjection) std::cout << ", " << rep.unconnected_points << " left unconnected";
      if (rep.method != MeshMethod::Tsdf)
        std::cout << ", " << rep.trimmed_triangles + rep.unsupported_triangles << " triangles trimmed";
      std::cout << " -> " << a.mesh << "\n";
      if (textured)
        std::cout << "texture atlas: " << tex.width << "x" << tex.height << " texels (" << arep.texel_m * 100
                  << " cm up to " << atlas_params.texel_range_m << " m), " << arep.charts << " charts from "
                  << arep.views_used << " views, " << arep.textured_faces << " of " << arep.faces
                  << " faces textured (" << int(std::lround(100 * arep.textured_area_m2 / std::max(1e-9, arep.total_area_m2)))
                  << "% of the area; the rest has no camera view) -> " << temperatureAtlasPath(a.mesh) << " (kelvin)\n";
    }
  }
  const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (a.json) {
    report["total_s"] = total_s;
    report["timings"] = bar.timings();
    std::cout << report.dump(2) << "\n";
  } else if (!a.quiet) {
    const double s = total_s;
    if (!radiometric)
      std::cout << "colour range " << scale.lo_k << " to " << scale.hi_k << " (intensity, "
                << colormapName(scale.colormap) << "), " << s << " s (" << bar.timings() << ")\n";
    else
      std::cout << "colour range " << scale.lo_k - kZeroCelsiusK << " to " << scale.hi_k - kZeroCelsiusK << " C ("
                << colormapName(scale.colormap) << "), " << s << " s (" << bar.timings() << ")\n";
  }
  return kOk;
}

const CommandRegistrar kRegisterExport(70, [](CLI::App& app) {
  auto args = std::make_shared<ExportArgs>();
  auto registry = std::make_shared<ParameterRegistry>();
  declareMeshParameters(*registry);
  auto* cmd = app.add_subcommand("export", "Export the map of a run (RESULT_DIR/map.tmdb): cloud, mesh, trajectory");
  cmd->add_option("RESULT_DIR", args->result_dir, "Result folder written by `thermomap-cli run`")->required();
  cmd->add_option("--cloud", args->cloud, "Point cloud file: .ply, .pcd, .las or .csv");
  cmd->add_option("--mesh", args->mesh, "Mesh file: .ply, .obj (+ .mtl) or .glb");
  cmd->add_option("--trajectory", args->trajectory, "Trajectory file: .tum (or .txt) or .kitti");
  cmd->add_option("--colormap", args->colormap, "balance, iron, grey or turbo")->capture_default_str();
  cmd->add_option("--range", args->range_c, "Colour range LO HI in degrees Celsius (default 0 30)")->expected(2);
  cmd->add_flag("--auto-range", args->auto_range, "Colour range from the 2% and 98% quantiles of the map");
  cmd->add_option("--voxel", args->voxel_m, "Voxel filter size in metres (default 0.05)");
  cmd->add_option("--mesh-method", args->mesh_method,
                  "tsdf (volumetric), greedy (greedy projection) or poisson (default: mesh.method, " +
                      registry->text("mesh.method") + ")");
  cmd->add_flag("--no-texture", args->no_texture,
                "OBJ/GLB with vertex colours instead of the thermal texture atlas");
  cmd->add_option("--set", args->sets, "mesh/texture parameter: name=value (repeatable; see --mesh.* options)");
  cmd->add_flag("--json", args->json, "print a JSON report (mesh, atlas, timings) instead of the summary");
  // One option per registered mesh parameter, e.g. --mesh.tsdf_voxel_m 0.04 (validated by the registry).
  for (const auto& spec : registry->specs()) {
    if (spec.name == "mesh.method") continue;
    cmd->add_option_function<std::string>(
           "--" + spec.name, [args, name = spec.name](const std::string& v) { args->sets.push_back(name + "=" + v); },
           spec.description + " (default " + registry->text(spec.name) + ")")
        ->group("Mesh parameters");
  }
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
  cmd->callback([args, registry] { guarded("export", [&] { return runExport(*args, *registry); }); });
});

}  // namespace
}  // namespace thermomap::cli

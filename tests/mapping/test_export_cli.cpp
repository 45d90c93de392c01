// `thermomap-cli export` as a process: a store with keyframes of the pole-and-wall scene is exported to
// every format; files are read back (PCL, assimp) and exit codes checked for bad input and bad usage.
#include <gtest/gtest.h>

#include <assimp/Importer.hpp>
#include <assimp/scene.h>
#include <nlohmann/json.hpp>
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "thermomap/mapping/map_store.h"

using namespace thermomap;
namespace fs = std::filesystem;

namespace {

int run(const std::string& args) {
  const std::string cmd = std::string(THERMOMAP_EXPORT_CLI) + " export " + args + " > /dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// A small room seen from three keyframes: a wall 4 m ahead, uniform 295 K frames.
std::string makeResult() {
  const fs::path dir = fs::temp_directory_path() / ("tm_export_cli_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  RigCalibration calib;
  calib.camera.width = 160;
  calib.camera.height = 128;
  calib.camera.fx = calib.camera.fy = 150;
  calib.camera.cx = 79.5;
  calib.camera.cy = 63.5;
  calib.radiometry.kelvin_per_count = 0.04;
  std::vector<KeyframeData> kfs;
  std::vector<TimedPose> traj;
  for (int k = 0; k < 3; ++k) {
    KeyframeData kf;
    kf.id = k;
    kf.stamp_ns = 1'000'000'000LL + k * 200'000'000LL;
    kf.T_world_cam = SE3::fromXYZRPY(0.1 * k, 0, 0, 0, 0, 0);
    kf.frame.width = 160;
    kf.frame.height = 128;
    kf.frame.counts.assign(160 * 128, std::uint16_t(295.0 / 0.04));
    for (float x = -2.f; x <= 2.f; x += 0.02f)
      for (float y = -1.5f; y <= 1.5f; y += 0.04f) kf.points_cam.emplace_back(x - 0.1f * k, y, 4.f);
    traj.push_back({kf.stamp_ns, kf.T_world_cam});
    kfs.push_back(std::move(kf));
  }
  writeMapStore(dir.string(), "synthetic", calib, kfs, traj, {{"mapping.voxel_m", "0.05"}});
  const MapStore store = MapStore::open(MapStore::pathIn(dir.string()));
  EXPECT_EQ(store.keyframeCount(), 3u);
  std::size_t points = 0;
  for (const auto& ap : store.mapPoints()) points += ap.xyz_cam.size();
  EXPECT_GT(points, 1000u);  // the run hook stores the fused map points too
  return dir.string();
}

}  // namespace

TEST(ExportCli, WritesEveryFormatFromTheStore) {
  const std::string dir = makeResult();
  ASSERT_EQ(run(dir + " --cloud " + dir + "/c.ply --mesh " + dir + "/m.glb --trajectory " + dir +
                "/t.kitti --colormap iron --range 10 30"),
            0);
  ASSERT_EQ(run(dir + " -q --cloud " + dir + "/c.pcd --mesh " + dir + "/m.obj --trajectory " + dir + "/t.tum"), 0);
  ASSERT_EQ(run(dir + " -q --cloud " + dir + "/c.las --mesh " + dir + "/m.ply --voxel 0.1 --auto-range"), 0);
  ASSERT_EQ(run(dir + " -q --cloud " + dir + "/c.csv"), 0);

  pcl::PCLPointCloud2 ply, pcd;
  ASSERT_EQ(pcl::io::loadPLYFile(dir + "/c.ply", ply), 0);
  ASSERT_EQ(pcl::io::loadPCDFile(dir + "/c.pcd", pcd), 0);
  EXPECT_GT(ply.width * ply.height, 1000u);
  EXPECT_EQ(ply.width * ply.height, pcd.width * pcd.height);
  // Temperatures of a uniform 295 K scene come out as 295 K.
  for (const auto& f : ply.fields)
    if (f.name == "temperature") {
      float t;
      std::memcpy(&t, &ply.data[(ply.width / 2) * ply.point_step + f.offset], 4);
      EXPECT_NEAR(t, 295.0, 0.05);
    }
  Assimp::Importer importer;
  const aiScene* glb = importer.ReadFile(dir + "/m.glb", 0);
  ASSERT_TRUE(glb) << importer.GetErrorString();
  EXPECT_GT(glb->mMeshes[0]->mNumFaces, 100u);
  Assimp::Importer importer2;
  ASSERT_TRUE(importer2.ReadFile(dir + "/m.obj", 0)) << importer2.GetErrorString();
  std::ifstream kitti(dir + "/t.kitti");
  std::string line;
  int lines = 0;
  while (std::getline(kitti, line)) ++lines;
  EXPECT_EQ(lines, 3);
  EXPECT_TRUE(fs::exists(dir + "/c.las"));
  EXPECT_TRUE(fs::exists(dir + "/c.csv"));
}

// -q means silent: nothing on stdout or stderr, not even PCL's warnings; --mesh-method picks Poisson.
TEST(ExportCli, QuietIsSilentAndPoissonIsSelectable) {
  const std::string dir = makeResult();
  const std::string out = dir + "/out.txt";
  const std::string cmd = std::string(THERMOMAP_EXPORT_CLI) + " export " + dir + " -q --mesh " + dir +
                          "/p.ply --mesh-method poisson --cloud " + dir + "/q.ply > " + out + " 2>&1";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  std::ifstream in(out);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, "");
  pcl::PolygonMesh mesh;
  ASSERT_EQ(pcl::io::loadPLYFile(dir + "/p.ply", mesh), 0);
  EXPECT_GT(mesh.polygons.size(), 100u);
  EXPECT_EQ(run(dir + " --mesh " + dir + "/m.ply --mesh-method marching"), 2);  // unknown method: usage
}

// The TSDF mesh as a textured OBJ (+ atlas PNG + float TIFF) from the store; a voxel of 0 is refused by the
// parameter registry with a message naming the parameter.
TEST(ExportCli, TsdfTexturedObjAndBadVoxelSize) {
  const std::string dir = makeResult();
  ASSERT_EQ(run(dir + " -q --mesh " + dir + "/t.obj --mesh-method tsdf"), 0);
  EXPECT_TRUE(fs::exists(dir + "/t.mtl"));
  EXPECT_TRUE(fs::exists(dir + "/t_atlas.png"));
  EXPECT_TRUE(fs::exists(dir + "/t_temperature.tif"));
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(dir + "/t.obj", 0);
  ASSERT_TRUE(scene) << importer.GetErrorString();
  EXPECT_GT(scene->mMeshes[0]->mNumFaces, 10u);
  EXPECT_TRUE(scene->mMeshes[0]->HasTextureCoords(0));

  // Without --mesh-method the mesh is the TSDF's (the default); --json reports the stage timings and how much
  // of the mesh's area a camera view textures.
  const std::string js = dir + "/report.json";
  ASSERT_EQ(std::system((std::string(THERMOMAP_EXPORT_CLI) + " export " + dir + " --json --mesh " + dir + "/d.obj > " + js).c_str()), 0);
  std::ifstream jin(js);
  const nlohmann::json report = nlohmann::json::parse(jin);
  EXPECT_EQ(report["mesh"]["method"], "tsdf");
  for (const char* k : {"geometry_s", "sweeps_s", "carve_s", "extract_s", "decimate_s"})
    EXPECT_GE(report["mesh"]["tsdf"][k].get<double>(), 0.0) << k;
  const double fraction = report["atlas"]["textured_fraction"].get<double>();
  EXPECT_GT(fraction, 0.0);
  EXPECT_LE(fraction, 1.0);
  EXPECT_NEAR(fraction, report["atlas"]["textured_area_m2"].get<double>() / report["atlas"]["total_area_m2"].get<double>(), 1e-9);

  const std::string out = dir + "/voxel0.txt";
  const std::string cmd = std::string(THERMOMAP_EXPORT_CLI) + " export " + dir + " --mesh " + dir +
                          "/v.ply --mesh-method tsdf --mesh.tsdf_voxel_m 0 > " + out + " 2>&1";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_NE(WEXITSTATUS(status), 0);
  std::ifstream in(out);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("mesh.tsdf_voxel_m"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(dir + "/v.ply"));
}

// --min-views 1 also colours the points a single view sees: never fewer points with a temperature.
TEST(ExportCli, MinViewsOneKeepsSingleViewPoints) {
  const std::string dir = makeResult();
  ASSERT_EQ(run(dir + " -q --cloud " + dir + "/two.ply"), 0);
  ASSERT_EQ(run(dir + " -q --min-views 1 --cloud " + dir + "/one.ply"), 0);
  auto withTemperature = [](const std::string& path) {
    pcl::PCLPointCloud2 c;
    EXPECT_EQ(pcl::io::loadPLYFile(path, c), 0);
    std::size_t n = 0;
    for (const auto& f : c.fields)
      if (f.name == "temperature")
        for (std::size_t i = 0; i < std::size_t(c.width) * c.height; ++i) {
          float t;
          std::memcpy(&t, &c.data[i * c.point_step + f.offset], 4);
          n += std::isfinite(t);
        }
    return n;
  };
  const std::size_t two = withTemperature(dir + "/two.ply"), one = withTemperature(dir + "/one.ply");
  EXPECT_GT(two, 1000u);
  EXPECT_GE(one, two);
}

// Object parameters: a uniform 295 K apparent wall with emissivity 0.9 and a 275 K reflection is warmer than it
// reads, by the radiance balance; the default (emissivity 1) exports the apparent temperature.
TEST(ExportCli, EmissivityAndReflectedTemperatureCorrectTheMap) {
  const std::string dir = makeResult();
  ASSERT_EQ(run(dir + " -q --cloud " + dir + "/app.ply"), 0);
  ASSERT_EQ(run(dir + " -q --emissivity 0.9 --reflected-temp 1.85 --cloud " + dir + "/obj.ply"), 0);
  EXPECT_EQ(run(dir + " -q --emissivity 0 --cloud " + dir + "/bad.ply"), 2);  // out of range: usage
  auto medianTemperature = [](const std::string& path) {
    pcl::PCLPointCloud2 c;
    EXPECT_EQ(pcl::io::loadPLYFile(path, c), 0);
    std::vector<float> v;
    for (const auto& f : c.fields)
      if (f.name == "temperature")
        for (std::size_t i = 0; i < std::size_t(c.width) * c.height; ++i) {
          float t;
          std::memcpy(&t, &c.data[i * c.point_step + f.offset], 4);
          if (std::isfinite(t)) v.push_back(t);
        }
    EXPECT_GT(v.size(), 1000u);
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
    return v.empty() ? 0.f : v[v.size() / 2];
  };
  ObjectParameters op;
  op.emissivity = 0.9;
  op.reflected_temp_k = 275.0;
  EXPECT_NEAR(medianTemperature(dir + "/app.ply"), 295.0, 0.05);
  EXPECT_NEAR(medianTemperature(dir + "/obj.ply"), op.objectKelvin(295.0), 0.05);
  EXPECT_GT(op.objectKelvin(295.0), 296.5);  // linear mixing would say 297.2
}

TEST(ExportCli, ExitCodes) {
  const std::string dir = makeResult();
  EXPECT_EQ(run(dir + "/nowhere --cloud /tmp/x.ply"), 3);            // no map.tmdb: bad input
  EXPECT_EQ(run(dir), 2);                                            // nothing to export: usage
  EXPECT_EQ(run(dir + " --cloud " + dir + "/c.xyz"), 2);             // unknown format
  EXPECT_EQ(run(dir + " --cloud " + dir + "/c.ply --colormap jet"), 2);
  std::ofstream(dir + "/bad/map.tmdb");
  fs::create_directories(dir + "/bad");
  std::ofstream(dir + "/bad/map.tmdb") << "not a store";
  EXPECT_EQ(run(dir + "/bad --cloud " + dir + "/c.ply"), 3);
  // A missing output folder is named before any work is done, and nothing is created.
  const std::string log = dir + "/nodir.log";
  const int status = std::system((std::string(THERMOMAP_EXPORT_CLI) + " export " + dir + " --mesh " + dir +
                                  "/no/such/m.obj > " + log + " 2>&1").c_str());
  EXPECT_EQ(WIFEXITED(status) ? WEXITSTATUS(status) : -1, 3);
  std::ifstream in(log);
  const std::string msg((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(msg.find("the folder " + dir + "/no/such does not exist"), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(dir + "/no"));
}

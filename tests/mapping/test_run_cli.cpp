// `thermomap-cli run` writes the map store and `export` opens it straight after, as processes on a short
// simulated session (real PNG frames + VLP-16 pcap): simulate -> run -> map.tmdb (one keyframe per report
// keyframe, each with the whole LiDAR sweep, fused map points, the trajectory) -> export PLY -> read back (PCL).
#include <gtest/gtest.h>

#include <pcl/PCLPointCloud2.h>
#include <pcl/io/ply_io.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <nlohmann/json.hpp>

#include "thermomap/mapping/map_store.h"

#include "../cli_util.h"

using namespace thermomap;
namespace fs = std::filesystem;

namespace {

using thermomap::testutil::cli;
using thermomap::testutil::slurp;

}  // namespace

TEST(RunCli, RunWritesTheMapStoreThatExportOpens) {
  const fs::path dir = fs::temp_directory_path() / ("tm_run_cli_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path session = dir / "session", result = dir / "result", log = dir / "log.txt";

  ASSERT_EQ(cli("simulate --scene building-corridor --fast --duration 4 --quiet --out " + session.string(), log), 0)
      << slurp(log);
  ASSERT_EQ(cli("run " + session.string() + " --out " + result.string() + " --quiet", log), 0) << slurp(log);

  const auto report = nlohmann::json::parse(slurp(result / "report.json"));
  const std::size_t keyframes = report.at("keyframes").get<std::size_t>();
  const std::size_t frames = report.at("frames").get<std::size_t>();
  ASSERT_GE(keyframes, 3u);
  EXPECT_EQ(report.at("map_keyframes").get<std::size_t>(), keyframes);
  EXPECT_GT(report.at("map_points").get<std::size_t>(), 1000u);

  {
    // The per-frame log: one row per frame, agreeing with the report's counts.
    std::ifstream csv(result / "tracking.csv");
    ASSERT_TRUE(csv.good());
    std::string header, line;
    std::getline(csv, header);
    std::vector<std::string> cols;
    {
      std::stringstream hs(header);
      for (std::string c; std::getline(hs, c, ',');) cols.push_back(c);
    }
    auto col = [&](const std::string& name) {
      const auto it = std::find(cols.begin(), cols.end(), name);
      return it == cols.end() ? -1 : int(it - cols.begin());
    };
    const int c_index = col("index"), c_status = col("status"), c_new = col("new_keyframe"),
              c_lidar_only = col("lidar_only"), c_ms = col("tracking_ms");
    ASSERT_TRUE(c_index >= 0 && c_status >= 0 && c_new >= 0 && c_lidar_only >= 0 && c_ms >= 0) << header;
    std::size_t rows = 0, lost = 0, frozen = 0, new_kf = 0, lidar_only = 0;
    long long last_index = -1;
    while (std::getline(csv, line)) {
      std::vector<std::string> f;
      std::stringstream ls(line);
      for (std::string c; std::getline(ls, c, ',');) f.push_back(c);
      ASSERT_EQ(f.size(), cols.size()) << line;
      ++rows;
      const long long index = std::stoll(f[std::size_t(c_index)]);
      EXPECT_GT(index, last_index) << line;
      last_index = index;
      lost += f[std::size_t(c_status)] == "lost";
      frozen += f[std::size_t(c_status)] == "frozen";
      new_kf += f[std::size_t(c_new)] != "-1";
      lidar_only += f[std::size_t(c_lidar_only)] == "1";
      EXPECT_GE(std::stod(f[std::size_t(c_ms)]), 0.0) << line;
    }
    EXPECT_EQ(rows, frames);
    EXPECT_EQ(lost, report.at("lost_frames").get<std::size_t>());
    EXPECT_EQ(frozen, report.at("skipped_frozen_frames").get<std::size_t>());
    EXPECT_EQ(new_kf, keyframes);
    EXPECT_EQ(lidar_only, report.at("lidar_only_frames").get<std::size_t>());
  }

  {
    const MapStore store = MapStore::open(MapStore::pathIn(result.string()));
    EXPECT_EQ(store.keyframeCount(), keyframes);
    EXPECT_EQ(store.trajectory().size(), frames);
    EXPECT_TRUE(store.calibration().has_value());
    EXPECT_EQ(store.session(), session.string());
    EXPECT_TRUE(store.parameter("mapping.voxel_m").has_value());
    EXPECT_TRUE(store.parameter("tracking.window_size").has_value());
    // The map is made of the whole deskewed sweep, not the ~1200 points tracking samples.
    const std::vector<std::int64_t> ids = store.keyframeIds();
    ASSERT_FALSE(ids.empty());
    const KeyframeData first = store.readKeyframe(ids.front());
    EXPECT_GT(first.points_cam.size(), 3000u);
    EXPECT_EQ(first.frame.width, 320);
    EXPECT_EQ(first.frame.height, 256);
    std::size_t with_points = 0;
    for (auto id : ids) with_points += store.readKeyframe(id, false).points_cam.size() > 3000 ? 1 : 0;
    EXPECT_EQ(with_points, ids.size());
    std::size_t map_points = 0;
    for (const auto& ap : store.mapPoints()) map_points += ap.xyz_cam.size();
    EXPECT_EQ(map_points, report.at("map_points").get<std::size_t>());
    // Stored keyframe poses are the run's keyframes.tum.
    std::ifstream tum(result / "keyframes.tum");
    double stamp, tx, ty, tz, qx, qy, qz, qw;
    std::size_t i = 0;
    const auto poses = store.keyframePoses();
    for (std::string line; std::getline(tum, line);) {
      if (line.empty() || line[0] == '#') continue;  // TUM files may carry comment lines
      std::istringstream fields(line);
      ASSERT_TRUE(fields >> stamp >> tx >> ty >> tz >> qx >> qy >> qz >> qw) << line;
      ASSERT_LT(i, poses.size());
      EXPECT_NEAR(poses[i].T_world_cam.translation().x(), tx, 1e-6);
      EXPECT_NEAR(poses[i].T_world_cam.translation().z(), tz, 1e-6);
      ++i;
    }
    EXPECT_EQ(i, keyframes);
  }

  const fs::path ply = dir / "x.ply";
  ASSERT_EQ(cli("export " + result.string() + " -q --cloud " + ply.string(), log), 0) << slurp(log);
  pcl::PCLPointCloud2 cloud;
  ASSERT_EQ(pcl::io::loadPLYFile(ply.string(), cloud), 0);
  const std::size_t n = std::size_t(cloud.width) * cloud.height;
  EXPECT_GT(n, 1000u);
  const auto field = std::find_if(cloud.fields.begin(), cloud.fields.end(),
                                  [](const pcl::PCLPointField& f) { return f.name == "temperature"; });
  ASSERT_NE(field, cloud.fields.end());
  ASSERT_EQ(field->datatype, pcl::PCLPointField::FLOAT32);
  std::vector<float> temps;
  for (std::size_t k = 0; k < n; ++k) {
    float t;
    std::memcpy(&t, &cloud.data[k * cloud.point_step + field->offset], sizeof t);
    if (std::isfinite(t)) temps.push_back(t);
  }
  // The corridor's surfaces are near room temperature; NaN marks points no view saw.
  ASSERT_GT(temps.size(), 100u);
  std::sort(temps.begin(), temps.end());
  EXPECT_GT(temps[temps.size() / 100], 250.f);
  EXPECT_LT(temps[temps.size() * 99 / 100], 340.f);
  EXPECT_GT(temps[temps.size() / 2], 275.f);
  EXPECT_LT(temps[temps.size() / 2], 315.f);
  fs::remove_all(dir);
}

// thermomap-cli simulate --format kitti, then run on the folder: the report names the source, what it lacks
// (no per-point time, no radiometry) and the source's parameter defaults, which --set overrides; a broken
// folder fails with the missing file named and a non-zero exit code.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "../cli_util.h"

namespace fs = std::filesystem;
using thermomap::testutil::cli;
using thermomap::testutil::slurp;

namespace {
const fs::path& folder() {
  static const fs::path d = [] {
    const fs::path p = fs::temp_directory_path() / "tm_cli_kitti";
    fs::remove_all(p);
    EXPECT_EQ(cli("simulate --scene campus-loop --format kitti --fast --duration 1 --quiet --out " + p.string(),
                  fs::temp_directory_path() / "tm_cli_kitti_sim.log"),
              0);
    return p;
  }();
  return d;
}
}  // namespace

TEST(CliKitti, RunReportsTheSourceWhatItLacksAndItsDefaults) {
  ASSERT_TRUE(fs::exists(folder() / "sequences" / "00" / "calib.txt"));
  ASSERT_TRUE(fs::exists(folder() / "poses" / "00.txt"));
  const fs::path out = fs::temp_directory_path() / "tm_cli_kitti_run";
  fs::remove_all(out);
  ASSERT_EQ(cli("run " + folder().string() + " --out " + out.string() + " --no-loop --quiet", out.string() + ".log"), 0)
      << slurp(out.string() + ".log");
  const auto rep = nlohmann::json::parse(slurp(out / "report.json"));
  EXPECT_NE(rep["source"].get<std::string>().find("KITTI odometry"), std::string::npos);
  EXPECT_EQ(rep["frames"].get<int>(), 10);
  EXPECT_EQ(rep["lost_frames"].get<int>(), 0);
  EXPECT_FALSE(rep["radiometric_camera"].get<bool>());
  EXPECT_EQ(rep["map_points_with_temperature"].get<int>(), 0);
  EXPECT_GT(rep["map_points_with_intensity"].get<int>(), 0);
  EXPECT_NE(rep["temperature_features"].get<std::string>().find("off"), std::string::npos);
  std::string notes;
  for (const auto& n : rep["source_notes"]) notes += n.get<std::string>() + "\n";
  EXPECT_NE(notes.find("not deskewed"), std::string::npos) << notes;
  EXPECT_EQ(rep["source_parameter_defaults"]["tracking.joint"], "true");
  EXPECT_TRUE(rep.contains("ate_percent"));  // poses/00.txt is the ground truth

  // What the user sets wins, even the parameter's own default value.
  fs::remove_all(out);
  ASSERT_EQ(cli("run " + folder().string() + " --out " + out.string() + " --no-loop --quiet --set tracking.joint=false",
                out.string() + ".log"),
            0);
  const auto rep2 = nlohmann::json::parse(slurp(out / "report.json"));
  EXPECT_FALSE(rep2["source_parameter_defaults"].contains("tracking.joint"));
  EXPECT_TRUE(rep2["source_parameter_defaults"].contains("tracking.joint_photometric_weight"));
  fs::remove_all(out);
}

TEST(CliKitti, MissingCalibFailsNamingTheFile) {
  const fs::path d = fs::temp_directory_path() / "tm_cli_kitti_nocalib";
  fs::remove_all(d);
  fs::copy(folder(), d, fs::copy_options::recursive);
  fs::remove(d / "sequences" / "00" / "calib.txt");
  const fs::path log = d.string() + ".log";
  EXPECT_NE(cli("run " + d.string() + " --out " + d.string() + "_run --no-loop --quiet", log), 0);
  EXPECT_NE(slurp(log).find((d / "sequences" / "00" / "calib.txt").string() + ": missing"), std::string::npos)
      << slurp(log);
  fs::remove_all(d);
}

TEST(CliKitti, InfoDescribesTheFolder) {
  const fs::path log = fs::temp_directory_path() / "tm_cli_kitti_info.json";
  ASSERT_EQ(cli("info --json " + folder().string(), log), 0) << slurp(log);
  const auto j = nlohmann::json::parse(slurp(log));
  EXPECT_EQ(j["kind"], "kitti");
  EXPECT_EQ(j["layout"], "odometry");
  EXPECT_EQ(j["thermal_frames"].get<int>(), 10);
  EXPECT_EQ(j["width"].get<int>(), 613);
  EXPECT_GT(j["points"].get<long long>(), 10 * 50000LL);
  EXPECT_TRUE(j["ground_truth"].get<bool>());
}

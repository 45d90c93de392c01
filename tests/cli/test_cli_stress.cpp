// The stress scenes of issue 19 through the whole pipeline: `thermomap-cli simulate --fast` then `run`, each a
// short stretch (the full-length figures are in docs/simulator.md). What is asserted is that the pipeline goes
// through and scores itself against the scene's ground truth, not how well it tracks: the scenes exist to show
// where tracking fails.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "../cli_util.h"

namespace fs = std::filesystem;
using thermomap::testutil::cli;
using thermomap::testutil::slurp;

namespace {

nlohmann::json simulateAndRun(const std::string& scene, double duration_s, const std::string& extra = "") {
  const fs::path dir = fs::temp_directory_path() / ("tm_cli_stress_" + scene);
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path session = dir / "session", result = dir / "result", log = dir / "log.txt";
  EXPECT_EQ(cli("simulate --scene " + scene + " --fast --duration " + std::to_string(duration_s) + " --quiet --out " +
                    session.string() + " " + extra,
                log),
            0)
      << slurp(log);
  EXPECT_EQ(cli("run " + session.string() + " --out " + result.string() + " --no-loop --quiet", log), 0) << slurp(log);
  auto rep = nlohmann::json::parse(slurp(result / "report.json"));
  fs::remove_all(dir);
  return rep;
}

}  // namespace

TEST(CliStress, TunnelLongRunsThroughThePipeline) {
  const auto rep = simulateAndRun("tunnel-long", 2.0);
  EXPECT_EQ(rep["frames"].get<int>(), 60);
  ASSERT_TRUE(rep.contains("ate_percent")) << rep.dump();
  EXPECT_GT(rep["ate_percent"].get<double>(), 0.0);
}

TEST(CliStress, TunnelBlackoutRunsThroughThePipeline) {
  const auto rep = simulateAndRun("tunnel-blackout", 2.0);
  EXPECT_EQ(rep["frames"].get<int>(), 60);
  ASSERT_TRUE(rep.contains("ate_percent")) << rep.dump();
}

TEST(CliStress, BuildingStairsRunsThroughThePipeline) {
  const auto rep = simulateAndRun("building-stairs", 2.0);
  EXPECT_EQ(rep["frames"].get<int>(), 60);
  ASSERT_TRUE(rep.contains("ate_percent")) << rep.dump();
}

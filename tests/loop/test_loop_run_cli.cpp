// `thermomap-cli run` closes loops unless --no-loop, as processes: simulate a short --fast campus walk twice
// round a 8 x 8 m square at the cross street (one lap ~21.6 s, so the second lap revisits the first more than
// the 20 s the query excludes), run it with and without --no-loop, check report.json's loop keys, loops.csv
// and that the loop-corrected trajectory is the one written.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "../cli_util.h"

namespace fs = std::filesystem;

namespace {

using thermomap::testutil::cli;
using thermomap::testutil::slurp;

std::size_t lines(const fs::path& p) {
  std::ifstream in(p);
  std::size_t n = 0;
  for (std::string l; std::getline(in, l);) n += !l.empty() && l[0] != '#';
  return n;
}

class LoopRunCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("tm_loop_run_cli_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::ofstream(dir_ / "square.yaml") << "trajectory:\n"
                                           "  style: handheld\n"
                                           "  waypoints: [[96, -4, 1.55], [104, -4, 1.55], [104, 4, 1.55], [96, 4, 1.55]]\n"
                                           "  closed: true\n"
                                           "  corner_radius_m: 1.0\n"
                                           "  speed_mps: 1.4\n"
                                           "  jitter_rot_deg: 0.5\n";
    const fs::path log = dir_ / "simulate.log";
    sim_rc_ = cli("simulate --scene campus-loop --fast --seed 3 --duration 27 --quiet --config " +
                      (dir_ / "square.yaml").string() + " --out " + (dir_ / "session").string(),
                  log);
    sim_log_ = slurp(log);
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  static fs::path dir_;
  static int sim_rc_;
  static std::string sim_log_;
};
fs::path LoopRunCli::dir_;
int LoopRunCli::sim_rc_ = -1;
std::string LoopRunCli::sim_log_;

TEST_F(LoopRunCli, RunClosesLoopsAndNoLoopDoesNot) {
  ASSERT_EQ(sim_rc_, 0) << sim_log_;
  const fs::path with = dir_ / "with", without = dir_ / "without", log = dir_ / "run.log";
  ASSERT_EQ(cli("run " + (dir_ / "session").string() + " --out " + with.string() + " --quiet", log), 0) << slurp(log);
  ASSERT_EQ(cli("run " + (dir_ / "session").string() + " --out " + without.string() + " --quiet --no-loop", log), 0)
      << slurp(log);

  const auto rep = nlohmann::json::parse(slurp(with / "report.json"));
  const auto rep0 = nlohmann::json::parse(slurp(without / "report.json"));
  for (const char* key : {"loops_detected", "loops_accepted", "loops_rejected", "loop_ms_median"}) {
    EXPECT_TRUE(rep.contains(key)) << key;
    EXPECT_TRUE(rep0.contains(key)) << key;
  }
  EXPECT_TRUE(rep.at("loop_closure").get<bool>());
  EXPECT_FALSE(rep0.at("loop_closure").get<bool>());
  const double accepted = rep.at("loops_accepted").get<double>();
  EXPECT_GE(accepted, 1.0) << rep.dump(2);
  EXPECT_EQ(rep.at("loops_detected").get<double>(),
            accepted + rep.at("loops_rejected").get<double>());
  EXPECT_GT(rep.at("loop_ms_median").get<double>(), 0.0);
  {
    // The rejections by reason add up to the rejections; none without loop closing.
    double by_reason = 0;
    for (const auto& [reason, n] : rep.at("loops_rejected_by_reason").items()) {
      EXPECT_FALSE(reason.empty());
      by_reason += n.get<double>();
    }
    EXPECT_EQ(by_reason, rep.at("loops_rejected").get<double>()) << rep.at("loops_rejected_by_reason").dump();
    EXPECT_TRUE(rep0.at("loops_rejected_by_reason").empty());
  }
  EXPECT_EQ(rep0.at("loops_accepted").get<double>(), 0.0);
  EXPECT_EQ(rep0.at("loops_detected").get<double>(), 0.0);

  // loops.csv: a header and one line per accepted loop; not written with --no-loop.
  ASSERT_TRUE(fs::exists(with / "loops.csv"));
  EXPECT_FALSE(fs::exists(without / "loops.csv"));
  const std::string csv = slurp(with / "loops.csv");
  EXPECT_EQ(csv.rfind("current_kf,candidate_kf,current_stamp_s,candidate_stamp_s,tx,ty,tz,qx,qy,qz,qw,cross_error,", 0),
            0u);
  EXPECT_EQ(lines(with / "loops.csv"), std::size_t(accepted) + 1);

  // Every frame and keyframe written, and the store has them all.
  EXPECT_EQ(lines(with / "trajectory.tum"), rep.at("frames").get<std::size_t>());
  EXPECT_EQ(lines(with / "keyframes.tum"), rep.at("keyframes").get<std::size_t>());
  EXPECT_EQ(rep.at("map_keyframes").get<std::size_t>(), rep.at("keyframes").get<std::size_t>());
  EXPECT_NE(slurp(with / "keyframes.tum"), slurp(without / "keyframes.tum"));
  EXPECT_TRUE(rep.contains("ate_percent"));
  std::cout << "[loop cli] accepted " << accepted << " of " << rep.at("loops_detected").get<double>()
            << ", ATE " << rep.at("ate_percent").get<double>() << " % with loops, "
            << rep0.at("ate_percent").get<double>() << " % without\n";
}

TEST_F(LoopRunCli, MissingVocabularyIsAnInputError) {
  ASSERT_EQ(sim_rc_, 0) << sim_log_;
  const fs::path log = dir_ / "novocab.log";
  EXPECT_EQ(cli("run " + (dir_ / "session").string() + " --out " + (dir_ / "novocab").string() +
                    " --quiet --max-frames 5 --vocabulary " + (dir_ / "missing.tmvoc").string(),
                log),
            3);
  EXPECT_NE(slurp(log).find("missing.tmvoc"), std::string::npos) << slurp(log);
}

}  // namespace

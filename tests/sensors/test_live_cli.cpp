// End to end through the executables: `thermomap-cli serve` streams a small simulated session over GigE Vision
// (127.0.0.1) and UDP; `record` records it, a killed `record` is turned back into a session by `recover`, and
// `run --live` tracks it as well as the offline run of the same session.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "../cli_util.h"
#include "sensors_test_util.h"
#include "thermomap/io/session.h"

using namespace thermomap;
using testutil::smallSession;
using testutil::waitFor;
namespace fs = std::filesystem;

namespace {

// `thermomap-cli ARGS` in the background; its pid.
pid_t spawnCli(const std::string& args, const fs::path& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string cmd = "exec " + std::string(THERMOMAP_CLI) + " " + args + " > " + log.string() + " 2>&1";
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

int waitExit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

nlohmann::json readJson(const fs::path& p) {
  std::ifstream f(p);
  return nlohmann::json::parse(f);
}

std::size_t csvRows(const fs::path& p) {
  std::ifstream f(p);
  return std::size_t(std::count(std::istreambuf_iterator<char>(f), {}, '\n'));
}

const std::string kUdp = " --lidar udp:127.0.0.1:42368 --lidar-position-port 42308";
const std::string kServeLidar = " --lidar-port 42368 --lidar-position-port 42308 --linger 0.3";

}  // namespace

TEST(LiveCli, ServeRecordKillRecover) {
  const fs::path dir = testutil::scratch("cli_rec");
  fs::create_directories(dir);
  const std::string calib = smallSession() + "/calibration.yaml";
  // A complete recording: every served frame, bit-exact, every packet.
  {
    const pid_t server = spawnCli("serve " + smallSession() + kServeLidar, dir / "serve.log");
    ASSERT_TRUE(waitFor([&] { return testutil::slurp(dir / "serve.log").find("serving") != std::string::npos; }, 10));
    const int rc = testutil::cli("record --camera 127.0.0.1" + kUdp + " --calibration " + calib + " --out " +
                                     (dir / "rec").string() + " --duration 3 --json",
                                 dir / "rec.log");
    EXPECT_EQ(waitExit(server), 0);
    ASSERT_EQ(rc, 0) << testutil::slurp(dir / "rec.log");
    SessionReader served(smallSession()), rec((dir / "rec").string());
    ASSERT_EQ(rec.frames().size(), served.frames().size()) << testutil::slurp(dir / "rec.log");
    for (std::size_t i = 0; i < rec.frames().size(); ++i) ASSERT_EQ(rec.readFrame(i).counts, served.readFrame(i).counts) << i;
    ASSERT_EQ(testutil::cli("info " + (dir / "rec").string() + " --json", dir / "info.json"), 0);
    ASSERT_EQ(testutil::cli("info " + smallSession() + " --json", dir / "info0.json"), 0);
    EXPECT_EQ(readJson(dir / "info.json")["data_packets"], readJson(dir / "info0.json")["data_packets"]);
  }
  // A recorder killed mid-way: DIR.partial, then `recover`.
  {
    const pid_t server = spawnCli("serve " + smallSession() + kServeLidar, dir / "serve2.log");
    ASSERT_TRUE(waitFor([&] { return testutil::slurp(dir / "serve2.log").find("serving") != std::string::npos; }, 10));
    const fs::path out = dir / "killed";
    const pid_t rec = spawnCli("record --camera 127.0.0.1" + kUdp + " --calibration " + calib + " --out " + out.string(),
                               dir / "killed.log");
    ASSERT_TRUE(waitFor([&] { return csvRows(out.string() + ".partial/thermal/frames.csv") > 15; }, 15))
        << testutil::slurp(dir / "killed.log");
    kill(rec, SIGKILL);
    waitExit(rec);
    kill(server, SIGTERM);
    waitExit(server);
    EXPECT_FALSE(fs::exists(out));
    ASSERT_EQ(testutil::cli("recover " + out.string() + ".partial", dir / "recover.log"), 0) << testutil::slurp(dir / "recover.log");
    SessionReader served(smallSession()), r(out.string());
    EXPECT_GE(r.frames().size(), 15u);
    for (std::size_t i = 0; i < r.frames().size(); ++i) ASSERT_EQ(r.readFrame(i).counts, served.readFrame(i).counts) << i;
    EXPECT_NE(testutil::slurp(dir / "recover.log").find("recovered " + out.string()), std::string::npos);
  }
  // Bad input through the CLI: the device and what was expected, exit code 3.
  EXPECT_EQ(testutil::cli("record --camera 127.0.0.1 --calibration " + calib + " --out " + (dir / "x").string(), dir / "bad.log"), 3);
  EXPECT_NE(testutil::slurp(dir / "bad.log").find("camera '127.0.0.1': not found"), std::string::npos) << testutil::slurp(dir / "bad.log");
  EXPECT_EQ(testutil::cli("record --lidar pcap:nosuch3 --calibration " + calib + " --out " + (dir / "x").string(), dir / "bad2.log"), 3);
  EXPECT_NE(testutil::slurp(dir / "bad2.log").find("'nosuch3': no such network interface"), std::string::npos);
}

TEST(LiveCli, RunLiveTracksAsTheOfflineRun) {
  const fs::path dir = testutil::scratch("cli_run");
  fs::create_directories(dir);
  const std::string s = smallSession();
  ASSERT_EQ(testutil::cli("run " + s + " --no-loop --out " + (dir / "offline").string() + " --quiet", dir / "off.log"), 0);
  const pid_t server = spawnCli("serve " + s + kServeLidar, dir / "serve.log");
  ASSERT_TRUE(waitFor([&] { return testutil::slurp(dir / "serve.log").find("serving") != std::string::npos; }, 10));
  const int rc = testutil::cli("run --live --camera 127.0.0.1" + kUdp + " --calibration " + s +
                                   "/calibration.yaml --groundtruth " + s + "/groundtruth.tum --duration 4 --no-loop --out " +
                                   (dir / "live").string() + " --record " + (dir / "rec").string() + " --quiet",
                               dir / "live.log");
  waitExit(server);
  ASSERT_EQ(rc, 0) << testutil::slurp(dir / "live.log");
  const auto off = readJson(dir / "offline/report.json"), live = readJson(dir / "live/report.json");
  SessionReader served(s);
  EXPECT_EQ(live["frames"], served.frames().size());
  EXPECT_EQ(live["live_frames_dropped_by_thermomap"], 0);
  EXPECT_EQ(live["recording_frames_written"], served.frames().size());
  EXPECT_GT(live["lidar_scans"].get<int>(), 10);
  std::cout << "ATE offline " << off["ate_rmse_m"] << " m, live " << live["ate_rmse_m"] << " m; latency median "
            << live["live_latency_ms_median"] << " ms\n";
  // Live input adds stamp noise and a different frame/sweep interleaving, not a different trajectory.
  EXPECT_LT(live["ate_rmse_m"].get<double>(), 2.0 * off["ate_rmse_m"].get<double>() + 0.05);
  EXPECT_EQ(live["lost_frames"], 0);
}

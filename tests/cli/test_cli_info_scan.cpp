// thermomap-cli info / scan, run as a user would: JSON fields, exported files and exit codes.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "../io/test_velodyne_packets.h"
#include "thermomap/io/pcap_writer.h"
#include "thermomap/io/session.h"

namespace fs = std::filesystem;

namespace {

const std::string kCli = THERMOMAP_CLI;
const std::string kVelodyne = std::string(THERMOMAP_SHARED_DATA) + "/velodyne/";

struct CliRun {
  int code = -1;
  std::string out, err;
};

class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() / ("thermomap_test_cli_" + std::to_string(::getpid()) + "_" + std::to_string(n_++));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  std::string dir() const { return path_.string(); }

 private:
  fs::path path_;
  static inline int n_ = 0;
};

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

CliRun cli(const std::vector<std::string>& args) {
  static int n = 0;
  const std::string base = (fs::temp_directory_path() / ("thermomap_cli_run_" + std::to_string(::getpid()) + "_" +
                                                         std::to_string(n++))).string();
  std::string cmd = quote(kCli);
  for (const auto& a : args) cmd += " " + quote(a);
  cmd += " >" + quote(base + ".out") + " 2>" + quote(base + ".err");
  const int status = std::system(cmd.c_str());
  CliRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(base + ".out");
  r.err = slurp(base + ".err");
  std::remove((base + ".out").c_str());
  std::remove((base + ".err").c_str());
  return r;
}

nlohmann::json infoJson(const std::vector<std::string>& extra) {
  std::vector<std::string> args = {"info"};
  args.insert(args.end(), extra.begin(), extra.end());
  args.push_back("--json");
  const CliRun r = cli(args);
  EXPECT_EQ(r.code, 0) << r.err;
  try {
    return nlohmann::json::parse(r.out);
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not JSON: " << e.what() << "\n" << r.out;
    return {};
  }
}

void writeBytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

}  // namespace

TEST(CliInfo, MrptVlp16Json) {
  const auto j = infoJson({kVelodyne + "mrpt_vlp16_gps.pcap"});
  EXPECT_EQ(j["kind"], "pcap");
  EXPECT_EQ(j["sensor"], "VLP-16");
  EXPECT_EQ(j["return_mode"], "strongest");
  EXPECT_EQ(j["data_packets"], 293);
  EXPECT_EQ(j["position_packets"], 57);
  EXPECT_EQ(j["malformed_packets"], 0);
  EXPECT_EQ(j["scans"], 4);
  EXPECT_GT(j["points"].get<long>(), 50000);
  EXPECT_NEAR(j["duration_s"].get<double>(), 0.39, 0.01);
  EXPECT_EQ(j["thermal_frames"], 0);
  EXPECT_EQ(j["gps_fixes"], 57);
  EXPECT_EQ(j["gps"]["date"], "2016-01-21");
  EXPECT_NEAR(j["gps"]["latitude_deg"].get<double>(), 36.829, 1e-3);
  EXPECT_EQ(j["model_check"]["contradiction"], false);
}

TEST(CliInfo, MrptHdl32Json) {
  const auto j = infoJson({kVelodyne + "mrpt_hdl32.pcap"});
  EXPECT_EQ(j["kind"], "pcap");
  EXPECT_EQ(j["sensor"], "HDL-32E");
  EXPECT_EQ(j["data_packets"], 500);
  EXPECT_EQ(j["scans"], 3);
  EXPECT_EQ(j["gps_fixes"], 0);
  EXPECT_TRUE(j["gps"].is_null());
}

TEST(CliInfo, RustlidarContradictionAndForcedModel) {
  const auto j = infoJson({kVelodyne + "rustlidar_vlp16_mislabelled.pcap"});
  EXPECT_EQ(j["data_packets"], 84);
  EXPECT_EQ(j["position_packets"], 16);
  EXPECT_EQ(j["model_check"]["contradiction"], true);
  EXPECT_EQ(j["model_check"]["factory_model"], "HDL-32E");
  EXPECT_EQ(j["model_check"]["timing_model"], "VLP-16");
  bool mentioned = false;
  for (const auto& w : j["warnings"]) mentioned |= w.get<std::string>().find("--model VLP-16") != std::string::npos;
  EXPECT_TRUE(mentioned) << j["warnings"].dump(2);

  const auto f = infoJson({kVelodyne + "rustlidar_vlp16_mislabelled.pcap", "--model", "VLP-16"});
  EXPECT_EQ(f["sensor"], "VLP-16");
  EXPECT_NEAR(f["rpm"].get<double>(), 600, 15);
}

TEST(CliInfo, HumanReadable) {
  const CliRun r = cli({"info", kVelodyne + "mrpt_vlp16_gps.pcap"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("VLP-16, strongest return"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("293 data, 57 position"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("scans       4"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("57 fixes"), std::string::npos) << r.out;
}

TEST(CliInfo, ExitCodesAndMessagesOnBadInput) {
  TempDir tmp;
  const std::string missing = tmp.file("missing.pcap");
  CliRun r = cli({"info", missing});
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find(missing), std::string::npos) << r.err;

  const std::string empty = tmp.file("empty.pcap");
  writeBytes(empty, "");
  r = cli({"info", empty, "--json"});
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find(empty), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("empty"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << "no JSON on failure: " << r.out;

  const std::string random = tmp.file("random.pcap");
  std::mt19937 rng(3);
  std::string noise(4000, '\0');
  for (auto& c : noise) c = char(rng());
  writeBytes(random, noise);
  r = cli({"info", random});
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find(random), std::string::npos) << r.err;

  const std::string foreign = tmp.file("foreign.pcap");
  {
    thermomap::PcapWriter w(foreign);
    const std::vector<std::uint8_t> dns(50, 9);
    for (int i = 0; i < 10; ++i) w.writeUdp(dns.data(), dns.size(), 1'000'000'000LL + i, 5000, 53);
  }
  r = cli({"info", foreign});
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("no Velodyne data packets"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(foreign), std::string::npos) << r.err;

  // A truncated capture is still described, with the damage counted and located.
  const std::string full = slurp(kVelodyne + "mrpt_vlp16_gps.pcap");
  ASSERT_GT(full.size(), 300000u);
  const std::string truncated = tmp.file("truncated.pcap");
  writeBytes(truncated, full.substr(0, 300000));
  const auto j = infoJson({truncated});
  EXPECT_EQ(j["malformed_packets"], 1);
  EXPECT_LT(j["data_packets"].get<int>(), 293);
  EXPECT_NE(j["warnings"].dump().find("truncated"), std::string::npos) << j["warnings"].dump(2);

  // A folder that is not a session: exit 3 whether or not session support is built in.
  r = cli({"info", tmp.dir()});
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.err.find(tmp.dir()), std::string::npos) << r.err;

  // Usage errors.
  EXPECT_EQ(cli({"info"}).code, 2);
  EXPECT_EQ(cli({"info", kVelodyne + "mrpt_hdl32.pcap", "--model", "HDL-64E"}).code, 2);
  EXPECT_EQ(cli({"info", kVelodyne + "mrpt_hdl32.pcap", "--no-such-flag"}).code, 2);
}

namespace {

struct PlyHeader {
  std::size_t vertices = 0;
  std::vector<std::string> properties;
  std::size_t data_offset = 0;
  bool binary_le = false;
};

PlyHeader parsePly(const std::string& bytes) {
  PlyHeader h;
  const std::size_t end = bytes.find("end_header\n");
  if (end == std::string::npos) return h;
  h.data_offset = end + std::strlen("end_header\n");
  std::istringstream in(bytes.substr(0, end));
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string w;
    ls >> w;
    if (w == "format") h.binary_le = line.find("binary_little_endian") != std::string::npos;
    if (w == "element") {
      std::string what;
      ls >> what >> h.vertices;
    }
    if (w == "property") {
      std::string type, name;
      ls >> type >> name;
      h.properties.push_back(type + " " + name);
    }
  }
  return h;
}

}  // namespace

TEST(CliScan, PlyPcdCsvAgree) {
  TempDir tmp;
  const std::string pcap = kVelodyne + "mrpt_vlp16_gps.pcap";
  const std::string ply = tmp.file("scan1.ply"), pcd = tmp.file("scan1.pcd"), csv = tmp.file("scan1.csv");
  for (const auto& out : {ply, pcd, csv}) {
    const CliRun r = cli({"scan", pcap, "--index", "1", "--out", out});
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_FALSE(fs::exists(out + ".partial"));
  }

  const std::string plyBytes = slurp(ply);
  const PlyHeader h = parsePly(plyBytes);
  EXPECT_TRUE(h.binary_le);
  const std::vector<std::string> expected = {"float x", "float y", "float z", "float intensity", "ushort ring",
                                             "float time"};
  EXPECT_EQ(h.properties, expected);
  ASSERT_GT(h.vertices, 15000u);  // a full VLP-16 rotation at 600 rpm
  const std::size_t stride = 4 * 4 + 2 + 4;
  ASSERT_EQ(plyBytes.size(), h.data_offset + h.vertices * stride);
  float max_time = 0;
  std::uint16_t max_ring = 0;
  for (std::size_t i = 0; i < h.vertices; ++i) {
    const char* p = plyBytes.data() + h.data_offset + i * stride;
    float xyz[3], t;
    std::uint16_t ring;
    std::memcpy(xyz, p, 12);
    std::memcpy(&ring, p + 16, 2);
    std::memcpy(&t, p + 18, 4);
    ASSERT_GT(std::sqrt(xyz[0] * xyz[0] + xyz[1] * xyz[1] + xyz[2] * xyz[2]), 0.f);
    ASSERT_GE(t, 0.f);
    max_time = std::max(max_time, t);
    max_ring = std::max(max_ring, ring);
  }
  EXPECT_EQ(max_ring, 15);
  EXPECT_NEAR(max_time, 0.1, 0.005);  // one rotation of sensor time

  const std::string pcdBytes = slurp(pcd);
  EXPECT_NE(pcdBytes.find("FIELDS x y z intensity ring time\n"), std::string::npos);
  EXPECT_NE(pcdBytes.find("POINTS " + std::to_string(h.vertices) + "\n"), std::string::npos);
  const std::size_t data = pcdBytes.find("DATA binary\n");
  ASSERT_NE(data, std::string::npos);
  EXPECT_EQ(pcdBytes.size() - (data + 12), h.vertices * stride);
  // Same points in the same order as the PLY.
  EXPECT_EQ(pcdBytes.substr(data + 12), plyBytes.substr(h.data_offset));

  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "x,y,z,intensity,ring,time,range_m,azimuth_deg,return_index,stamp_ns");
  std::size_t rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, h.vertices);
}

TEST(CliScan, ForcedModelAndErrors) {
  TempDir tmp;
  const std::string rust = kVelodyne + "rustlidar_vlp16_mislabelled.pcap";
  CliRun r = cli({"scan", rust, "--index", "0", "--out", tmp.file("r.csv"), "--model", "VLP-16"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("VLP-16"), std::string::npos) << r.out;
  // The rustlidar file holds the first ~30 ms of a rotation (84 packets start at 250 deg).
  const auto ms = r.out.find(" ms)");
  ASSERT_NE(ms, std::string::npos) << r.out;
  const double duration_ms = std::stod(r.out.substr(r.out.rfind(", ", ms) + 2));
  EXPECT_NEAR(duration_ms, 30, 2) << r.out;

  r = cli({"scan", kVelodyne + "mrpt_vlp16_gps.pcap", "--index", "4", "--out", tmp.file("x.ply")});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("has 4 scans"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(tmp.file("x.ply")));

  r = cli({"scan", kVelodyne + "mrpt_vlp16_gps.pcap", "--index", "0", "--out", tmp.file("x.xyz")});
  EXPECT_EQ(r.code, 2);
  r = cli({"scan", kVelodyne + "mrpt_vlp16_gps.pcap", "--out", tmp.file("x.ply")});
  EXPECT_EQ(r.code, 2) << "--index is required";

  const std::string missing = tmp.file("missing.pcap");
  r = cli({"scan", missing, "--index", "0", "--out", tmp.file("y.ply")});
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find(missing), std::string::npos) << r.err;

  r = cli({"scan", kVelodyne + "mrpt_hdl32.pcap", "--index", "0", "--out", tmp.dir() + "/no/such/dir/z.ply"});
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("z.ply"), std::string::npos) << r.err;
}

// info dispatches a folder to the session description, whose LiDAR part reads lidar.pcap with this reader.
TEST(CliInfo, SessionFolderDispatch) {
  TempDir tmp;
  const std::string dir = tmp.file("session");
  thermomap::SessionInfo info;
  info.name = "cli-test";
  info.width = 32;
  info.height = 24;
  thermomap::RigCalibration calib;
  calib.camera.width = 32;
  calib.camera.height = 24;
  calib.camera.fx = calib.camera.fy = 30;
  calib.camera.cx = 16;
  calib.camera.cy = 12;
  {
    thermomap::SessionWriter w(dir, info, calib);
    for (int i = 0; i < 3; ++i) {
      thermomap::ThermalFrame f;
      f.index = std::uint64_t(i);
      f.stamp_ns = 1'000'000'000LL + i * 33'333'333LL;
      f.width = 32;
      f.height = 24;
      f.counts.assign(32 * 24, std::uint16_t(7000 + i));
      w.addFrame(f);
    }
    auto fill = [](int, int c) { return thermomap::testing::Return{std::uint16_t(2000 + c), 10}; };
    for (int i = 0; i < 90; ++i) {  // 90 x 4.8 deg from 10 deg: one wrap
      const auto pkt = thermomap::testing::makeVlp16Packet(1000 + i * 480, 40, std::uint32_t(1'000'000 + i * 1327), fill);
      w.addLidarPacket(pkt.data(), pkt.size(), 1'000'000'000LL + i * 1'327'104LL, 2368);
    }
    w.finish();
  }
  const auto j = infoJson({dir});
  EXPECT_EQ(j["kind"], "session");
  EXPECT_EQ(j["sensor"], "VLP-16");
  EXPECT_EQ(j["data_packets"], 90);
  EXPECT_EQ(j["scans"], 1);
  EXPECT_EQ(j["points"], 90 * 384);
  EXPECT_EQ(j["thermal_frames"], 3);

  const CliRun r = cli({"info", tmp.file("missing.bag")});
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("missing.bag"), std::string::npos) << r.err;
}

// thermomap-cli info / convert on FLIR files, run as a user would. A simulated session's frames are written
// as a FLIR .csq (JPEG-LS raw images, camera times, Planck constants); `convert` turns that .csq and the
// session's lidar.pcap back into a session; its frames must be the originals bit for bit, its stamps the
// originals to the camera's millisecond, and `run` on it must track. Bad input: a
// calibration of another size, no times and no --frame-rate, a foreign file; no half-made folder is left.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "../cli_util.h"
#include "thermomap/io/flir_file.h"
#include "thermomap/io/session.h"

namespace fs = std::filesystem;
using thermomap::testutil::cli;
using thermomap::testutil::slurp;

namespace {

struct Tmp {
  fs::path dir = fs::temp_directory_path() / ("thermomap_test_convert_" + std::to_string(::getpid()));
  Tmp() { fs::create_directories(dir); }
  ~Tmp() {
    if (std::getenv("THERMOMAP_KEEP_TEST_DIR")) return;  // to look at the files after a failure
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

// The session's frames as a FLIR CSQ, with the frame times as Date/Time Original (milliseconds).
void writeCsq(const thermomap::SessionReader& s, const fs::path& out, bool with_times) {
  std::ofstream f(out, std::ios::binary);
  for (std::size_t i = 0; i < s.frames().size(); ++i) {
    thermomap::FlirFrame ff;
    ff.raw = s.readFrame(i);
    ff.camera.planck = {364058, 1428, 1, -228, 1};
    ff.camera.emissivity = 0.96;
    ff.camera.reflected_temp_k = 290.0;
    ff.camera.camera_model = "A65";
    ff.camera.has_datetime = with_times;
    ff.camera.datetime_utc_ns = s.frames()[i].stamp_ns / 1000000 * 1000000;
    const auto rec = thermomap::encodeFlirFff(ff, true, false, thermomap::FlirRawCoding::JpegLs);
    f.write(reinterpret_cast<const char*>(rec.data()), std::streamsize(rec.size()));
  }
}

}  // namespace

TEST(CliConvert, CsqPlusPcapBecomesTheSameSessionAndTracksTheSame) {
  Tmp t;
  const fs::path sim = t.dir / "sim";
  ASSERT_EQ(cli("simulate --scene campus-loop --duration 2 --fast --out " + sim.string(), t.dir / "sim.log"), 0)
      << slurp(t.dir / "sim.log");
  thermomap::SessionReader orig(sim.string());
  writeCsq(orig, t.dir / "walk.csq", true);

  // info: a CSQ with its frames, times and the first frame's temperatures from the file's constants.
  ASSERT_EQ(cli("info --json " + (t.dir / "walk.csq").string(), t.dir / "info.json"), 0) << slurp(t.dir / "info.json");
  const auto info = nlohmann::json::parse(slurp(t.dir / "info.json"));
  EXPECT_EQ(info["kind"], "csq");
  EXPECT_EQ(info["raw_coding"], "jpeg-ls");
  EXPECT_EQ(info["thermal_frames"].get<std::size_t>(), orig.frames().size());
  EXPECT_NEAR(info["time"]["frame_rate_hz"].get<double>(), 30.0, 0.5);
  EXPECT_TRUE(info["first_frame"].contains("temp_median_c"));

  const fs::path conv = t.dir / "conv";
  ASSERT_EQ(cli("convert " + (t.dir / "walk.csq").string() + " --lidar " + (sim / "lidar.pcap").string() +
                    " --calibration " + (sim / "calibration.yaml").string() + " --out " + conv.string() + " --json",
                t.dir / "conv.json"),
            0)
      << slurp(t.dir / "conv.json");
  const auto cj = nlohmann::json::parse(slurp(t.dir / "conv.json"));
  EXPECT_GE(cj["frames_inside_capture"].get<std::size_t>() + 1, orig.frames().size());  // the last may end it
  EXPECT_NE(cj["alignment"].get<std::string>().find("camera clock"), std::string::npos);
  EXPECT_EQ(cj["radiometry_from"], (t.dir / "walk.csq").string());

  thermomap::SessionReader back(conv.string());
  ASSERT_EQ(back.frames().size(), orig.frames().size());
  for (std::size_t i = 0; i < orig.frames().size(); i += 7) {
    EXPECT_EQ(back.readFrame(i).counts, orig.readFrame(i).counts) << "frame " << i;
    EXPECT_LT(std::llabs(back.frames()[i].stamp_ns - orig.frames()[i].stamp_ns), 1000000LL) << "frame " << i;
  }
  // The file's own radiometry went into the session's calibration.
  EXPECT_EQ(back.calibration().radiometry.mode, thermomap::Radiometry::Mode::Planck);
  EXPECT_NEAR(back.calibration().radiometry.emissivity, 0.96, 1e-6);
  EXPECT_EQ(fs::file_size(back.lidarPcapPath()), fs::file_size(orig.lidarPcapPath()));

  // The converted session tracks: every frame, an ATE of under 1 % of the path. (Not the original's ATE to
  // the millimetre: the camera's millisecond times move each frame by up to 1 ms, and a 2 s run is that
  // sensitive: 4.8 cm original, 8.1 cm converted on this seed.)
  fs::copy_file(sim / "groundtruth.tum", conv / "groundtruth.tum");
  ASSERT_EQ(cli("run --no-loop --quiet " + conv.string() + " --out " + (t.dir / "r1").string(), t.dir / "r1.log"), 0)
      << slurp(t.dir / "r1.log");
  const auto rep = nlohmann::json::parse(slurp(t.dir / "r1" / "report.json"));
  EXPECT_EQ(rep["frames"].get<std::size_t>(), orig.frames().size());
  EXPECT_EQ(rep["lost_frames"].get<int>(), 0);
  EXPECT_LT(rep["ate_percent"].get<double>(), 1.0) << rep.dump();
}

TEST(CliConvert, BadInputNamesTheFileAndLeavesNoFolder) {
  Tmp t;
  const fs::path sim = t.dir / "sim";
  ASSERT_EQ(cli("simulate --scene campus-loop --duration 0.5 --fast --out " + sim.string(), t.dir / "sim.log"), 0)
      << slurp(t.dir / "sim.log");
  thermomap::SessionReader orig(sim.string());
  writeCsq(orig, t.dir / "notimes.csq", false);
  const std::string lidar = " --lidar " + (sim / "lidar.pcap").string();
  const std::string cal = " --calibration " + (sim / "calibration.yaml").string();

  // No per-frame times and no --frame-rate.
  EXPECT_EQ(cli("convert " + (t.dir / "notimes.csq").string() + lidar + cal + " --out " + (t.dir / "o1").string(),
                t.dir / "e1.log"),
            3);
  EXPECT_NE(slurp(t.dir / "e1.log").find("--frame-rate"), std::string::npos) << slurp(t.dir / "e1.log");
  EXPECT_FALSE(fs::exists(t.dir / "o1"));
  EXPECT_FALSE(fs::exists(t.dir / "o1.partial"));

  // With --frame-rate it converts, evenly spaced.
  ASSERT_EQ(cli("convert " + (t.dir / "notimes.csq").string() + lidar + cal + " --frame-rate 30 --out " +
                    (t.dir / "o2").string(),
                t.dir / "ok.log"),
            0)
      << slurp(t.dir / "ok.log");
  EXPECT_NE(slurp(t.dir / "ok.log").find("evenly spaced"), std::string::npos);

  // A calibration of another camera size.
  std::string yaml = slurp(sim / "calibration.yaml");
  const auto at = yaml.find("width: ");
  ASSERT_NE(at, std::string::npos);
  yaml.replace(at, yaml.find('\n', at) - at, "width: 200");
  std::ofstream(t.dir / "small.yaml") << yaml;
  EXPECT_EQ(cli("convert " + (t.dir / "notimes.csq").string() + lidar + " --calibration " +
                    (t.dir / "small.yaml").string() + " --frame-rate 30 --out " + (t.dir / "o3").string(),
                t.dir / "e3.log"),
            3);
  EXPECT_NE(slurp(t.dir / "e3.log").find("small.yaml: camera is 200x"), std::string::npos) << slurp(t.dir / "e3.log");

  // A pcap that is not a pcap: named, and no folder.
  std::ofstream(t.dir / "bad.pcap") << "not a capture";
  EXPECT_EQ(cli("convert " + (t.dir / "notimes.csq").string() + " --lidar " + (t.dir / "bad.pcap").string() + cal +
                    " --frame-rate 30 --out " + (t.dir / "o4").string(),
                t.dir / "e4.log"),
            3);
  EXPECT_NE(slurp(t.dir / "e4.log").find("bad.pcap"), std::string::npos) << slurp(t.dir / "e4.log");
  EXPECT_FALSE(fs::exists(t.dir / "o4.partial"));

  // A foreign file given as the FLIR recording.
  EXPECT_EQ(cli("info " + (sim / "calibration.yaml").string(), t.dir / "e5.log"), 3);
  EXPECT_EQ(cli("convert " + (sim / "calibration.yaml").string() + lidar + cal + " --out " + (t.dir / "o5").string(),
                t.dir / "e6.log"),
            3);
  EXPECT_NE(slurp(t.dir / "e6.log").find("not a FLIR file"), std::string::npos) << slurp(t.dir / "e6.log");
}

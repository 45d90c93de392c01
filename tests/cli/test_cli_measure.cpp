// thermomap-cli measure on the real Duo Pro R frame (../shared/data/thermal/flirpy_duo_pro_r_frame.fff): a box,
// a spot, a line profile and ΔT in JSON against values computed here from the raw counts and the Planck
// constants of the camera's ExifTool dump; per-tool emissivity; bad input names the option and the value.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "../cli_util.h"
#include "thermomap/io/flir_fff.h"

namespace fs = std::filesystem;
using thermomap::testutil::cli;
using thermomap::testutil::slurp;

namespace {
const std::string kFff = THERMOMAP_SHARED_DATA "/thermal/flirpy_duo_pro_r_frame.fff";
// R1 364058, B 1428, F 1, O -228, R2 1; emissivity 0.94, reflected 20 C (flirpy_duo_pro_r_frame_exif.txt).
double celsiusOf(double s, double e = 0.94, double refl_c = 20.0) {
  const double R1 = 364058, B = 1428, F = 1, O = -228, R2 = 1;
  const double s_refl = R1 / (R2 * (std::exp(B / (refl_c + 273.15)) - F)) - O;
  const double s_obj = (s - (1 - e) * s_refl) / e;
  return B / std::log(R1 / (R2 * (s_obj + O)) + F) - 273.15;
}
fs::path tmp(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("thermomap_test_measure_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d / name;
}
}  // namespace

TEST(CliMeasure, BoxSpotLineAndDeltaOnTheRealFrame) {
  const auto raw = thermomap::readFlirFff(kFff).raw;
  const fs::path out = tmp("measure.json");
  ASSERT_EQ(cli("measure " + kFff + " --spot 321,257 --box 200,150,120,90 --box 10,10,30,30@e=0.8@tr=-10 "
                "--line 40,400,600,100 --delta 2,1 --json", out), 0) << slurp(out);
  const auto j = nlohmann::json::parse(slurp(out));
  ASSERT_EQ(j["tools"].size(), 4u);
  EXPECT_EQ(j["radiometry"], "planck");
  // Box 2: 120 x 90 from (200, 150).
  double sum = 0, lo = 1e9, hi = -1e9;
  for (int y = 150; y < 240; ++y)
    for (int x = 200; x < 320; ++x) {
      const double c = celsiusOf(raw.at(x, y));
      sum += c;
      lo = std::min(lo, c);
      hi = std::max(hi, c);
    }
  const auto& box = j["tools"][1];
  EXPECT_EQ(box["kind"], "box");
  EXPECT_EQ(box["pixels"], 10800);
  EXPECT_NEAR(box["mean_c"].get<double>(), sum / 10800, 0.01);
  EXPECT_NEAR(box["min_c"].get<double>(), lo, 0.01);
  EXPECT_NEAR(box["max_c"].get<double>(), hi, 0.01);
  // Spot 1: 3x3 around (321, 257).
  double s = 0;
  for (int y = 256; y <= 258; ++y)
    for (int x = 320; x <= 322; ++x) s += celsiusOf(raw.at(x, y));
  EXPECT_NEAR(j["tools"][0]["mean_c"].get<double>(), s / 9, 0.01);
  // Box 3 with its own emissivity and reflected temperature.
  double e = 0;
  for (int y = 10; y < 40; ++y)
    for (int x = 10; x < 40; ++x) e += celsiusOf(raw.at(x, y), 0.8, -10.0);
  EXPECT_NEAR(j["tools"][2]["mean_c"].get<double>(), e / 900, 0.01);
  EXPECT_DOUBLE_EQ(j["tools"][2]["emissivity"].get<double>(), 0.8);
  // Line 4: one sample per pixel of length, through the pixel centres.
  const auto& prof = j["tools"][3]["profile"];
  const double len = std::hypot(560.0, 300.0);
  const int n = int(std::lround(len)) + 1;
  ASSERT_EQ(int(prof.size()), n);
  for (int i = 0; i < n; i += 25) {
    const double t = double(i) / (n - 1);
    const int x = int(std::floor(40.5 + 560 * t)), y = int(std::floor(400.5 - 300 * t));
    EXPECT_NEAR(prof[i]["c"].get<double>(), celsiusOf(raw.at(x, y)), 0.01) << i;
  }
  // ΔT 2 - 1.
  EXPECT_NEAR(j["delta_t"][0]["delta_k"].get<double>(), sum / 10800 - s / 9, 0.01);
}

TEST(CliMeasure, BadInputNamesTheOptionAndTheValue) {
  const fs::path out = tmp("bad.log");
  EXPECT_EQ(cli("measure " + kFff + " --box 10,20,x,40", out), 3);
  EXPECT_NE(slurp(out).find("--box '10,20,x,40'"), std::string::npos) << slurp(out);
  EXPECT_EQ(cli("measure " + kFff + " --box 10,20,5,5@e=1.5", out), 3);
  EXPECT_NE(slurp(out).find("emissivity"), std::string::npos) << slurp(out);
  EXPECT_EQ(cli("measure " + kFff + " --spot 1,1 --delta 1,3", out), 3);
  EXPECT_NE(slurp(out).find("--delta '1,3'"), std::string::npos) << slurp(out);
  EXPECT_EQ(cli("measure " + kFff + " --frame 2 --spot 1,1", out), 3);
  EXPECT_NE(slurp(out).find("has 1 frames"), std::string::npos) << slurp(out);
  EXPECT_EQ(cli("measure " THERMOMAP_SHARED_DATA "/thermal/flirpy_duo_pro_r_raw.tiff --spot 1,1", out), 3);
  EXPECT_NE(slurp(out).find("--kelvin-per-count"), std::string::npos) << slurp(out);
  // A plain 16-bit TIFF with a temperature-linear radiometry: T = counts * 0.04.
  ASSERT_EQ(cli("measure " THERMOMAP_SHARED_DATA "/thermal/flirpy_duo_pro_r_raw.tiff --spot 0,0,1 --kelvin-per-count 0.04 --json", out), 0)
      << slurp(out);
  EXPECT_EQ(nlohmann::json::parse(slurp(out))["tools"][0]["pixels"], 1);
  fs::remove_all(out.parent_path());
}

// Counts <-> kelvin: TLinear and Planck (with emissivity and reflected temperature in raw space),
// scalar and image paths. The Planck constants are those of a real FLIR Duo Pro R, read from the
// camera's metadata dump in the shared data folder.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "thermomap/geometry/radiometry.h"

using namespace thermomap;

namespace {

const std::string kExif = std::string(THERMOMAP_SHARED_DATA) + "/thermal/flirpy_duo_pro_r_frame_exif.txt";

// "Planck R1                       : 364058" -> {"Planck R1", "364058"}
std::map<std::string, std::string> readExifDump(const std::string& path) {
  std::map<std::string, std::string> out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    std::string key = line.substr(0, colon), value = line.substr(colon + 1);
    key.erase(key.find_last_not_of(" \t") + 1);
    value.erase(0, value.find_first_not_of(" \t"));
    value.erase(value.find_last_not_of(" \t\r") + 1);
    out[key] = value;
  }
  return out;
}

// Fails the calling test (never skips) when the recording is missing.
Radiometry duoProR() {
  const auto exif = readExifDump(kExif);
  Radiometry r;
  r.mode = Radiometry::Mode::Planck;
  const auto num = [&](const char* key) {
    const auto it = exif.find(key);
    if (it == exif.end()) {
      ADD_FAILURE() << kExif << ": no field '" << key << "'";
      return std::nan("");
    }
    return std::stod(it->second);  // "20.0 C" parses as 20.0
  };
  r.planck.R1 = num("Planck R1");
  r.planck.B = num("Planck B");
  r.planck.F = num("Planck F");
  r.planck.O = num("Planck O");
  r.planck.R2 = num("Planck R2");
  r.emissivity = num("Emissivity");
  r.reflected_temp_k = num("Reflected Apparent Temperature") + kZeroCelsiusK;
  return r;
}

}  // namespace

TEST(Radiometry, ExifConstantsAreTheDocumentedOnes) {
  const Radiometry r = duoProR();
  EXPECT_DOUBLE_EQ(r.planck.R1, 364058);
  EXPECT_DOUBLE_EQ(r.planck.B, 1428);
  EXPECT_DOUBLE_EQ(r.planck.F, 1);
  EXPECT_DOUBLE_EQ(r.planck.O, -228);
  EXPECT_DOUBLE_EQ(r.planck.R2, 1);
  EXPECT_DOUBLE_EQ(r.emissivity, 0.94);
  EXPECT_NEAR(r.reflected_temp_k, 293.15, 1e-12);
}

TEST(Radiometry, TemperatureLinearRoundTrip) {
  for (double kpc : {0.04, 0.4}) {
    Radiometry r;
    r.mode = Radiometry::Mode::TemperatureLinear;
    r.kelvin_per_count = kpc;
    EXPECT_NEAR(r.countsToKelvin(7500), 7500 * kpc, 1e-9);
    EXPECT_DOUBLE_EQ(r.kelvinPerCountAt(100), kpc);
    EXPECT_DOUBLE_EQ(r.kelvinPerCountAt(60000), kpc);
    for (double c : {0.0, 1.0, 6743.0, 7077.0, 65535.0}) EXPECT_NEAR(r.kelvinToCounts(r.countsToKelvin(c)), c, 1e-9);
  }
  Radiometry r;
  r.kelvin_per_count = 0.04;
  r.offset_k = -10;
  EXPECT_NEAR(r.countsToKelvin(7500), 290.0, 1e-9);
  // Image path, both directions, exact on integer counts.
  std::vector<uint16_t> counts = {0, 1, 6743, 6994, 7077, 65535};
  std::vector<float> k(counts.size());
  r.countsToKelvin(counts.data(), k.data(), counts.size());
  std::vector<uint16_t> back(counts.size());
  r.kelvinToCounts(k.data(), back.data(), counts.size());
  for (std::size_t i = 0; i < counts.size(); ++i) {
    EXPECT_NEAR(k[i], r.countsToKelvin(counts[i]), 1e-4);
    if (counts[i] > 0 && counts[i] < 65535) {
      EXPECT_EQ(back[i], counts[i]);
    }
  }
}

TEST(Radiometry, PlanckBlackBodyIsTheTextbookFormula) {
  Radiometry r = duoProR();
  r.emissivity = 1.0;
  for (double s : {1000.0, 2681.0, 8000.0}) {
    const double T = r.planck.B / std::log(r.planck.R1 / (r.planck.R2 * (s + r.planck.O)) + r.planck.F);
    EXPECT_NEAR(r.countsToKelvin(s), T, 1e-12 * T);
  }
  // With e = 1 the reflected temperature has no influence.
  const double t1 = r.countsToKelvin(2681);
  r.reflected_temp_k = 250;
  EXPECT_DOUBLE_EQ(r.countsToKelvin(2681), t1);
}

TEST(Radiometry, PlanckRoundTripAndPlausibleOutdoorTemperature) {
  const Radiometry r = duoProR();
  // Below ~400 counts these constants put the object radiance under the offset O (no temperature).
  for (double c = 500; c <= 16000; c += 37.5) {
    const double T = r.countsToKelvin(c);
    ASSERT_TRUE(std::isfinite(T)) << c;
    EXPECT_NEAR(r.kelvinToCounts(T), c, 1e-8 * c) << c;
  }
  for (double T = 230; T < 420; T += 3.3) EXPECT_NEAR(r.countsToKelvin(r.kelvinToCounts(T)), T, 1e-9);
  // The FFF frame's median raw value: an outdoor scene.
  const double t_c = r.countsToKelvin(2681) - kZeroCelsiusK;
  EXPECT_GT(t_c, -30.0);
  EXPECT_LT(t_c, 60.0);
  // Hand computation with these constants gives about 11.5 C.
  EXPECT_NEAR(t_c, 11.5, 1.0);
  // The reflected temperature comes back as itself: a scene at T_refl emits S(T_refl) whatever e is.
  EXPECT_NEAR(r.countsToKelvin(r.kelvinToCounts(r.reflected_temp_k)), r.reflected_temp_k, 1e-9);
}

TEST(Radiometry, PlanckIsMonotonicAndSlopeMatchesNumeric) {
  const Radiometry r = duoProR();
  double prev = r.countsToKelvin(450);
  for (double c = 451; c <= 20000; c += 1) {
    const double T = r.countsToKelvin(c);
    ASSERT_GT(T, prev) << c;
    prev = T;
  }
  for (double c : {500.0, 2681.0, 7000.0, 15000.0}) {
    const double h = 0.01;
    const double num = (r.countsToKelvin(c + h) - r.countsToKelvin(c - h)) / (2 * h);
    EXPECT_NEAR(r.kelvinPerCountAt(c), num, 1e-7 * std::abs(num));
    EXPECT_GT(r.kelvinPerCountAt(c), 0.0);
  }
}

TEST(Radiometry, EmissivityCorrectsAwayFromTheReflectedTemperature) {
  const Radiometry r = duoProR();
  Radiometry bb = r;
  bb.emissivity = 1.0;
  // A scene colder than the 20 C surroundings reflects warmer radiation: the object is colder than it looks.
  EXPECT_LT(r.countsToKelvin(2681), bb.countsToKelvin(2681));
  EXPECT_LT(bb.countsToKelvin(2681), r.reflected_temp_k);
  // A hot object looks colder than it is through e < 1.
  const double hot = bb.kelvinToCounts(350.0);
  EXPECT_GT(r.countsToKelvin(hot), 350.0);
}

TEST(Radiometry, PlanckOutOfDomainIsNaNAndClamped) {
  const Radiometry r = duoProR();
  EXPECT_TRUE(std::isnan(r.countsToKelvin(0)));
  EXPECT_TRUE(std::isnan(r.countsToKelvin(-1000)));
  std::vector<float> k = {5000.f, std::nanf(""), 250.f};
  std::vector<uint16_t> c(3);
  r.kelvinToCounts(k.data(), c.data(), 3);
  EXPECT_EQ(c[0], 65535);
  EXPECT_EQ(c[1], 0);
  EXPECT_EQ(c[2], uint16_t(std::lround(r.kelvinToCounts(250.0))));
}

TEST(Radiometry, ImagePathsMatchScalar) {
  const Radiometry r = duoProR();
  std::mt19937 rng(5);
  // Narrow range (table path) and full range (direct path).
  for (int span : {334, 65535}) {
    std::uniform_int_distribution<int> d(span == 65535 ? 0 : 2500, span == 65535 ? 65535 : 2500 + span);
    std::vector<uint16_t> counts(640 * 8);
    for (auto& c : counts) c = uint16_t(d(rng));
    std::vector<float> k(counts.size()), kf(counts.size());
    r.countsToKelvin(counts.data(), k.data(), counts.size());
    std::vector<float> as_float(counts.begin(), counts.end());
    r.countsToKelvin(as_float.data(), kf.data(), counts.size());
    std::vector<uint16_t> back(counts.size());
    r.kelvinToCounts(k.data(), back.data(), counts.size());
    for (std::size_t i = 0; i < counts.size(); ++i) {
      const double T = r.countsToKelvin(counts[i]);
      if (std::isnan(T)) {
        EXPECT_TRUE(std::isnan(k[i]));
        EXPECT_TRUE(std::isnan(kf[i]));
        continue;
      }
      ASSERT_FLOAT_EQ(k[i], float(T)) << counts[i];
      ASSERT_FLOAT_EQ(kf[i], float(T)) << counts[i];
      // float kelvin keeps ~2e-5 K; at the hot end one count is far less than that, so allow slack
      // where dT/dcount is tiny.
      const double tol = 0.5 + 3e-5 * T / r.kelvinPerCountAt(counts[i]);
      ASSERT_NEAR(double(back[i]), double(counts[i]), tol) << counts[i];
    }
  }
}

TEST(ObjectParameters, EmissivityCompensationRoundTripsAndBoundsHold) {
  ObjectParameters none;
  EXPECT_FALSE(none.active());
  EXPECT_DOUBLE_EQ(none.objectKelvin(300.0), 300.0);
  ObjectParameters op;
  op.emissivity = 0.9;
  op.reflected_temp_k = 283.15;
  for (double t : {250.0, 283.15, 300.0, 350.0, 500.0}) {
    const double app = op.apparentKelvin(t);
    EXPECT_NEAR(op.objectKelvin(app), t, 1e-9) << t;
    // A surface warmer than its surroundings reads colder than it is, a colder one warmer.
    if (t > op.reflected_temp_k + 1) {
      EXPECT_LT(app, t);
    }
    if (t < op.reflected_temp_k - 1) {
      EXPECT_GT(app, t);
    }
  }
  EXPECT_NEAR(op.apparentKelvin(op.reflected_temp_k), op.reflected_temp_k, 1e-9);
  // Near ambient, radiance mixing is close to mixing temperatures: e T + (1 - e) T_refl.
  EXPECT_NEAR(op.apparentKelvin(293.15), 0.9 * 293.15 + 0.1 * 283.15, 0.05);
  // An apparent reading below what the reflection alone gives has no object temperature.
  op.emissivity = 0.1;
  op.reflected_temp_k = 320.0;
  EXPECT_TRUE(std::isnan(op.objectKelvin(200.0)));
}

// End to end on a simulated corridor with planted anomalies (ground-truth poses, fast 320x256 frames, 10 s):
// the map's surfaces, detection against anomalies_truth.yaml (recall, false alarms, centroid and area
// errors), then the CLI on the same map written as a real map.tmdb: `anomalies` (JSON, GeoJSON, CSV,
// snapshots, --truth), `report` (the PDF rendered back by pdftoppm, the HTML with every anomaly and its
// image) and the messages for bad input.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <regex>

#include <unistd.h>

#include "../cli_util.h"
#include "../mapping/sim_map_fixture.h"
#include "thermomap/inspect/anomaly.h"
#include "thermomap/inspect/truth.h"
#include "thermomap/mapping/map_store.h"

using namespace thermomap;
using namespace thermomap::inspect;
namespace fs = std::filesystem;
using testutil::cli;
using testutil::slurp;

namespace {

struct Fixture {
  fs::path dir;
  simmap::SimMap map;
  std::unique_ptr<MapBuilder> builder;
  std::vector<Anomaly> anomalies;
  InspectReport report;
  AnomalyTruth truth;
  InspectParams params;
};

Fixture* g_fx = nullptr;

class InspectSim : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto* f = new Fixture;
    f->dir = fs::temp_directory_path() / ("tm_inspect_sim_" + std::to_string(::getpid()));
    fs::create_directories(f->dir);
    sim::SimOptions o;
    o.scene = "building-corridor";
    o.fast = true;
    o.duration_s = 10.0;
    f->map = simmap::simulateKeyframes(o, 10.0, 0.4);
    // The truth as `simulate` writes it, read back as `anomalies --truth` reads it.
    {
      std::ofstream t(f->dir / "anomalies_truth.yaml");
      t << sim::plantedAnomaliesYaml(f->map.setup);
      std::ofstream gt(f->dir / "groundtruth.tum");
      gt << std::setprecision(12);
      for (const auto& kf : f->map.keyframes) {
        const Eigen::Quaterniond q = kf.T_world_cam.so3().quaternion();
        const Vec3 p = kf.T_world_cam.translation();
        gt << kf.stamp_ns * 1e-9 << " " << p.x() << " " << p.y() << " " << p.z() << " " << q.x() << " " << q.y()
           << " " << q.z() << " " << q.w() << "\n";
      }
    }
    f->truth = readAnomalyTruth((f->dir / "anomalies_truth.yaml").string());
    MapParams mp;
    mp.view_max_range_m = f->params.view_range_m;
    f->builder = std::make_unique<MapBuilder>(f->map.setup.calibration(), mp);
    for (const auto& kf : f->map.keyframes) f->builder->addKeyframe(kf);
    f->anomalies = detectAnomalies(*f->builder, f->params, &f->report);
    std::vector<TimedPose> traj;
    for (const auto& kf : f->map.keyframes) traj.push_back({kf.stamp_ns, kf.T_world_cam});
    writeMapStore((f->dir / "result").string(), (f->dir / "session").string(), f->map.setup.calibration(),
                  f->map.keyframes, traj);
    g_fx = f;
  }
  static void TearDownTestSuite() {
    fs::remove_all(g_fx->dir);
    delete g_fx;
    g_fx = nullptr;
  }
};

}  // namespace

TEST_F(InspectSim, SurfacesOfTheCorridorAreInspected) {
  const auto& r = g_fx->report;
  EXPECT_GE(r.surfaces, 4u);  // floor, ceiling, both walls, the end wall
  EXPECT_GT(r.observed_area_m2, 20.0);
  EXPECT_GT(r.cells_with_temperature, r.cells / 3);
}

TEST_F(InspectSim, PlantedAnomaliesFoundWithFewFalseAlarms) {
  const TruthEvaluation e = evaluateAgainstTruth(g_fx->anomalies, g_fx->truth);
  for (const auto& m : e.matches)
    std::printf("  %s %-16s area %.3f (visible %.3f) dT %+.1f observed %.1f s range %.1f m: %s%s\n", m.truth->id.c_str(),
                m.truth->kind.c_str(), m.truth->area_m2, m.truth->visible_area_m2, m.truth->delta_k, m.truth->observed_s,
                m.truth->min_range_m, m.eligible ? "eligible, " : "", m.detection >= 0 ? "found" : "missed");
  for (const auto& a : g_fx->anomalies)
    std::printf("  #%d %s %s at %.2f %.2f %.2f area %.3f dT %+.2f\n", a.id, a.hot ? "hot" : "cold",
                surfaceClassName(a.surface), a.centroid.x(), a.centroid.y(), a.centroid.z(), a.area_m2, a.delta_mean_k);
  std::printf("recall %d/%d, false %d, on features %d, centroid %.3f m, area %.1f %%\n", e.found, e.eligible,
              e.false_alarms, e.on_features, e.centroid_error_mean_m, 100 * e.area_error_mean);
  ASSERT_GE(e.eligible, 3) << "the first 10 s pass at least three planted anomalies of >= 0.1 m2 and 1.5 K";
  EXPECT_GE(e.recall(), 0.75);
  EXPECT_LE(e.false_alarms, 1);
  EXPECT_LT(e.centroid_error_mean_m, 0.10);
  EXPECT_LT(e.area_error_mean, 0.35);
  // Every anomaly has a keyframe view, numbered along the path.
  for (std::size_t i = 0; i < g_fx->anomalies.size(); ++i) {
    EXPECT_EQ(g_fx->anomalies[i].id, int(i) + 1);
    EXPECT_GE(g_fx->anomalies[i].keyframe_id, 0);
    if (i) {
      EXPECT_GE(g_fx->anomalies[i].nearest_keyframe_index, g_fx->anomalies[i - 1].nearest_keyframe_index);
    }
  }
}

TEST_F(InspectSim, SnapshotOutlinesTheRegionOnItsKeyframe) {
  ASSERT_FALSE(g_fx->anomalies.empty());
  const Anomaly& a = g_fx->anomalies.front();
  const Snapshot s = renderSnapshot(*g_fx->builder, a, g_fx->params, 240);
  ASSERT_FALSE(s.empty());
  EXPECT_GE(s.width, 240);
  EXPECT_EQ(s.keyframe_id, a.keyframe_id);
  std::size_t white = 0;
  for (std::size_t k = 0; k < s.rgb.size(); k += 3) white += s.rgb[k] == 255 && s.rgb[k + 1] == 255 && s.rgb[k + 2] == 255;
  EXPECT_GT(white, 50u) << "the outline is drawn";
  EXPECT_LT(white, s.rgb.size() / 3 / 2) << "an outline, not a filled image";
}

TEST_F(InspectSim, CliAnomaliesWithTruthAndFiles) {
  const fs::path d = g_fx->dir;
  const std::string res = (d / "result").string();
  ASSERT_EQ(cli("anomalies " + res + " --truth " + (d / "anomalies_truth.yaml").string() + " --json --out " +
                    (d / "a.geojson").string() + " --snapshots " + (d / "snaps").string() + " -q",
                d / "a.log"),
            0)
      << slurp(d / "a.log");
  const auto j = nlohmann::json::parse(slurp(d / "a.log"));
  ASSERT_TRUE(j.contains("evaluation"));
  EXPECT_GE(j["evaluation"]["recall"].get<double>(), 0.75);
  EXPECT_LE(j["evaluation"]["false_alarms"].get<int>(), 1);
  // The local evaluation (the map aligned around each detection) is given beside the global one; this map's
  // poses are the truth's, so aligning it locally changes nothing.
  ASSERT_TRUE(j.contains("evaluation_local"));
  EXPECT_EQ(j["evaluation"]["alignment"], "global");
  EXPECT_EQ(j["evaluation_local"]["alignment"], "local");
  for (const char* key : {"found", "eligible", "false_alarms", "on_planted", "detections"})
    EXPECT_EQ(j["evaluation_local"][key], j["evaluation"][key]) << key;
  EXPECT_NEAR(j["evaluation_local"]["centroid_error_mean_m"].get<double>(),
              j["evaluation"]["centroid_error_mean_m"].get<double>(), 0.002);
  const std::size_t n = j["anomalies"].size();
  EXPECT_EQ(n, g_fx->anomalies.size()) << "the CLI reads the same map from map.tmdb";
  const auto gj = nlohmann::json::parse(slurp(d / "a.geojson"));
  EXPECT_EQ(gj["type"], "FeatureCollection");
  EXPECT_EQ(gj["features"].size(), n);
  std::size_t snaps = 0;
  for (const auto& e : fs::directory_iterator(d / "snaps")) snaps += e.path().extension() == ".png";
  EXPECT_EQ(snaps, n);
  ASSERT_EQ(cli("anomalies " + res + " --out " + (d / "a.csv").string() + " -q", d / "c.log"), 0) << slurp(d / "c.log");
  const std::string csv = slurp(d / "a.csv");
  EXPECT_EQ(std::size_t(std::count(csv.begin(), csv.end(), '\n')), n + 1);
  EXPECT_NE(slurp(d / "c.log").find("anomalies on"), std::string::npos);
}

TEST_F(InspectSim, CliReportPdfRendersAndHtmlHasEveryAnomalyWithItsImage) {
  const fs::path d = g_fx->dir;
  const std::string res = (d / "result").string();
  ASSERT_EQ(cli("report " + res + " --out " + (d / "survey.pdf").string() + " -q", d / "p.log"), 0) << slurp(d / "p.log");
  const std::string cmd = "pdftoppm -r 30 -png '" + (d / "survey.pdf").string() + "' '" + (d / "page").string() + "'";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  int pages = 0;
  for (const auto& e : fs::directory_iterator(d))
    pages += e.path().filename().string().rfind("page", 0) == 0 && e.path().extension() == ".png";
  EXPECT_GE(pages, 2) << "summary, views, table and histogram do not fit one A4 page";
  ASSERT_EQ(cli("report " + res + " --out " + (d / "survey.html").string() + " -q", d / "h.log"), 0) << slurp(d / "h.log");
  const std::string html = slurp(d / "survey.html");
  for (const auto& a : g_fx->anomalies) {
    const std::string row = "id=\"anomaly-" + std::to_string(a.id) + "\"";
    const auto at = html.find(row);
    ASSERT_NE(at, std::string::npos) << "no row for anomaly " << a.id;
    const auto end = html.find("</tr>", at);
    EXPECT_NE(html.substr(at, end - at).find("src=\"data:image/png;base64,"), std::string::npos)
        << "anomaly " << a.id << " has no embedded snapshot";
  }
  for (const char* s : {"Plan view", "Perspective view", "Temperature histogram", "Emissivity", "Path length", "Trajectory"})
    EXPECT_NE(html.find(s), std::string::npos) << s;
  // The trajectory figure (plot/, as eval --plot), embedded: the path alone (this store names no session with a
  // ground truth), then against the ground truth given with --groundtruth.
  const auto fig = html.find("alt=\"trajectory\"");
  ASSERT_NE(fig, std::string::npos);
  EXPECT_NE(html.rfind("src=\"data:image/png;base64,", fig), std::string::npos);
  EXPECT_NE(html.find("without ground truth"), std::string::npos);
  ASSERT_EQ(cli("report " + res + " --groundtruth " + (d / "groundtruth.tum").string() + " --out " +
                    (d / "survey-gt.html").string() + " -q",
                d / "g.log"),
            0)
      << slurp(d / "g.log");
  const std::string with_gt = slurp(d / "survey-gt.html");
  EXPECT_NE(with_gt.find("the reference dashed"), std::string::npos);
  EXPECT_NE(with_gt.find("alt=\"trajectory\""), std::string::npos);
}

TEST_F(InspectSim, CliBadInputGetsAClearMessage) {
  const fs::path d = g_fx->dir;
  const std::string res = (d / "result").string();
  EXPECT_EQ(cli("anomalies " + res + " --delta 0", d / "b1.log"), 3);
  EXPECT_NE(slurp(d / "b1.log").find("inspect.delta_k"), std::string::npos) << slurp(d / "b1.log");
  EXPECT_EQ(cli("anomalies " + (d / "nowhere").string(), d / "b2.log"), 3);
  EXPECT_NE(slurp(d / "b2.log").find("no map store"), std::string::npos) << slurp(d / "b2.log");
  EXPECT_EQ(cli("anomalies " + res + " --out " + (d / "x.txt").string(), d / "b3.log"), 2);
  EXPECT_NE(slurp(d / "b3.log").find("expected .geojson, .json or .csv"), std::string::npos) << slurp(d / "b3.log");
  EXPECT_EQ(cli("anomalies " + res + " --truth " + (d / "none.yaml").string(), d / "b4.log"), 3);
  EXPECT_NE(slurp(d / "b4.log").find("none.yaml: anomaly truth file not found"), std::string::npos) << slurp(d / "b4.log");
  EXPECT_EQ(cli("report " + res + " --out " + (d / "x.docx").string(), d / "b5.log"), 2);
  // A map without temperatures: a non-radiometric camera's, and one whose surfaces no two views saw.
  RigCalibration c = g_fx->map.setup.calibration();
  c.radiometric = false;
  writeMapStore((d / "mono8").string(), "s", c, {g_fx->map.keyframes.front()}, {});
  EXPECT_EQ(cli("anomalies " + (d / "mono8").string(), d / "b6.log"), 3);
  EXPECT_NE(slurp(d / "b6.log").find("the map has no temperatures"), std::string::npos) << slurp(d / "b6.log");
  writeMapStore((d / "one").string(), "s", g_fx->map.setup.calibration(), {g_fx->map.keyframes.front()}, {});
  EXPECT_EQ(cli("anomalies " + (d / "one").string(), d / "b7.log"), 3);
  EXPECT_NE(slurp(d / "b7.log").find("no temperatures on its surfaces"), std::string::npos) << slurp(d / "b7.log");
  // A truth file that is not one.
  { std::ofstream(d / "bad.yaml") << "scene: x\nanomalies:\n  - {id: A, center: [1, 2]}\n"; }
  EXPECT_EQ(cli("anomalies " + res + " --truth " + (d / "bad.yaml").string(), d / "b8.log"), 3);
  EXPECT_NE(slurp(d / "b8.log").find("anomalies[0].center"), std::string::npos) << slurp(d / "b8.log");
}

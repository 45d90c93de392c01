// thermomap-cli anomalies RESULT_DIR [--delta K] [--min-area M2] [--json] [--out FILE.geojson|.json|.csv]
//                                    [--snapshots DIR] [--truth anomalies_truth.yaml] [--poses groundtruth.tum]
// Thermal anomalies of a run's map located in 3D (core/inspect): a table, a file, the keyframe snapshots with
// each region outlined, and with a simulated session's truth the recall, false alarms and errors.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "inspect_cli.h"
#include "thermomap/engine/inspect_params.h"
#include "thermomap/inspect/anomaly_io.h"
#include "thermomap/mapping/writers.h"

namespace thermomap::cli {
namespace {

struct AnomaliesArgs {
  std::string out, snapshots;
  bool json = false;
};

nlohmann::ordered_json evaluationJson(const Inspection& r, const inspect::TruthEvaluation& e, const char* alignment) {
  nlohmann::ordered_json j;
  j["truth"] = r.truth->path;
  j["poses"] = r.ground_truth_poses ? "ground truth" : "tracked";
  j["alignment"] = alignment;
  j["planted"] = r.truth->anomalies.size();
  j["eligible"] = e.eligible;
  j["found"] = e.found;
  j["recall"] = e.recall();
  j["detections"] = e.detections;
  j["on_planted"] = e.on_planted;
  j["on_scene_features"] = e.on_features;
  j["false_alarms"] = e.false_alarms;
  j["false_alarm_ids"] = e.false_alarm_ids;
  j["path_length_m"] = e.path_length_m;
  j["false_per_100m"] = e.falsePer100m();
  j["centroid_error_mean_m"] = e.centroid_error_mean_m;
  j["centroid_error_max_m"] = e.centroid_error_max_m;
  j["area_error_mean"] = e.area_error_mean;
  j["area_error_max"] = e.area_error_max;
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (const auto& m : e.matches) {
    nlohmann::ordered_json row = {{"id", m.truth->id},
                                  {"kind", m.truth->kind},
                                  {"area_m2", m.truth->area_m2},
                                  {"visible_area_m2", m.truth->visible_area_m2},
                                  {"delta_k", m.truth->delta_k},
                                  {"observed_s", m.truth->observed_s},
                                  {"min_range_m", m.truth->min_range_m},
                                  {"eligible", m.eligible},
                                  {"found", m.detection >= 0}};
    if (m.detection >= 0) {
      const auto& d = r.anomalies[std::size_t(m.detection)];
      row["detection"] = d.id;
      row["detected_area_m2"] = d.area_m2;
      row["detected_delta_k"] = d.delta_mean_k;
      row["centroid_error_m"] = m.centroid_error_m;
      row["area_error"] = m.area_error;
    }
    rows.push_back(row);
  }
  j["planted_anomalies"] = rows;
  return j;
}

int runAnomalies(const InspectCliOptions& o, const AnomaliesArgs& a, ParameterRegistry& reg) {
  if (!a.out.empty()) {
    const std::string ext = fileExtension(a.out);
    if (ext != "geojson" && ext != "json" && ext != "csv") {
      std::cerr << "thermomap-cli anomalies: " << a.out << ": unknown format '." << ext
                << "' (expected .geojson, .json or .csv)\n";
      return kUsage;
    }
  }
  Inspection r = runInspection(o, reg, "anomalies");
  if (!a.out.empty()) inspect::writeAnomalies(a.out, r.anomalies);
  if (!a.snapshots.empty()) {
    std::filesystem::create_directories(a.snapshots);
    for (const auto& an : r.anomalies) {
      const inspect::Snapshot s = inspect::renderSnapshot(*r.builder, an, r.params);
      if (!s.empty()) inspect::writeSnapshotPng(a.snapshots + "/anomaly_" + std::to_string(an.id) + ".png", s);
    }
  }
  const auto& rep = r.report;
  if (a.json) {
    nlohmann::ordered_json j;
    j["result"] = o.result_dir;
    j["poses"] = r.ground_truth_poses ? "ground truth" : "tracked";
    j["parameters"] = {{"delta_k", r.params.delta_k},        {"min_area_m2", r.params.min_area_m2},
                       {"max_area_m2", r.params.max_area_m2}, {"background_radius_m", r.params.background_radius_m},
                       {"cell_m", r.params.cell_m},          {"view_range_m", r.params.view_range_m},
                       {"emissivity", r.params.object.emissivity},
                       {"reflected_temp_c", r.params.object.reflected_temp_k - kZeroCelsiusK}};
    j["map_points"] = rep.map_points;
    j["surfaces"] = rep.surfaces;
    j["surface_cells"] = rep.cells;
    j["surface_area_m2"] = rep.surface_area_m2;
    j["observed_area_m2"] = rep.observed_area_m2;
    j["timings_s"] = {{"read", r.read_s}, {"surfaces", rep.segment_s}, {"temperatures", rep.sample_s},
                      {"detect", rep.detect_s}, {"views", rep.views_s}, {"detection_total", rep.total_s}};
    if (r.tracking) j["tracking_ape_rmse_m"] = r.tracking->ape.rmse;
    j["anomalies"] = nlohmann::ordered_json::parse(inspect::anomaliesJson(r.anomalies));
    if (r.evaluation)
      j["evaluation"] = evaluationJson(r, *r.evaluation, r.ground_truth_poses ? "none (ground-truth poses)" : "global");
    if (r.evaluation_local) j["evaluation_local"] = evaluationJson(r, *r.evaluation_local, "local");
    std::cout << j.dump(2) << "\n";
    return kOk;
  }
  std::printf("%zu anomalies on %zu surfaces (%.0f m2 observed of %.0f m2), threshold %.2f K, min area %.3f m2, %s poses\n",
              r.anomalies.size(), rep.surfaces, rep.observed_area_m2, rep.surface_area_m2, r.params.delta_k,
              r.params.min_area_m2, r.ground_truth_poses ? "ground-truth" : "tracked");
  if (!r.anomalies.empty())
    std::printf("%4s %-4s %-7s %9s %9s %8s %8s %8s %8s %6s %5s\n", "id", "", "surface", "x m", "y m", "z m", "area m2",
                "dT K", "max C", "views", "kf");
  for (const auto& an : r.anomalies)
    std::printf("%4d %-4s %-7s %9.2f %9.2f %8.2f %8.3f %+8.2f %8.2f %6d %5lld\n", an.id, an.hot ? "hot" : "cold",
                inspect::surfaceClassName(an.surface), an.centroid.x(), an.centroid.y(), an.centroid.z(), an.area_m2,
                an.delta_mean_k, (an.hot ? an.temp_max_k : an.temp_min_k) - kZeroCelsiusK, an.views,
                static_cast<long long>(an.keyframe_id));
  std::printf("detection %.2f s (surfaces %.2f s, temperatures %.2f s, regions %.2f s, views %.2f s), reading %.2f s\n",
              rep.total_s, rep.segment_s, rep.sample_s, rep.detect_s, rep.views_s, r.read_s);
  auto printEvaluation = [&](const inspect::TruthEvaluation& e, const char* how) {
    std::printf("truth %s (%s): %d of %d eligible planted anomalies found (recall %.1f %%), %d false alarms in %.0f m "
                "(%.2f per 100 m), %d on scene features; centroid error mean %.3f m max %.3f m; area error mean "
                "%.1f %% max %.1f %%\n",
                r.truth->path.c_str(), how, e.found, e.eligible, 100 * e.recall(), e.false_alarms, e.path_length_m,
                e.falsePer100m(), e.on_features, e.centroid_error_mean_m, e.centroid_error_max_m, 100 * e.area_error_mean,
                100 * e.area_error_max);
  };
  if (r.evaluation) printEvaluation(*r.evaluation, r.ground_truth_poses ? "ground-truth poses" : "map aligned globally");
  if (r.evaluation_local) printEvaluation(*r.evaluation_local, "map aligned locally around each detection");
  if (!a.out.empty()) std::printf("wrote %s\n", a.out.c_str());
  return kOk;
}

const CommandRegistrar kRegisterAnomalies(75, [](CLI::App& app) {
  auto o = std::make_shared<InspectCliOptions>();
  auto a = std::make_shared<AnomaliesArgs>();
  auto registry = std::make_shared<ParameterRegistry>();
  declareInspectParameters(*registry);
  auto* cmd = app.add_subcommand("anomalies", "Thermal anomalies of a run's map, located in 3D (table, file, snapshots)");
  addInspectOptions(cmd, o, registry);
  cmd->add_option("--out", a->out, "Anomaly list: .geojson, .json or .csv");
  cmd->add_option("--snapshots", a->snapshots, "Folder for each anomaly's keyframe snapshot (anomaly_N.png)");
  cmd->add_flag("--json", a->json, "Print a JSON report (anomalies, timings, evaluation)");
  cmd->callback([o, a, registry] { guarded("anomalies", [&] { return runAnomalies(*o, *a, *registry); }); });
});

}  // namespace
}  // namespace thermomap::cli

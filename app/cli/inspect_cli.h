#pragma once
// What `anomalies` and `report` share: their options (thresholds, object parameters, ground-truth poses),
// opening a result's map store, building the map as an inspection samples it, detecting, and evaluating
// against a simulated session's planted anomalies.
#include <CLI/CLI.hpp>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "thermomap/engine/parameters.h"
#include "thermomap/engine/trajectory_eval.h"
#include "thermomap/inspect/anomaly.h"
#include "thermomap/inspect/truth.h"
#include "thermomap/mapping/map_builder.h"
#include "thermomap/mapping/map_store.h"

namespace thermomap::cli {

struct InspectCliOptions {
  std::string result_dir;
  double delta_k = -1, min_area_m2 = -1;  // < 0: the registry's
  std::vector<std::string> sets;
  double emissivity = 1.0, reflected_c = 20.0;
  std::string poses;        // TUM file: re-pose the keyframes (e.g. the session's groundtruth.tum)
  std::string truth;        // anomalies_truth.yaml
  std::string groundtruth;  // TUM file the truth's frame is in (default: groundtruth.tum beside the truth)
  int threads = 0;
  bool quiet = false;
};

void addInspectOptions(CLI::App* cmd, const std::shared_ptr<InspectCliOptions>& o,
                       const std::shared_ptr<ParameterRegistry>& registry);

struct Inspection {
  MapStore store;
  std::unique_ptr<MapBuilder> builder;
  inspect::InspectParams params;
  std::vector<inspect::Anomaly> anomalies;
  inspect::InspectReport report;
  bool ground_truth_poses = false;
  std::size_t reposed_keyframes = 0;
  // With the session's ground truth (groundtruth.tum beside the truth file or in the session folder).
  std::optional<EvalResult> tracking;
  std::optional<inspect::AnomalyTruth> truth;
  std::optional<inspect::TruthEvaluation> evaluation;
  double read_s = 0;
};

// Validates the options (a clear InputError for a bad threshold, a missing file, a map without temperatures),
// runs the detection and, with a truth file, the evaluation. `command` names the caller in messages.
Inspection runInspection(const InspectCliOptions& o, ParameterRegistry& registry, const std::string& command);

}  // namespace thermomap::cli

#pragma once
// An inspection of a saved run (what `thermomap-cli anomalies`, `report` and the GUI's Anomalies panel share):
// open a result's map store, build the map as an inspection samples it, optionally re-pose the keyframes from a
// ground-truth trajectory, detect the anomalies and, with a simulated session's planted anomalies, evaluate.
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

namespace thermomap {

// The local evaluation's trajectory span: the time keyframes saw a detection, widened by this each side.
constexpr double kLocalMarginS = 2.0;

struct InspectionOptions {
  std::string result_dir;
  double delta_k = -1, min_area_m2 = -1;  // < 0: the registry's
  std::vector<std::string> sets;          // name=value assignments of inspect.* parameters
  double emissivity = 1.0, reflected_c = 20.0;
  std::string poses;        // TUM file: re-pose the keyframes (e.g. the session's groundtruth.tum)
  std::string truth;        // anomalies_truth.yaml
  std::string groundtruth;  // TUM file the truth's frame is in (default: groundtruth.tum beside the truth)
  int threads = 0;
  bool quiet = false;
};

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
  std::optional<inspect::TruthEvaluation> evaluation;  // the map aligned as a whole (the global figures)
  // Tracked poses only: each detection evaluated with the map aligned around it (the trajectory's poses
  // while keyframes saw it, +- kLocalMarginS, aligned whole to the truth's): the map's local error, which is
  // what a crew locating an anomaly against the building around it meets. Reported beside the global one.
  std::optional<inspect::TruthEvaluation> evaluation_local;
  double read_s = 0;
  std::string warning;  // e.g. a truth compared unaligned (no groundtruth.tum)
};

// Validates the options (a clear InputError for a bad threshold, a missing file, a map without temperatures),
// runs the detection (progress in [0, 1] from the calling thread) and, with a truth file, the evaluation.
Inspection runInspection(const InspectionOptions& o, ParameterRegistry& registry,
                         const inspect::InspectProgress& progress = {});

}  // namespace thermomap

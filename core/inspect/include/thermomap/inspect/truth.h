#pragma once
// Planted anomalies of a simulated session (anomalies_truth.yaml, written by `thermomap-cli simulate`) and
// the evaluation of a detection against them: recall, false alarms per 100 m of path, centroid and area
// errors, per planted anomaly.
#include <string>
#include <vector>

#include "thermomap/geometry/se3.h"
#include "thermomap/inspect/anomaly.h"

namespace thermomap::inspect {

struct TruthAnomaly {
  std::string id, kind, shape, surface, material;
  Vec3 center = Vec3::Zero(), normal = Vec3::UnitX(), axis_u = Vec3::UnitY();
  double size_u_m = 0, size_v_m = 0, frame_width_m = 0.1;
  double area_m2 = 0, visible_area_m2 = 0, delta_k = 0, apparent_delta_k = 0;
  double observed_s = 0, min_range_m = -1;
};

struct TruthFeature {
  std::string kind;
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
};

struct AnomalyTruth {
  std::string path, scene;
  double duration_s = 0, path_length_m = 0;
  std::vector<TruthAnomaly> anomalies;
  std::vector<TruthFeature> features;
};

// Throws InputError naming the file and the key when it is missing or malformed.
AnomalyTruth readAnomalyTruth(const std::string& path);

struct EvalCriteria {
  double min_area_m2 = 0.1;        // planted anomalies counted in the recall: visible area at least this,
  double min_delta_k = 1.5;        // |delta_k| at least this,
  double min_observed_s = 1.0;     // in the camera's view at least this long,
  double max_range_m = 50.0;       // and at least once this near
  double match_margin_m = 0.25;    // a detection matches when its centroid is within the shape + this margin
  double feature_margin_m = 0.2;   // or is a scene feature when within a feature's box + this margin
};

struct TruthMatch {
  const TruthAnomaly* truth = nullptr;
  bool eligible = false;           // counted in the recall
  int detection = -1;              // index into the detections, -1 missed
  double centroid_error_m = 0, area_error = 0;  // area error relative to the visible area
};

struct TruthEvaluation {
  std::vector<TruthMatch> matches;     // one per planted anomaly
  int eligible = 0, found = 0;
  int detections = 0, on_planted = 0, on_features = 0, false_alarms = 0;
  std::vector<int> false_alarm_ids;    // Anomaly::id of the false alarms
  double path_length_m = 0;
  double recall() const { return eligible > 0 ? double(found) / eligible : 0.0; }
  double falsePer100m() const { return path_length_m > 0 ? 100.0 * false_alarms / path_length_m : 0.0; }
  double centroid_error_mean_m = 0, centroid_error_max_m = 0, area_error_mean = 0, area_error_max = 0;
};

// T_truth_map takes map coordinates into the truth's (world) frame (identity for ground-truth poses; the
// trajectory alignment for tracked poses). path_length_m <= 0: the truth file's.
TruthEvaluation evaluateAgainstTruth(const std::vector<Anomaly>& detections, const AnomalyTruth& truth,
                                     const SE3& T_truth_map = SE3(), const EvalCriteria& criteria = {},
                                     double path_length_m = -1);

// The same with one transform per detection (T_truth_map_of[k] takes detection k's centroid into the truth's
// frame): a map aligned locally, around each detection, instead of as a whole. Sizes must agree.
TruthEvaluation evaluateAgainstTruth(const std::vector<Anomaly>& detections, const AnomalyTruth& truth,
                                     const std::vector<SE3>& T_truth_map_of, const EvalCriteria& criteria = {},
                                     double path_length_m = -1);

}  // namespace thermomap::inspect

// anomalies_truth.yaml and the evaluation of a detection against it.
#include "thermomap/inspect/truth.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "thermomap/io/types.h"

namespace thermomap::inspect {

namespace {

struct Reader {
  std::string file;
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw InputError(file + ": key '" + key + "': " + what);
  }
  double num(const YAML::Node& n, const std::string& key, const std::string& path, bool required = true,
             double def = 0) const {
    const YAML::Node v = n[key];
    if (!v) {
      if (required) fail(path + key, "missing (expected a number)");
      return def;
    }
    try {
      return v.as<double>();
    } catch (const YAML::Exception&) {
      fail(path + key, "expected a number");
    }
  }
  std::string str(const YAML::Node& n, const std::string& key, const std::string& path, const std::string& def) const {
    const YAML::Node v = n[key];
    if (!v) return def;
    if (!v.IsScalar()) fail(path + key, "expected text");
    return v.as<std::string>();
  }
  Vec3 vec(const YAML::Node& n, const std::string& key, const std::string& path) const {
    const YAML::Node v = n[key];
    if (!v || !v.IsSequence() || v.size() != 3) fail(path + key, "expected [x, y, z]");
    try {
      return Vec3(v[0].as<double>(), v[1].as<double>(), v[2].as<double>());
    } catch (const YAML::Exception&) {
      fail(path + key, "expected [x, y, z] numbers");
    }
  }
};

bool inShape(const TruthAnomaly& a, const Vec3& p, double margin) {
  const Vec3 q = p - a.center;
  if (std::abs(q.dot(a.normal)) > 0.3 + margin) return false;
  const Vec3 v = a.normal.cross(a.axis_u).normalized();
  const double u = q.dot(a.axis_u), w = q.dot(v);
  if (a.shape == "disc") return std::hypot(u, w) <= 0.5 * a.size_u_m + margin;
  return std::abs(u) <= 0.5 * a.size_u_m + margin && std::abs(w) <= 0.5 * a.size_v_m + margin;
}

}  // namespace

AnomalyTruth readAnomalyTruth(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw InputError(path + ": cannot read the anomaly truth file (missing or unreadable)");
  } catch (const YAML::Exception& e) {
    throw InputError(path + ": not valid YAML: " + e.what());
  }
  const Reader r{path};
  if (!root.IsMap()) throw InputError(path + ": expected a map with 'anomalies' (an anomalies_truth.yaml)");
  if (!root["anomalies"]) r.fail("anomalies", "missing (expected the list of planted anomalies)");
  AnomalyTruth t;
  t.path = path;
  t.scene = r.str(root, "scene", "", "");
  t.duration_s = r.num(root, "duration_s", "", false, 0);
  t.path_length_m = r.num(root, "path_length_m", "", false, 0);
  const YAML::Node list = root["anomalies"];
  if (!list.IsSequence()) r.fail("anomalies", "expected a list");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string p = "anomalies[" + std::to_string(i) + "].";
    const YAML::Node n = list[i];
    if (!n.IsMap()) r.fail(p.substr(0, p.size() - 1), "expected a map");
    TruthAnomaly a;
    a.id = r.str(n, "id", p, "P" + std::to_string(i + 1));
    a.kind = r.str(n, "kind", p, "anomaly");
    a.shape = r.str(n, "shape", p, "rect");
    a.surface = r.str(n, "surface", p, "");
    a.material = r.str(n, "material", p, "");
    a.center = r.vec(n, "center", p);
    a.normal = r.vec(n, "normal", p).normalized();
    a.axis_u = n["axis_u"] ? r.vec(n, "axis_u", p).normalized() : Vec3::UnitZ().cross(a.normal).normalized();
    const YAML::Node sz = n["size_m"];
    if (!sz || !sz.IsSequence() || sz.size() < 1) r.fail(p + "size_m", "expected [u, v] in metres");
    a.size_u_m = sz[0].as<double>();
    a.size_v_m = sz.size() > 1 ? sz[1].as<double>() : a.size_u_m;
    a.frame_width_m = r.num(n, "frame_width_m", p, false, 0.1);
    a.delta_k = r.num(n, "delta_k", p);
    a.area_m2 = r.num(n, "area_m2", p);
    a.visible_area_m2 = r.num(n, "visible_area_m2", p, false, a.area_m2);
    a.apparent_delta_k = r.num(n, "apparent_delta_k", p, false, a.delta_k);
    a.observed_s = r.num(n, "observed_s", p, false, 1e9);
    a.min_range_m = r.num(n, "min_range_m", p, false, 0);
    t.anomalies.push_back(a);
  }
  if (const YAML::Node f = root["features"]; f && f.IsSequence())
    for (std::size_t i = 0; i < f.size(); ++i) {
      const std::string p = "features[" + std::to_string(i) + "].";
      t.features.push_back({r.str(f[i], "kind", p, "feature"), r.vec(f[i], "lo", p), r.vec(f[i], "hi", p)});
    }
  return t;
}

TruthEvaluation evaluateAgainstTruth(const std::vector<Anomaly>& dets, const AnomalyTruth& truth, const SE3& T,
                                     const EvalCriteria& c, double path_length_m) {
  return evaluateAgainstTruth(dets, truth, std::vector<SE3>(dets.size(), T), c, path_length_m);
}

TruthEvaluation evaluateAgainstTruth(const std::vector<Anomaly>& dets, const AnomalyTruth& truth,
                                     const std::vector<SE3>& T_of, const EvalCriteria& c, double path_length_m) {
  if (T_of.size() != dets.size())
    throw std::invalid_argument("evaluateAgainstTruth: " + std::to_string(T_of.size()) + " transforms for " +
                                std::to_string(dets.size()) + " detections");
  TruthEvaluation ev;
  ev.path_length_m = path_length_m > 0 ? path_length_m : truth.path_length_m;
  ev.detections = int(dets.size());
  std::vector<Vec3> cen(dets.size());
  for (std::size_t i = 0; i < dets.size(); ++i) cen[i] = T_of[i] * dets[i].centroid;
  // Candidate pairs (planted, detection) of the same sign inside the shape + margin, nearest first.
  struct Pair {
    double d;
    std::size_t t, k;
  };
  std::vector<Pair> pairs;
  for (std::size_t t = 0; t < truth.anomalies.size(); ++t)
    for (std::size_t k = 0; k < dets.size(); ++k) {
      const TruthAnomaly& a = truth.anomalies[t];
      if ((a.delta_k > 0) != dets[k].hot) continue;
      if (!inShape(a, cen[k], c.match_margin_m)) continue;
      pairs.push_back({(cen[k] - a.center).norm(), t, k});
    }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.d < b.d; });
  ev.matches.resize(truth.anomalies.size());
  std::vector<int> det_of_truth(truth.anomalies.size(), -1);
  std::vector<std::uint8_t> det_used(dets.size(), 0), det_on_planted(dets.size(), 0);
  for (const Pair& p : pairs) {
    det_on_planted[p.k] = 1;  // a second piece of a planted anomaly is not a false alarm either
    if (det_of_truth[p.t] >= 0 || det_used[p.k]) continue;
    det_of_truth[p.t] = int(p.k);
    det_used[p.k] = 1;
  }
  double cen_sum = 0, area_sum = 0;
  int n_err = 0;
  for (std::size_t t = 0; t < truth.anomalies.size(); ++t) {
    const TruthAnomaly& a = truth.anomalies[t];
    TruthMatch& m = ev.matches[t];
    m.truth = &a;
    m.eligible = a.visible_area_m2 >= c.min_area_m2 && std::abs(a.delta_k) >= c.min_delta_k &&
                 a.observed_s >= c.min_observed_s && a.min_range_m >= 0 && a.min_range_m <= c.max_range_m;
    m.detection = det_of_truth[t];
    if (m.detection >= 0) {
      m.centroid_error_m = (cen[std::size_t(m.detection)] - a.center).norm();
      m.area_error = (dets[std::size_t(m.detection)].area_m2 - a.visible_area_m2) / std::max(1e-9, a.visible_area_m2);
    }
    if (!m.eligible) continue;
    ++ev.eligible;
    if (m.detection < 0) continue;
    ++ev.found;
    cen_sum += m.centroid_error_m;
    area_sum += std::abs(m.area_error);
    ++n_err;
    ev.centroid_error_max_m = std::max(ev.centroid_error_max_m, m.centroid_error_m);
    ev.area_error_max = std::max(ev.area_error_max, std::abs(m.area_error));
  }
  if (n_err > 0) {
    ev.centroid_error_mean_m = cen_sum / n_err;
    ev.area_error_mean = area_sum / n_err;
  }
  for (std::size_t k = 0; k < dets.size(); ++k) {
    if (det_on_planted[k]) {
      ++ev.on_planted;
      continue;
    }
    bool feature = false;
    for (const auto& f : truth.features) {
      const Vec3 m = Vec3::Constant(c.feature_margin_m);
      const Vec3 lo = f.lo - m, hi = f.hi + m;
      if ((cen[k].array() >= lo.array()).all() && (cen[k].array() <= hi.array()).all()) {
        feature = true;
        break;
      }
    }
    if (feature) ++ev.on_features;
    else {
      ++ev.false_alarms;
      ev.false_alarm_ids.push_back(dets[k].id);
    }
  }
  return ev;
}

}  // namespace thermomap::inspect

// Anomaly lists as JSON, GeoJSON and CSV; snapshots as PNG.
#include "thermomap/inspect/anomaly_io.h"

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "thermomap/io/png.h"
#include "thermomap/io/types.h"

namespace thermomap::inspect {

namespace {

nlohmann::json toJson(const Anomaly& a) {
  auto v3 = [](const Vec3& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); };
  return {{"id", a.id},
          {"class", a.hot ? "hot" : "cold"},
          {"surface", surfaceClassName(a.surface)},
          {"surface_id", a.surface_id},
          {"centroid_m", v3(a.centroid)},
          {"normal", v3(a.normal)},
          {"extent_lo_m", v3(a.extent_lo)},
          {"extent_hi_m", v3(a.extent_hi)},
          {"length_m", a.length_m},
          {"width_m", a.width_m},
          {"area_m2", a.area_m2},
          {"delta_peak_k", a.delta_peak_k},
          {"delta_mean_k", a.delta_mean_k},
          {"temp_min_c", a.temp_min_k - kZeroCelsiusK},
          {"temp_max_c", a.temp_max_k - kZeroCelsiusK},
          {"temp_mean_c", a.temp_mean_k - kZeroCelsiusK},
          {"background_c", a.background_k - kZeroCelsiusK},
          {"views", a.views},
          {"keyframe_id", a.keyframe_id},
          {"keyframe_stamp_ns", a.keyframe_stamp_ns},
          {"view_range_m", a.view_range_m},
          {"view_incidence_deg", a.view_incidence_deg}};
}

std::string extension(const std::string& path) {
  const auto dot = path.find_last_of('.');
  const auto slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string e = path.substr(dot + 1);
  for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

}  // namespace

std::string anomaliesJson(const std::vector<Anomaly>& list, int indent) {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& a : list) j.push_back(toJson(a));
  return j.dump(indent);
}

std::string anomaliesGeoJson(const std::vector<Anomaly>& list) {
  nlohmann::json fc = {{"type", "FeatureCollection"}, {"features", nlohmann::json::array()}};
  for (const auto& a : list) {
    nlohmann::json props = toJson(a);
    fc["features"].push_back({{"type", "Feature"},
                              {"id", a.id},
                              {"geometry", {{"type", "Point"}, {"coordinates", {a.centroid.x(), a.centroid.y(), a.centroid.z()}}}},
                              {"properties", props}});
  }
  return fc.dump(2);
}

std::string anomaliesCsv(const std::vector<Anomaly>& list) {
  std::ostringstream o;
  o << "id,class,surface,x_m,y_m,z_m,area_m2,length_m,width_m,delta_peak_k,delta_mean_k,temp_min_c,temp_max_c,"
       "temp_mean_c,background_c,views,keyframe_id,view_range_m,view_incidence_deg\n";
  char b[512];
  for (const auto& a : list) {
    std::snprintf(b, sizeof b, "%d,%s,%s,%.3f,%.3f,%.3f,%.4f,%.3f,%.3f,%.2f,%.2f,%.2f,%.2f,%.2f,%.2f,%d,%lld,%.2f,%.1f\n",
                  a.id, a.hot ? "hot" : "cold", surfaceClassName(a.surface), a.centroid.x(), a.centroid.y(),
                  a.centroid.z(), a.area_m2, a.length_m, a.width_m, a.delta_peak_k, a.delta_mean_k,
                  a.temp_min_k - kZeroCelsiusK, a.temp_max_k - kZeroCelsiusK, a.temp_mean_k - kZeroCelsiusK,
                  a.background_k - kZeroCelsiusK, a.views, static_cast<long long>(a.keyframe_id), a.view_range_m,
                  a.view_incidence_deg);
    o << b;
  }
  return o.str();
}

void writeAnomalies(const std::string& path, const std::vector<Anomaly>& list) {
  const std::string ext = extension(path);
  std::string text;
  if (ext == "json") text = anomaliesJson(list);
  else if (ext == "geojson") text = anomaliesGeoJson(list);
  else if (ext == "csv") text = anomaliesCsv(list);
  else throw InputError(path + ": unknown anomaly list format '." + ext + "' (expected .geojson, .json or .csv)");
  std::ofstream f(path, std::ios::binary);
  if (!f) throw InputError(path + ": cannot be written");
  f << text << (ext == "csv" ? "" : "\n");
  if (!f) throw InputError(path + ": write failed");
}

void writeSnapshotPng(const std::string& path, const Snapshot& s) {
  if (s.empty()) throw InputError(path + ": no snapshot to write (the anomaly has no keyframe view)");
  writePngFile(path, encodePngRgb8(s.rgb.data(), s.width, s.height));
}

}  // namespace thermomap::inspect

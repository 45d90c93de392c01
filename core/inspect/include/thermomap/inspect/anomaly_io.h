#pragma once
// Anomaly lists as files: JSON (everything), GeoJSON (a Point feature per anomaly in the map frame, metres,
// x east-like / y north-like as the map's own axes: not georeferenced), CSV (one row per anomaly), and the
// snapshots as PNG.
#include <string>
#include <vector>

#include "thermomap/inspect/anomaly.h"

namespace thermomap::inspect {

// One JSON object per anomaly (no cells), as text; `indent` < 0 = compact.
std::string anomaliesJson(const std::vector<Anomaly>& anomalies, int indent = 2);
std::string anomaliesGeoJson(const std::vector<Anomaly>& anomalies);
std::string anomaliesCsv(const std::vector<Anomaly>& anomalies);
// .json, .geojson or .csv by the extension; InputError naming the file when the extension is another or the
// file cannot be written.
void writeAnomalies(const std::string& path, const std::vector<Anomaly>& anomalies);
void writeSnapshotPng(const std::string& path, const Snapshot& snapshot);

}  // namespace thermomap::inspect

#pragma once
// The survey report's content from an inspection of a saved run (core/engine's runInspection): the summary
// (session, dates, sensors, path, calibration and tracking quality), the map subsampled for the figures, a
// snapshot per anomaly and the parameters used. Shared by `thermomap-cli report` and File > Export report.
#include <string>

#include "thermomap/engine/inspection.h"
#include "thermomap/report/survey_report.h"

namespace thermomap::report {

SurveyData surveyDataFrom(const Inspection& inspection, const std::string& result_dir);

}  // namespace thermomap::report

#pragma once
// What `anomalies` and `report` share: their options (thresholds, object parameters, ground-truth poses) and
// the inspection (core/engine's runInspection) with a progress line on the terminal.
#include <CLI/CLI.hpp>
#include <memory>
#include <string>

#include "thermomap/engine/inspection.h"
#include "thermomap/engine/parameters.h"

namespace thermomap::cli {

using InspectCliOptions = InspectionOptions;
using thermomap::Inspection;

void addInspectOptions(CLI::App* cmd, const std::shared_ptr<InspectCliOptions>& o,
                       const std::shared_ptr<ParameterRegistry>& registry);

// runInspection with a progress line on stderr (a terminal, not --quiet) and its warning printed.
Inspection runInspection(const InspectCliOptions& o, ParameterRegistry& registry, const std::string& command);

}  // namespace thermomap::cli

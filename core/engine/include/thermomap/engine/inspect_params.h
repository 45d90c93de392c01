#pragma once
// The anomaly-detection parameters in the one parameter registry (declared once in inspect_params.cpp,
// feeding `thermomap-cli anomalies --inspect.<name>` / --set, YAML and the GUI), read back into
// core/inspect's struct; and the map parameters an inspection builds its map with.
#include "thermomap/engine/parameters.h"
#include "thermomap/inspect/anomaly.h"
#include "thermomap/mapping/map_builder.h"

namespace thermomap {

void declareInspectParameters(ParameterRegistry& registry);
// Throws InputError (through the registry) on a missing declaration.
inspect::InspectParams inspectParamsFrom(const ParameterRegistry& registry);
// The map as an inspection samples it: views up to the inspection's range, its object parameters and views.
MapParams inspectMapParams(const inspect::InspectParams& params, MapParams base = {});

}  // namespace thermomap

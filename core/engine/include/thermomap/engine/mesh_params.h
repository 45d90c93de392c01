#pragma once
// The mesh and texture parameters in the one parameter registry (declared once in mesh_params.cpp, feeding
// `thermomap-cli export --mesh.<name>` / --set, YAML and the GUI), read back into core/mapping's structs.
#include "thermomap/engine/parameters.h"
#include "thermomap/mapping/mesher.h"
#include "thermomap/mapping/texture_atlas.h"

namespace thermomap {

void declareMeshParameters(ParameterRegistry& registry);
// Throws InputError (through the registry) on a missing declaration.
MeshParams meshParamsFrom(const ParameterRegistry& registry);
AtlasParams atlasParamsFrom(const ParameterRegistry& registry);

}  // namespace thermomap

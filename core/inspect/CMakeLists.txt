# core/inspect: thermal anomalies located on the map's surfaces (detection, best views, snapshots), their
# files, and the planted-anomaly truth of simulated sessions. Below engine (its parameters are declared in
# engine/inspect_params), above mapping.
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
thermomap_add_module(inspect
  SOURCES
    src/detect.cpp
    src/adjacent.cpp
    src/band_split.cpp
    src/surfaces.cpp
    src/surface_closing.cpp
    src/views.cpp
    src/truth.cpp
    src/anomaly_io.cpp
    src/outline.cpp
    src/image_tools.cpp
    src/tool_patch.cpp
  DEPS tm_mapping tm_io tm_geometry
  PRIVATE_DEPS yaml-cpp nlohmann_json::nlohmann_json)
# Per-cell loops of the detection: -O3 (per target, nothing global).
target_compile_options(tm_inspect PRIVATE "$<$<CONFIG:Release>:-O3>")

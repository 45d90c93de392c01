# tests/inspect: detection on painted walls; end to end on a simulated corridor with planted anomalies, then
# `thermomap-cli anomalies` and `report` on its map.tmdb (PDF rendered by pdftoppm).
find_package(nlohmann_json REQUIRED)
thermomap_add_test(test_inspect_detect SOURCES test_inspect_detect.cpp DEPS tm_inspect LABELS inspect)
# Detection across the pieces of a curved wall; the surface closing that grows with the range.
thermomap_add_test(test_inspect_pieces SOURCES test_inspect_pieces.cpp DEPS tm_inspect LABELS inspect)
if(TARGET tm_sim AND TARGET thermomap-cli)
  thermomap_add_test(test_inspect_sim SOURCES test_inspect_sim.cpp DEPS tm_inspect tm_sim nlohmann_json::nlohmann_json
    LABELS inspect TIMEOUT 600)
  target_compile_definitions(test_inspect_sim PRIVATE THERMOMAP_CLI="$<TARGET_FILE:thermomap-cli>")
  add_dependencies(test_inspect_sim thermomap-cli)
endif()
# Measurement tools on a raw frame (spot, box, polygon, line, ΔT, per-tool emissivity): the thermal view's
# and `thermomap-cli measure`'s numbers.
thermomap_add_test(test_image_tools SOURCES test_image_tools.cpp DEPS tm_inspect LABELS inspect)

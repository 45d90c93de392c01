# tests/cli: end-to-end tests that run the built thermomap-cli and check its output files, JSON and exit codes.
find_package(nlohmann_json REQUIRED)

# --- info and scan on pcap recordings ---------------------------------------------------------------------
thermomap_add_test(test_cli_info_scan SOURCES test_cli_info_scan.cpp DEPS tm_io nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli_info_scan PRIVATE THERMOMAP_CLI="$<TARGET_FILE:thermomap-cli>")
add_dependencies(test_cli_info_scan thermomap-cli)

# --- FLIR files: info and convert (.csq + pcap -> session) ------------------------------------------------
thermomap_add_test(test_cli_convert SOURCES test_cli_convert.cpp DEPS tm_io nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli_convert PRIVATE THERMOMAP_CLI="$<TARGET_FILE:thermomap-cli>")
add_dependencies(test_cli_convert thermomap-cli)

# --- --version of both programs, the man pages generated from --help -------------------------------------
thermomap_add_test(test_cli_version SOURCES test_cli_version.cpp)
target_compile_definitions(test_cli_version PRIVATE THERMOMAP_CLI="$<TARGET_FILE:thermomap-cli>"
  THERMOMAP_GUI="$<TARGET_FILE:thermomap>" THERMOMAP_PROJECT_VERSION="${PROJECT_VERSION}")
add_dependencies(test_cli_version thermomap-cli thermomap man_pages)

# --- KITTI folders: simulate --format kitti, run on them ----------------------------------------------------
thermomap_add_test(test_cli_kitti SOURCES test_cli_kitti.cpp DEPS nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli_kitti PRIVATE THERMOMAP_CLI="$<TARGET_FILE:thermomap-cli>")
add_dependencies(test_cli_kitti thermomap-cli)

# --- measure: the thermal view's tools on one frame (the real Duo Pro R .fff) -------------------------------
thermomap_add_test(test_cli_measure SOURCES test_cli_measure.cpp DEPS tm_io nlohmann_json::nlohmann_json LABELS cli)
target_compile_definitions(test_cli_measure PRIVATE THERMOMAP_CLI="$<TARGET_FILE:thermomap-cli>")
add_dependencies(test_cli_measure thermomap-cli)
# --- the stress scenes of issue 19: simulate --fast, run, scored against the ground truth --------------------
thermomap_add_test(test_cli_stress SOURCES test_cli_stress.cpp DEPS nlohmann_json::nlohmann_json LABELS sim)
target_compile_definitions(test_cli_stress PRIVATE THERMOMAP_CLI="$<TARGET_FILE:thermomap-cli>")
add_dependencies(test_cli_stress thermomap-cli)

# tests/cli: end-to-end tests that run the built thermomap-cli and check its output files, JSON and exit codes.
find_package(nlohmann_json REQUIRED)

# --- info and scan on pcap recordings ---------------------------------------------------------------------
thermomap_add_test(test_cli_info_scan SOURCES test_cli_info_scan.cpp DEPS tm_io nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli_info_scan PRIVATE THERMOMAP_CLI="$<TARGET_FILE:thermomap-cli>")
add_dependencies(test_cli_info_scan thermomap-cli)

# --- KITTI folders: simulate --format kitti, run on them ----------------------------------------------------
thermomap_add_test(test_cli_kitti SOURCES test_cli_kitti.cpp DEPS nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli_kitti PRIVATE THERMOMAP_CLI="$<TARGET_FILE:thermomap-cli>")
add_dependencies(test_cli_kitti thermomap-cli)

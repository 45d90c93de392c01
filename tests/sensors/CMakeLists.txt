# tests/sensors: live devices against real protocol implementations the tests start themselves (Aravis's fake
# GigE Vision camera on 127.0.0.1, UDP on loopback, libpcap on lo). The fake camera binds the GVCP port 3956
# on 127.0.0.1, so the programs using it never run at the same time (RESOURCE_LOCK).
thermomap_add_test(test_sensors_gige SOURCES test_gige_camera.cpp DEPS tm_sensors tm_engine tm_sim TIMEOUT 180)
set_tests_properties(test_sensors_gige PROPERTIES RESOURCE_LOCK thermomap_gige_loopback)
thermomap_add_test(test_sensors_lidar SOURCES test_live_lidar.cpp DEPS tm_sensors tm_sim TIMEOUT 120)
thermomap_add_test(test_sensors_recorder SOURCES test_recorder.cpp DEPS tm_sensors tm_sim TIMEOUT 120)
# End to end through thermomap-cli (serve, record, recover, run --live).
find_package(nlohmann_json REQUIRED)
thermomap_add_test(test_sensors_cli SOURCES test_live_cli.cpp DEPS tm_sensors tm_sim nlohmann_json::nlohmann_json TIMEOUT 180)
target_compile_definitions(test_sensors_cli PRIVATE THERMOMAP_CLI="$<TARGET_FILE:thermomap-cli>")
add_dependencies(test_sensors_cli thermomap-cli)
set_tests_properties(test_sensors_cli PROPERTIES RESOURCE_LOCK thermomap_gige_loopback)
# Packet resend through the rig's relay on 127.0.0.2 in front of the fake camera (GVCP 3956 on both addresses).
thermomap_add_test(test_sensors_resend SOURCES test_resend_relay.cpp DEPS tm_sensors tm_sim TIMEOUT 120)
set_tests_properties(test_sensors_resend PROPERTIES RESOURCE_LOCK thermomap_gige_loopback)

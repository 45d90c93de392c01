thermomap_add_test(test_loop_vocabulary SOURCES test_vocabulary.cpp DEPS tm_loop)
thermomap_add_test(test_loop_database SOURCES test_database.cpp DEPS tm_loop)
thermomap_add_test(test_loop_pose_graph SOURCES test_pose_graph.cpp DEPS tm_loop)
thermomap_add_test(test_loop_verifier SOURCES test_verifier.cpp DEPS tm_loop)
thermomap_add_test(test_loop_end_to_end SOURCES test_loop_end_to_end.cpp DEPS tm_loop tm_engine TIMEOUT 600)
target_include_directories(test_loop_end_to_end PRIVATE ${CMAKE_SOURCE_DIR}/tests/tracking)  # synthetic_room.h's camera
# thermomap-cli run end to end (processes): simulate a short revisit, run with and without --no-loop.
find_package(nlohmann_json REQUIRED)
thermomap_add_test(test_loop_run_cli SOURCES test_loop_run_cli.cpp DEPS nlohmann_json::nlohmann_json TIMEOUT 300)
target_compile_definitions(test_loop_run_cli PRIVATE THERMOMAP_CLI="$<TARGET_FILE:thermomap-cli>")
add_dependencies(test_loop_run_cli thermomap-cli)

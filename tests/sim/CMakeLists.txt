# tests/sim: the simulator against the project's own readers (pcap, session), its noise model and its YAML.
thermomap_add_test(test_sim_lidar SOURCES test_lidar.cpp DEPS tm_sim tm_io)
thermomap_add_test(test_sim_camera SOURCES test_camera.cpp DEPS tm_sim)
thermomap_add_test(test_sim_scene SOURCES test_scene.cpp DEPS tm_sim)
thermomap_add_test(test_sim_session SOURCES test_session.cpp DEPS tm_sim tm_io TIMEOUT 900)
find_package(yaml-cpp REQUIRED)
thermomap_add_test(test_sim_planted SOURCES test_planted.cpp DEPS tm_sim yaml-cpp LABELS inspect)
thermomap_add_test(test_sim_stress SOURCES test_stress_scenes.cpp DEPS tm_sim LABELS sim)

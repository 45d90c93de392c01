# GUI tests: QtTest programs driving real windows (xcb under Xvfb when there is no display; `make test`
# wraps ctest in xvfb-run, and run-with-display.sh does the same when ctest is run by hand).
if(NOT TARGET tm_gui)
  return()
endif()
find_package(Qt5 5.15 COMPONENTS Test REQUIRED)

function(thermomap_add_gui_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES" ${ARGN})
  add_executable(${name} ${T_SOURCES} gui_test_main.h)
  set_target_properties(${name} PROPERTIES AUTOMOC ON)
  target_link_libraries(${name} PRIVATE tm_gui Qt5::Test)
  target_compile_definitions(${name} PRIVATE
    THERMOMAP_SHARED_DATA="${THERMOMAP_SHARED_DATA}"
    THERMOMAP_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    THERMOMAP_BINARY_DIR="${CMAKE_BINARY_DIR}")
  thermomap_target_defaults(${name})
  add_test(NAME ${name} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-with-display.sh $<TARGET_FILE:${name}>
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  set_tests_properties(${name} PROPERTIES TIMEOUT ${T_TIMEOUT} LABELS "gui")
endfunction()

thermomap_add_gui_test(test_gui_main_window SOURCES test_main_window.cpp)
thermomap_add_gui_test(test_gui_thermal_view SOURCES test_thermal_view.cpp)
# Measurement tools, colour model and isotherm on the real Duo Pro R frame of ../shared/data/thermal (issue 16).
thermomap_add_gui_test(test_gui_thermal_tools SOURCES test_thermal_tools.cpp TIMEOUT 120)
if(TARGET tm_sim)
  thermomap_add_gui_test(test_gui_run SOURCES test_run.cpp TIMEOUT 900)
  target_link_libraries(test_gui_run PRIVATE tm_sim)
  thermomap_add_gui_test(test_gui_map_and_sources SOURCES test_map_and_sources.cpp TIMEOUT 900)
  target_link_libraries(test_gui_map_and_sources PRIVATE tm_sim)
  add_dependencies(test_gui_map_and_sources thermomap-cli)  # it opens the map.tmdb a CLI run writes
  thermomap_add_gui_test(test_gui_map_mesh SOURCES test_map_mesh.cpp TIMEOUT 600)
  target_link_libraries(test_gui_map_mesh PRIVATE tm_sim)
  add_dependencies(test_gui_map_mesh thermomap-cli)
  # The inspection workspace's map view: picking against the simulator's truth, presets, sections, isotherms.
  thermomap_add_gui_test(test_gui_map_inspect SOURCES test_map_inspect.cpp TIMEOUT 300)
  target_link_libraries(test_gui_map_inspect PRIVATE tm_sim)
  thermomap_add_gui_test(test_gui_pcap_frames SOURCES test_pcap_frames.cpp TIMEOUT 900)
  target_link_libraries(test_gui_pcap_frames PRIVATE tm_sim)
  add_dependencies(test_gui_pcap_frames thermomap-cli)  # thermomap-cli run --pcap --frames
endif()
if(TARGET tm_sim)
  # The Anomalies panel and File > Export report on a simulated corridor's map store (issue 17).
  thermomap_add_gui_test(test_gui_anomalies SOURCES test_anomalies.cpp TIMEOUT 400)
  target_link_libraries(test_gui_anomalies PRIVATE tm_sim tm_inspect)
  add_dependencies(test_gui_anomalies thermomap-cli)  # Show on map: the map.tmdb a CLI run writes
endif()
if(TARGET tm_sim AND TARGET tm_sensors)
  # Live sensors through the window: the fake GigE camera binds GVCP 3956 on 127.0.0.1 (RESOURCE_LOCK).
  thermomap_add_gui_test(test_gui_live SOURCES test_live.cpp TIMEOUT 240)
  target_link_libraries(test_gui_live PRIVATE tm_sim tm_sensors)
  set_tests_properties(test_gui_live PROPERTIES RESOURCE_LOCK thermomap_gige_loopback)
endif()
# Tools > Calibrate rig...: the calibration wizard on the shared real chessboard images (issue 15).
thermomap_add_gui_test(test_gui_calib_wizard SOURCES test_calib_wizard.cpp calib_wizard_test_util.h TIMEOUT 300)
target_include_directories(test_gui_calib_wizard PRIVATE ${CMAKE_SOURCE_DIR}/gui/src)
if(TARGET tm_sim)
  # The wizard on simulated calibration-board sessions: extrinsics to the saved YAML, degenerate recordings.
  thermomap_add_gui_test(test_gui_calib_wizard_sim SOURCES test_calib_wizard_sim.cpp calib_wizard_test_util.h TIMEOUT 400)
  target_include_directories(test_gui_calib_wizard_sim PRIVATE ${CMAKE_SOURCE_DIR}/gui/src)
  target_link_libraries(test_gui_calib_wizard_sim PRIVATE tm_sim)
  # Its recorded sources (a session, the same recording as a ROS bag) and a board too far for the LiDAR rings.
  thermomap_add_gui_test(test_gui_calib_wizard_sources SOURCES test_calib_wizard_sources.cpp calib_wizard_sim_util.h
                         calib_wizard_test_util.h TIMEOUT 300)
  target_include_directories(test_gui_calib_wizard_sources PRIVATE ${CMAKE_SOURCE_DIR}/gui/src)
  target_link_libraries(test_gui_calib_wizard_sources PRIVATE tm_sim)
  if(TARGET thermomap_rosbag)
    target_compile_definitions(test_gui_calib_wizard_sources PRIVATE THERMOMAP_HAVE_ROSBAG=1)
  endif()
endif()
